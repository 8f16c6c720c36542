"""The test kinds (framework/grading/kinds/) on hand-made cases: a fake program answers, so
each kind's run() is checked against scores and messages worked out by hand."""
from types import SimpleNamespace

import numpy as np
import pytest

from framework.grading.kinds import (ConvergenceTest, GradingContext, ProbeTest, SceneTest, StandinSceneTest,
                                     Status, kind_of)
from framework.grading.kinds import standin as standin_kind
from framework.grading.kinds.probe import COUNT_SPARE_PASSES, SPARE_PASSES
from framework.grading.probes import ProbeSet
import framework.grading.spec as specs
from framework.grading.spec import AssignmentSpec, SpecError, Standin, load_spec, load_specs

EXPECTED = np.array([[1.0, 2.0], [3.0, 4.0], [-1.0, -1.0], [0.5, 0.25]])


def probe_set(**changes) -> ProbeSet:
    values = dict(includes=["ray_sphere.glsl"], body="result = vec4(0.0);", inputs=[np.zeros((4, 4))],
                  expected=EXPECTED, calls=[f"case({i})" for i in range(4)])
    return ProbeSet(**{**values, **changes})


class Answers:
    """A prober whose program answers `answers[body]` (n x 4), whatever the inputs; its loops
    leave every pass that a probe's count of them asks for (probe.COUNT_SPARE_PASSES)."""

    def __init__(self, answers: dict[str, np.ndarray]):
        self.answers, self.bodies = answers, []

    def run(self, includes, body, inputs, uniforms, textures, defines):
        counted = body.endswith(COUNT_SPARE_PASSES)
        body = body.removesuffix(COUNT_SPARE_PASSES)
        self.bodies.append(body)
        answers = np.pad(self.answers[body], ((0, 0), (0, 4 - self.answers[body].shape[1])))
        if counted:
            answers[:, 3] = SPARE_PASSES
        return answers


def context(spec: AssignmentSpec, probes: dict | None = None, prober=None, student=None, expected=None):
    source = SimpleNamespace(probe=lambda name, seed: probes[name])
    return GradingContext(spec, 0, 0, SimpleNamespace(info={"GL_RENDERER": "llvmpipe"}), student, expected,
                          source, prober, None)


def probe_test(**changes) -> specs.TestSpec:
    return specs.TestSpec(**{**dict(name="roots", kind="probe", points=20, probe="roots", rtol=1e-5, atol=1e-5),
                       **changes})


def test_a_probe_all_right_scores_full_marks():
    test = probe_test()
    spec = AssignmentSpec("ray_sphere", "Ray-sphere", "ray_sphere.glsl", 30.0, (test,))
    graded = ProbeTest(test).run(context(spec, {"roots": probe_set()}, Answers({"result = vec4(0.0);": EXPECTED})))
    assert (graded.score, graded.max_score, graded.status) == (20.0, 20.0, Status.PASSED)
    assert graded.output == "all 4 cases correct"


def test_a_probe_with_one_case_of_four_wrong_keeps_half_its_points():
    """Partial credit 2 (1 - 1/4) - 1 = 0.5 of 20 points; the message counts and shows the case."""
    test = probe_test()
    spec = AssignmentSpec("ray_sphere", "Ray-sphere", "ray_sphere.glsl", 30.0, (test,))
    got = EXPECTED.copy()
    got[1] = [3.0, 4.5]
    graded = ProbeTest(test).run(context(spec, {"roots": probe_set()}, Answers({"result = vec4(0.0);": got})))
    assert (graded.score, graded.status) == (10.0, Status.FAILED)
    lines = graded.output.splitlines()
    assert lines[0] == "1 of 4 cases wrong (tolerance 1e-05 + 1e-05 x |expected|)."
    assert "  case(1): expected" in graded.output and "case(0)" not in graded.output


def test_a_probe_with_half_its_cases_wrong_scores_nothing():
    test = probe_test()
    spec = AssignmentSpec("ray_sphere", "Ray-sphere", "ray_sphere.glsl", 30.0, (test,))
    got = EXPECTED + np.array([[1.0], [1.0], [0.0], [0.0]])
    graded = ProbeTest(test).run(context(spec, {"roots": probe_set()}, Answers({"result = vec4(0.0);": got})))
    assert graded.score == 0.0 and graded.output.startswith("2 of 4 cases wrong")


LADDER_BODY = "result = vec4(integral({samples}));"


def ladder_answers(at_2: float, at_8: float) -> Answers:
    return Answers({"result = vec4(integral(2));": np.full((4, 1), at_2),
                    "result = vec4(integral(8));": np.full((4, 1), at_8)})


@pytest.mark.parametrize("at_2, at_8, score", [
    (1.1, 1.001, 10.0),      # 10% then 0.1%: a 100-fold fall, within rtol at 8
    (1.001, 1.001, 0.0),     # the same at both counts: the sample counts are not used
    (1.1, 1.05, 0.0),        # 5% at 8 samples: outside rtol
])
def test_a_convergence_ladder_needs_the_last_count_close_and_a_fall_from_the_first(at_2, at_8, score):
    test = probe_test(name="integral", probe="integral", points=10, rtol=0.01, atol=0.0)
    spec = AssignmentSpec("scattering_slow", "Slow", "scattering_slow.glsl", 30.0, (test,))
    probes = {"integral": probe_set(body=LADDER_BODY, expected=np.ones((4, 1)), sample_ladder=(2, 8))}
    prober = ladder_answers(at_2, at_8)
    ctx = context(spec, probes, prober)
    kind = kind_of(test, ctx)
    assert type(kind) is ConvergenceTest
    graded = kind.run(ctx)
    assert graded.score == score and prober.bodies == ["result = vec4(integral(2));", "result = vec4(integral(8));"]
    assert graded.output.startswith("converges as a quadrature does" if score else
                                    "Mean deviation from the converged float64 integral: ")
    assert "10.000% with 2 samples" in graded.output if at_2 == 1.1 else "0.100% with 2 samples" in graded.output


def scene_test() -> specs.TestSpec:
    return specs.TestSpec(name="scene: sunset", kind="scene", points=10, scene="sunset", size=(8, 8))


def scene_images(wrong_rows: int):
    expected, stub = np.ones((8, 8, 3)), np.zeros((8, 8, 3))
    actual = expected.copy()
    actual[:wrong_rows] = 0.0
    return expected, stub, actual


@pytest.mark.parametrize("wrong_rows, points, first_line", [
    (0, 10.0, "100.0% of the 64 pixels this assignment decides are within 2% of the solution's "
              "(full marks from 99%, none at 50% or less)."),
    # 48 of 64 pixels right: (0.75 - 0.5) / (0.99 - 0.5) of 10 points
    (2, 5.1, "75.0% of the 64 pixels this assignment decides are within 2% of the solution's "
             "(full marks from 99%, none at 50% or less)."),
    (4, 0.0, "50.0% of the 64 pixels this assignment decides are within 2% of the solution's "
             "(full marks from 99%, none at 50% or less)."),
])
def test_a_scene_scores_the_share_of_decided_pixels_that_match(wrong_rows, points, first_line):
    test = scene_test()
    spec = AssignmentSpec("scattering_slow", "Slow", "scattering_slow.glsl", 30.0, (test,))
    expected, stub, actual = scene_images(wrong_rows)
    student = SimpleNamespace(render=lambda scene, method, w, h: SimpleNamespace(hdr=actual))
    images = SimpleNamespace(images=lambda *args: (expected, stub, None))
    ctx = context(spec, student=student, expected=images)
    assert type(kind_of(test, ctx)) is SceneTest
    graded = kind_of(test, ctx).run(ctx)
    assert graded.score == points and graded.output.splitlines()[0] == first_line


def test_a_scene_the_assignment_does_not_decide_says_so():
    test = scene_test()
    spec = AssignmentSpec("scattering_slow", "Slow", "scattering_slow.glsl", 30.0, (test,))
    same = np.ones((8, 8, 3))
    student = SimpleNamespace(render=lambda scene, method, w, h: SimpleNamespace(hdr=same))
    ctx = context(spec, student=student, expected=SimpleNamespace(images=lambda *args: (same, same, None)))
    graded = SceneTest(test).run(ctx)
    assert graded.score == 10.0 and graded.output == "this scene does not depend on the assignment (check the spec)"


def test_a_standin_scene_draws_the_students_code_over_the_records(monkeypatch):
    """The stand-in kind compares the picture drawn on the reference's records, not a render."""
    test = scene_test()
    on_record = Standin("STANDIN_CAMERA", (("GEOMETRY", "nothing.glsl"), ("SURFACE", "nothing.glsl")))
    spec = AssignmentSpec("camera", "Camera", "camera.glsl", 30.0, (test,), standin=on_record)
    expected, stub, actual = scene_images(2)
    records = {"radiance": np.zeros(1)}
    drawn = []

    def standin(renderer, given_standin, given, scene, method, width, height):
        drawn.append((given_standin.define, given is records, width, height))
        return actual

    monkeypatch.setattr(standin_kind, "render_standin", standin)
    data = SimpleNamespace(images=lambda *args: (expected, stub, None), records=lambda *args: records)
    ctx = context(spec, student=SimpleNamespace(render=None), expected=data)
    assert type(kind_of(test, ctx)) is StandinSceneTest
    graded = kind_of(test, ctx).run(ctx)
    assert drawn == [("STANDIN_CAMERA", True, 8, 8)] and graded.score == 5.1


def test_the_specs_say_which_assignments_draw_on_a_record():
    on_record = {name: spec.standin for name, spec in load_specs().items() if spec.standin}
    assert {name: s.define for name, s in on_record.items()} == {
        "camera": "STANDIN_CAMERA", "ray_sphere": "STANDIN_RAY_SPHERE", "terrain": "STANDIN_TERRAIN"}
    assert dict(on_record["terrain"].files) == {"GEOMETRY": "geometry.glsl", "SURFACE": "terrain.glsl"}
    assert [name for name, s in on_record.items() if s.marks_wrong_segments] == ["ray_sphere"]


@pytest.mark.parametrize("table, message", [
    ('define = "STANDIN_SKY"\nfiles = { GEOMETRY = "geometry.glsl", SURFACE = "nothing.glsl" }',
     "camera.toml: standin: define must be one of STANDIN_CAMERA, STANDIN_RAY_SPHERE, STANDIN_TERRAIN, "
     "got 'STANDIN_SKY'"),
    ('define = "STANDIN_CAMERA"\nfiles = { GEOMETRY = "no_such.glsl", SURFACE = "nothing.glsl" }',
     "camera.toml: standin: files must name a framework shader or an assignment's file for each of "
     "GEOMETRY, SURFACE"),
    ('define = "STANDIN_CAMERA"', "camera.toml: standin: missing 'files'"),
])
def test_a_malformed_standin_is_one_line_naming_the_spec(tmp_path, table, message):
    text = (specs.SPEC_DIR / "camera.toml").read_text()
    start = text.index("[standin]")
    end = text.index("[[test]]")
    (tmp_path / "camera.toml").write_text(text[:start] + "[standin]\n" + table + "\n\n" + text[end:])
    with pytest.raises(SpecError) as refused:
        load_spec("camera", tmp_path)
    assert str(refused.value) == message
