"""Scene tests: a preset (drawn by the course seed) rendered with the student's file and
compared with the solution's render, on the pixels where the assignment decides the picture;
the lookup table's with an optical-depth table whose depths the course seed perturbs, the
closed form's with coefficients of scale() the course seed moves (scene_draws.course_draw),
the same for both."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...methods import method_info
from ...scene import Method, Scene
from ..expected import slug
from ..feedback import scene_message
from ..image_compare import compare_images, geometry_edges
from ..scene_draws import CourseDraw, course_draw, render_for_test, scene_of_test
from ..spec import TestSpec
from .context import GradingContext
from .result import TestResult, result


class SceneTest:
    def __init__(self, test: TestSpec):
        self.test = test

    def draw(self, context: GradingContext) -> CourseDraw:
        """What the test draws with besides its scene: scene_draws.course_draw."""
        return course_draw(self.test, context.spec.file, context.scene_seed)

    def render(self, context: GradingContext, scene: Scene, method: Method, width: int,
               height: int) -> np.ndarray:
        """The student's picture: (H, W, 3) HDR radiance, row 0 at the top."""
        return render_for_test(context.student, scene, method, width, height, self.draw(context))

    def run(self, context: GradingContext) -> TestResult:
        test, spec = self.test, context.spec
        scene, method = scene_of_test(test, context.scene_seed), test.render_method
        width, height = test.size
        expected, stub, baseline = context.expected.images(spec.assignment, test.name, scene, method, width,
                                                           height, spec.standin, self.draw(context))
        actual = self.render(context, scene, method, width, height)
        match = compare_images(actual, expected, stub, test.tolerance, baseline, geometry_edges(scene, width, height))
        if match.informative == 0:
            return result(test, 1.0, "this scene does not depend on the assignment (check the spec)")
        span = test.full_marks_fraction - test.zero_marks_fraction
        score = (match.fraction - test.zero_marks_fraction) / span
        images = None
        if match.fraction < test.full_marks_fraction and context.images is not None:
            images = save_comparison(context.images, f"{spec.assignment}__{slug(test.name)}",
                                     actual, expected, scene.exposure)
        marks = spec.standin is not None and spec.standin.marks_wrong_segments
        message = scene_message(test, marks, scene, method, actual, expected, match,
                                loop_budget_may_be_the_cause(context, method))
        return result(test, score, message, images)

    def program_files(self, context: GradingContext) -> list[Path]:
        """The files the scene's program (and its table builder, if any) is assembled from."""
        scene, method = scene_of_test(self.test, context.scene_seed), self.test.render_method
        programs = context.student.programs
        files = list(programs.scene_source(scene, method, self.test.size[0] / self.test.size[1]).files)
        builder = method_info(method.name).table_builder
        if builder is not None:
            files += programs.loader.load(builder).files
        return files


def loop_budget_may_be_the_cause(context: GradingContext, method: Method) -> bool:
    """Whether a scene test that fails may fail because llvmpipe cut its loops short: the
    scene runs nested sums in this assignment's own file, and its probes, which loop far
    less, all passed, or a failing probe measured its loops cut short (kinds/probe.COUNT_SPARE_PASSES)."""
    info = method_info(method.name)
    own = context.spec.file in (info.scattering_file, f"{info.bonus}.glsl")
    return bool("llvmpipe" in context.ctx.info["GL_RENDERER"] and info.light_samples and own
                and (context.loops_cut or not context.probes_failed))


def save_comparison(folder: Path, stem: str, actual, expected, exposure: float) -> dict[str, str]:
    """The expected, actual and difference pictures of a failing scene test, as PNGs."""
    from PIL import Image
    from ...image import display_levels
    from ..image_compare import heat_map
    folder.mkdir(parents=True, exist_ok=True)
    safe = np.where(np.isfinite(actual), actual, 0.0)
    pictures = {"expected": display_levels(expected, exposure), "actual": display_levels(safe, exposure),
                "difference": heat_map(actual, expected)}
    names = {}
    for kind, pixels in pictures.items():
        name = f"{stem}__{kind}.png"
        Image.fromarray(pixels, "RGB").save(folder / name)
        names[kind] = name
    return names
