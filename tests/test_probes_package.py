"""The probes as a package: one module per assignment, drawn from a seed passed in, with no
import of the expected data, the specs or the worker (the stored probes of a release are served
by expected.py, which imports the package, never the reverse)."""
import subprocess
import sys

import numpy as np

from framework.grading.probes import PROBES, make_probe
from framework.grading.spec import load_specs
from framework.layout import PROJECT_DIR


def test_the_package_imports_neither_the_expected_data_nor_the_specs_nor_the_worker():
    code = ("import sys, framework.grading.probes; "
            "print(sorted(m for m in sys.modules if m.startswith('framework.grading.') and 'probes' not in m))")
    run = subprocess.run([sys.executable, "-c", code], cwd=PROJECT_DIR, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    loaded = eval(run.stdout)
    assert not {"framework.grading.expected", "framework.grading.spec", "framework.grading.worker"} & set(loaded)


def test_each_assignments_probes_live_in_its_own_module_and_call_its_file(probe_sets):
    specs = load_specs()
    for spec in specs.values():
        for test in spec.tests:
            if test.kind == "probe":
                function = PROBES[test.probe]
                assert function.__module__ == f"framework.grading.probes.{spec.assignment}", test.probe
                assert spec.file in probe_sets(test.probe, 0).includes


def test_a_probe_is_the_same_for_the_same_seed():
    for name in ("ray_sphere_tangent_and_surface", "in_scattering_lut_sunlit", "skyview_coordinates_horizon_and_sun_plane"):
        first, again = make_probe(name, 11), make_probe(name, 11)
        assert all(np.array_equal(a, b) for a, b in zip(first.inputs, again.inputs))
        assert np.array_equal(first.expected, again.expected) and first.table_field == again.table_field
