"""Probe tests: the student's GLSL functions called directly, checked against float64 values.

One module per assignment (the bonus assignments' among them), each registering its probes in
PROBES (base.py); cases.py holds the case generators they share. Each probe makes its cases
(hand-picked ones, moved within their kind by the course seed, and seeded random ones), the GLSL
that calls the function under test, and the expected values from framework.reference (or, for
O'Neil's closed form and the Chapman function, from their float64 models). make_probe(name,
seed) draws them; the seed is the caller's (an entry point's), never read here. A student
release serves its stored probe sets through the expected data (expected.py), which imports this
package, never the reverse.
"""
from . import (camera, closed_form_all, ray_sphere, scattering_closed_form, scattering_lut,  # noqa: F401
               scattering_slow, shadow_split, skyview, terrain)
from .base import (LADDERS, PROBES, UNITS, ProbeSet, fmt, make_probe, probe, probe_arrays,
                   probe_from_arrays, rows)
from .scattering_lut import table_factor

__all__ = ["LADDERS", "PROBES", "UNITS", "ProbeSet", "fmt", "make_probe", "probe", "probe_arrays",
           "probe_from_arrays", "rows", "table_factor"]
