"""The solution's renders that scene tests compare with: rendered on the grading machine,
cached on disk by a hash of the assembled sources, the framework's Python that draws them (how
much of a table a pass draws, say), the scene, the method, what the scene test draws with
besides the scene (scene_draws.course_draw: the factor on the optical-depth table's depths, the
coefficients of scale()) and the driver."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from ..cache_file import made_once, write_atomically
from ..gl_context import renderer_name
from ..methods import method_info
from ..renderer import Renderer
from ..scene import Method, Scene, scene_to_toml
from ..source_digest import framework_digest
from ..uniforms import scene_uniforms
from .scene_draws import CourseDraw, render_for_test, scene_table_factors


class ReferenceImages:
    def __init__(self, cache_dir: Path):
        """`cache_dir`: the course's cache folder (Course.cache_dir)."""
        self.cache_dir = cache_dir / "reference-images"

    def key(self, renderer: Renderer, scene: Scene, method: Method, width: int, height: int,
            draw: CourseDraw = CourseDraw()) -> str:
        program_source = renderer.programs.scene_source(scene, method, width / height).text
        builder = method_info(method.name).table_builder
        if builder is not None:
            program_source += renderer.programs.loader.load(builder).text
        uniforms = scene_uniforms(scene, method, width, height) | draw.uniforms()
        parts = [program_source, scene_to_toml(scene), json.dumps(uniforms, sort_keys=True, default=str),
                 repr(method), renderer_name(renderer.ctx), framework_digest()]
        if draw.table_field:        # the factors themselves: what the table holds, whatever drew them
            factors = scene_table_factors(draw.table_field, method.table_size)
            parts.append(hashlib.sha256(factors.tobytes()).hexdigest())
        return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:32]

    def get(self, renderer: Renderer, scene: Scene, method: Method, width: int, height: int,
            draw: CourseDraw = CourseDraw()) -> np.ndarray:
        """`renderer`'s picture of the scene drawn with `draw` (scene_draws.render_for_test)."""
        key = self.key(renderer, scene, method, width, height, draw)
        path = self.cache_dir / f"{key}.npy"

        def read() -> np.ndarray | None:
            try:
                return np.load(path) if path.exists() else None
            except (OSError, ValueError):
                return None     # a damaged cache entry is rendered again
        return made_once(self.cache_dir, key, read,
                         lambda: render_for_test(renderer, scene, method, width, height, draw),
                         lambda hdr: write_atomically(path, lambda file: np.save(file, hdr)))
