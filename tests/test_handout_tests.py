"""The handout's tables of tests say what the grader grades: written from the specs, numbered as
a grade numbers them, current in the committed handout, and the prose around them states no
points of its own (they drifted from the specs while the prose held them)."""
from __future__ import annotations

import dataclasses
import re

from framework.course.handout_tests import listed_assignments, passes_within, table_of_tests, with_current_tables
from framework.grading.probes import LADDERS, UNITS
from framework.grading.runner import AssignmentReport, numbered
from framework.grading.spec import TestSpec as Spec, load_specs
from framework.grading.worker import failed_all
from framework.layout import ASSIGNMENTS, ASSIGNMENTS_DIR

HANDOUT = ASSIGNMENTS_DIR / "README.md"
ROW = re.compile(r"^\| (\d+\.\d+) (.+?) \| ([\d.]+) \| (.+?) \| (.+?) \|$", re.M)


def test_every_assignment_has_one_table_in_the_handouts_order_and_each_is_current():
    handout = HANDOUT.read_text(encoding="utf-8")
    assert listed_assignments(handout) == list(ASSIGNMENTS)
    assert with_current_tables(handout, load_specs()) == handout, "run `atmos stubs` to write the tables"


def test_a_tables_numbers_and_points_are_those_a_grade_shows():
    specs = load_specs()
    for name, spec in specs.items():
        report = AssignmentReport(name, spec.title, spec.file, 0.0, spec.max_score, 0.0, "",
                                  failed_all(spec, "not run"))
        numbered([report])
        rows = ROW.findall(table_of_tests(spec))
        points = {t.name: t.points for t in spec.tests}
        assert [(number, test) for number, test, *_ in rows] == [(t.number, t.name) for t in report.tests]
        assert [float(p) for _, test, p, *_ in rows] == [points[test] for _, test, *_ in rows]
        assert f"**{spec.max_score:g}**" in table_of_tests(spec)


def test_a_spec_edited_makes_the_handout_stale_until_written_again():
    specs = load_specs()
    handout = HANDOUT.read_text(encoding="utf-8")
    slow = specs["scattering_slow"]
    first = dataclasses.replace(slow.tests[0], points=slow.tests[0].points + 1)
    edited = {**specs, "scattering_slow": dataclasses.replace(slow, tests=(first, *slow.tests[1:]))}
    rewritten = with_current_tables(handout, edited)
    assert rewritten != handout
    assert f"| 4.1 {first.name} | {first.points:g} |" in rewritten
    assert with_current_tables(rewritten, specs) == handout


def test_what_a_comparison_allows_in_the_handouts_words():
    probe = Spec("p", "probe", 5, rtol=0.01, atol=1e-4)
    assert passes_within(probe) == "1% relative + 0.0001 absolute"
    assert passes_within(Spec("p", "probe", 5, rtol=1e-5, atol=1e-5)) == "0.001% relative + 1e-5 absolute"
    assert passes_within(Spec("p", "probe", 5)) == "exact"
    scene = Spec("s", "scene", 6, scene="sunset", tolerance=0.03, size=(64, 48))
    assert passes_within(scene) == "3% a pixel on 99% of the pixels (sunset, 64x48)"


def test_the_checks_prose_of_the_six_assignments_states_no_points():
    handout = HANDOUT.read_text(encoding="utf-8")
    paragraphs = re.findall(r"\*\*How it is checked\.\*\*(.*?)<!-- tests:", handout, re.S)
    assert len(paragraphs) == 6
    for paragraph in paragraphs:
        assert not re.search(r"\d+ points|\d+ each|\(\d+(, \d+)*\)", paragraph), paragraph


def test_a_convergence_test_says_what_its_ladder_allows_not_a_relative_tolerance():
    ladder = Spec("l", "probe", 5, probe="in_scattering_slow_follows_its_samples", rtol=0.1, atol=1e-4)
    assert passes_within(ladder) == ("mean deviation (error over expected + 0.0001) at most 10% with 8 samples; "
                                     "with 2 at least 2x that and at least 0.1% (all or nothing)")
    steeper = Spec("l", "probe", 5, probe="in_scattering_slow_split_follows_its_samples", rtol=0.01,
                   convergence_gain=10)
    assert passes_within(steeper) == ("mean deviation (error over expected) at most 1% with 8 samples; "
                                      "with 2 at least 10x that and at least 0.1% (all or nothing)")


def test_the_ladder_a_table_reads_is_the_one_the_grader_runs(probe_sets):
    ladders = {t.probe: LADDERS[t.probe] for spec in load_specs().values() for t in spec.tests if t.probe in LADDERS}
    assert set(ladders) == set(LADDERS) >= {"in_scattering_slow_follows_its_samples",
                                            "in_scattering_slow_split_follows_its_samples"}
    for name, ladder in ladders.items():
        probe_set = probe_sets(name, 0)
        assert probe_set.sample_ladder == ladder and "{samples}" in probe_set.body, name


def test_an_absolute_tolerance_is_said_in_the_unit_its_probe_declares():
    coordinates = Spec("c", "probe", 8, probe="skyview_coordinates_sky", atol=1e-3)
    assert passes_within(coordinates) == "0.001 rad of view angle"
    roots = Spec("r", "probe", 20, probe="ray_sphere_outside", rtol=1e-5, atol=1e-5)
    assert passes_within(roots) == "0.001% relative + 1e-5 radii"
    assert "0.001 rad of view angle" in HANDOUT.read_text(encoding="utf-8")


def test_the_cameras_tolerance_is_said_in_a_component_of_its_unit_vectors(probe_sets):
    for name in ("camera_ray_hand_picked", "camera_ray_random"):
        assert passes_within(Spec("c", "probe", 30, probe=name, atol=1e-4)) == \
            "0.0001 in each component of the unit vector"
        assert probe_sets(name, 0).scale_name == "in each component of the unit vector"
    rows = [line for line in HANDOUT.read_text(encoding="utf-8").splitlines()
            if line.startswith("| 1.") and "camera_ray:" in line]
    assert rows and all("0.0001 in each component of the unit vector" in row for row in rows)


def test_every_probe_whose_tolerance_is_in_a_unit_of_its_cases_declares_the_unit(probe_sets):
    """A per-case scale (a sphere's radius, how fast the sky-view coordinates change with the
    view angle) makes the absolute tolerance a length or an angle: the unit is declared."""
    probes = {t.probe for spec in load_specs().values() for t in spec.tests if t.kind == "probe"}
    scaled = {name for name in probes if probe_sets(name, 0).scale is not None}
    assert scaled >= {"ray_sphere_outside", "skyview_coordinates_sky", "shadow_interval_random"}
    assert scaled - set(UNITS) == set()
    assert all(probe_sets(name, 0).scale_name == UNITS[name] for name in scaled)
