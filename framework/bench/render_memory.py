"""Peak memory of a large render and of its PNG, against the size of the HDR frame itself.

    python -m framework.bench.render_memory [--size 8192 8192] [--scene from_space] [--samples 2]

Prints, in MB: the frame (width x height x 3 float32), the peak of what Python allocated
(tracemalloc: numpy's arrays, the read-back strips, the PNG encoder's input) while rendering and
while writing the PNG, and the process's peak resident size (getrusage), which also holds the
OpenGL driver's framebuffer (RGBA float32; in main memory on Mesa's llvmpipe).
"""
from __future__ import annotations

import argparse
import resource
import tempfile
import time
import tracemalloc
from pathlib import Path

from ..gl_context import create_context, renderer_name
from ..image import save_png
from ..renderer import Renderer
from ..scene import Method, preset

MB = 1e6


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / MB    # Linux: KiB


def _traced(label: str, frame_mb: float, work):
    tracemalloc.reset_peak()
    start = time.perf_counter()
    result = work()
    _, peak = tracemalloc.get_traced_memory()
    print(f"{label:10s} {time.perf_counter() - start:7.1f} s   Python peak {peak / MB:8.0f} MB "
          f"({peak / MB / frame_mb:4.2f} x frame)   process peak {_peak_rss_mb():8.0f} MB")
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, nargs=2, default=(8192, 8192), metavar=("W", "H"))
    parser.add_argument("--scene", default="from_space")
    parser.add_argument("--method", default="closed")
    parser.add_argument("--samples", type=int, default=2)
    args = parser.parse_args(argv)
    width, height = args.size
    scene, method = preset(args.scene), Method(args.method, args.samples, args.samples)
    frame_mb = width * height * 3 * 4 / MB
    ctx = create_context()
    try:
        renderer = Renderer(ctx)
        renderer.render(scene, method, 16, 16)              # compile outside the measurement
        print(f"{scene.name}, {method.label}, {width}x{height} on {renderer_name(ctx)}")
        print(f"frame {frame_mb:.0f} MB; process before rendering {_peak_rss_mb():.0f} MB")
        tracemalloc.start()
        frame = _traced("render", frame_mb, lambda: renderer.render(scene, method, width, height))
        with tempfile.TemporaryDirectory() as out:
            _traced("save_png", frame_mb, lambda: save_png(Path(out) / "frame.png", frame.hdr, scene.exposure))
        tracemalloc.stop()
    finally:
        ctx.release()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
