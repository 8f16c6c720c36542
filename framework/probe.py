"""Calling GLSL functions directly: many inputs in a float texture, one result per texel.

A probe is a few lines of GLSL that read vec4 inputs `in0`..`in3` and assign a vec4
`result`, compiled with the given files included, e.g.
    result = vec4(ray_sphere(in0.xyz, in1.xyz, in0.w), 0.0, 0.0);
"""
from __future__ import annotations

import moderngl
import numpy as np

from .gl_context import make_current
from .programs import ProgramCache
from .uniforms import set_uniforms

ROW_TEXELS = 256
MAX_INPUTS = 4

PROBE_TEMPLATE = """#version 330 core
#include "atmosphere.glsl"
{includes}
{samplers}
layout(location = 0) out vec4 probe_result;
void main() {{
    ivec2 texel = ivec2(gl_FragCoord.xy);
{fetches}
    vec4 result = vec4(0.0);
    {{
{body}
    }}
    probe_result = result;
}}
"""


def probe_source(includes: list[str], body: str, inputs: int) -> str:
    return PROBE_TEMPLATE.format(
        includes="\n".join(f'#include "{name}"' for name in includes),
        samplers="\n".join(f"uniform sampler2D u_probe_in{i};" for i in range(inputs)),
        fetches="\n".join(f"    vec4 in{i} = texelFetch(u_probe_in{i}, texel, 0);" for i in range(inputs)),
        body="\n".join("        " + line for line in body.strip().splitlines()))


class Prober:
    """Runs probes with the sources of one ProgramCache (so student files shadow solutions)."""

    def __init__(self, ctx: moderngl.Context, programs: ProgramCache):
        self.ctx = ctx
        self.programs = programs

    def run(self, includes: list[str], body: str, inputs: list[np.ndarray],
            uniforms: dict[str, object] | None = None,
            textures: dict[str, moderngl.Texture] | None = None,
            defines: dict[str, int] | None = None) -> np.ndarray:
        """The (n, 4) float32 results of `body` for n rows of (n, 4) inputs, compiled with
        `defines` (a scene's, e.g. HAS_MIE, so the probe computes the scene's model)."""
        make_current(self.ctx)
        if not 1 <= len(inputs) <= MAX_INPUTS:
            raise ValueError(f"a probe takes 1..{MAX_INPUTS} input arrays")
        rows = [np.asarray(a, dtype=np.float32).reshape(-1, 4) for a in inputs]
        count = len(rows[0])
        width = min(count, ROW_TEXELS)
        height = -(-count // width)
        program = self.programs.get_text(probe_source(includes, body, len(rows)), "probe", defines)
        units = []
        for i, data in enumerate(rows):
            padded = np.zeros((width * height, 4), dtype=np.float32)
            padded[:count] = data
            texture = self.ctx.texture((width, height), 4, padded.tobytes(), dtype="f4")
            texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
            texture.use(i)
            units.append(texture)
            set_uniforms(program, {f"u_probe_in{i}": i})
        for j, (name, texture) in enumerate((textures or {}).items(), start=len(rows)):
            texture.use(j)
            set_uniforms(program, {name: j})
        set_uniforms(program, uniforms or {})
        target = self.ctx.texture((width, height), 4, dtype="f4")
        framebuffer = self.ctx.framebuffer(color_attachments=[target])
        framebuffer.use()
        vao = self.ctx.vertex_array(program, [])
        vao.render(moderngl.TRIANGLES, vertices=3)
        result = np.frombuffer(framebuffer.read(components=4, dtype="f4"), dtype=np.float32)
        for obj in (vao, framebuffer, target, *units):
            obj.release()
        return result.reshape(-1, 4)[:count].copy()
