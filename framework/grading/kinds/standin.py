"""Stand-in scene tests: the scene tests of the assignments that come before any scattering
code (camera, ray_sphere, terrain), drawn with the student's code for what they compute and a
record of the reference for everything after it (grading/standins.py)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...scene import Method, Scene
from ..standins import render_standin
from .context import GradingContext
from .scene import SceneTest


class StandinSceneTest(SceneTest):
    def render(self, context: GradingContext, scene: Scene, method: Method, width: int,
               height: int) -> np.ndarray:
        spec = context.spec
        records = context.expected.records(spec.assignment, self.test.name, scene, method, width, height)
        return render_standin(context.student, spec.standin, records, scene, method, width, height)

    def program_files(self, context: GradingContext) -> list[Path]:
        standin = context.spec.standin
        return list(context.student.programs.loader.load("standin.frag", {standin.define: 1},
                                                         dict(standin.files)).files)
