"""Compiling assembled GLSL, with driver messages mapped back to `file.glsl:LINE: message`."""
from __future__ import annotations

import re

import moderngl

from .shader_source import ShaderSource

# Driver log formats: Mesa "0:12(5): error: msg", NVIDIA "0(12) : error C1008: msg",
# AMD and Intel on Windows "ERROR: 0:12: msg".
_MESSAGE_FORMATS = (
    re.compile(r"^\s*(?P<src>\d+):(?P<line>\d+)\(\d+\):\s*(?P<kind>error|warning)\s*:(?P<msg>.*)$", re.I),
    re.compile(r"^\s*(?P<src>\d+)\((?P<line>\d+)\)\s*:\s*(?P<kind>error|warning)\s*\w*\s*:\s*(?P<msg>.*)$", re.I),
    re.compile(r"^\s*(?P<kind>error|warning)\s*:\s*(?P<src>\d+):(?P<line>\d+):\s*(?P<msg>.*)$", re.I),
)


class ShaderCompileError(Exception):
    """Compile or link errors; `messages` are `file.glsl:LINE: error: ...` with the line shown."""

    def __init__(self, messages: list[str]):
        self.messages = messages
        super().__init__("\n".join(messages))


def map_driver_log(log: str, source: ShaderSource) -> list[str]:
    """Turn a driver's error log into messages naming the original file and line."""
    messages = []
    for raw in log.splitlines():
        for pattern in _MESSAGE_FORMATS:
            match = pattern.match(raw)
            if match:
                break
        else:
            continue
        kind = match.group("kind").lower()
        # Mesa lists overload candidates as further, indented "error:" lines: skip them.
        if kind != "error" or match.group("msg").startswith("   "):
            continue
        origin = source.origin(int(match.group("line")))
        text = match.group("msg").strip()
        if origin is None:
            messages.append(f"shader: error: {text}")
        else:
            messages.append(f"{origin.file}:{origin.line}: error: {text}\n"
                            f"    {origin.line:4d} | {origin.text.rstrip()}")
    return messages


def compile_program(ctx: moderngl.Context, vertex: ShaderSource,
                    fragment: ShaderSource) -> moderngl.Program:
    """Compile and link; raise ShaderCompileError with messages mapped to the source files."""
    try:
        return ctx.program(vertex_shader=vertex.text, fragment_shader=fragment.text)
    except moderngl.Error as exc:
        log = str(exc)
        # moderngl names the failing stage on a line of its own, followed by the driver's log.
        stage_logs = re.split(r"^(vertex_shader|fragment_shader)\n=+\n", log, flags=re.M)
        messages: list[str] = []
        for stage, body in zip(stage_logs[1::2], stage_logs[2::2]):
            source = vertex if stage == "vertex_shader" else fragment
            messages += map_driver_log(body, source)
        if not messages:
            if "Linker" in log or "link" in log.lower():
                detail = " ".join(line.strip() for line in log.splitlines()[1:] if line.strip())
                messages = [f"link error: {detail or 'the program did not link'} "
                            f"(a function declared but not defined, or a wrong signature?)"]
            else:
                messages = [f"shader: error: {log.strip()}"]
        raise ShaderCompileError(messages) from None
