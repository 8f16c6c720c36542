"""Frame rates of the demo window, measured with `atmos demo --script ... --stats` under Xvfb:

    python -m framework.bench.demo_fps [--size 640x480] [--frames 20] [--method NAME --samples N]

For noon_horizon, sunset and from_space: the view held still (every frame at full resolution,
the planet's silhouette anti-aliased, then again with --no-antialias) and the sun moving (a
key press a frame: progressive resolution); then a flight from sea level to space (a wheel
notch a frame). Prints the median frame time and the frames per second of each, and the
method the window chose. The first frame is left out (programs compile, tables are built),
and so, for the anti-aliased still view, are the frames that supersampled its silhouette (it
is spread over frames where it takes longer than the window's budget); their number is
printed. Needs xvfb-run (apt-get install xvfb).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

PROJECT = Path(__file__).resolve().parents[2]
PRESETS = ("noon_horizon", "sunset", "from_space")
FLIGHT_NOTCHES = 40        # sea level to about 13 T above the top of the atmosphere


def scripts(frames: int) -> dict[str, tuple[dict, list[str]]]:
    """Each motion's script and the options it runs with."""
    still = {"step": [{"wait": frames}]}
    moving = {"step": [{"wait": 1}] + [{"key": "up"}, {"wait": 1}] * frames}
    flight = {"step": [{"wait": 1}] + [{"scroll": 1}, {"wait": 1}] * FLIGHT_NOTCHES}
    return {"still": (still, []), "still no AA": (still, ["--no-antialias"]),
            "sun moving": (moving, []), "flight": (flight, [])}


def run(scene: str, script: dict, size: str, extra: list[str], folder: Path) -> dict:
    path, stats = folder / "script.json", folder / "stats.json"
    path.write_text(json.dumps(script))
    command = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", sys.executable, "-m",
               "framework.cli", "demo", "--scene", scene, "--size", size, "--script", str(path),
               "--stats", str(stats), *extra]
    result = subprocess.run(command, cwd=folder, capture_output=True, text=True,
                            env={**os.environ, "PYTHONPATH": str(PROJECT)})
    if result.returncode != 0:
        raise SystemExit(f"atmos demo failed: {result.stderr.strip()}")
    data = json.loads(stats.read_text())
    data["frames"] = data["frames"][1:]            # the first frame compiles and builds tables
    return data


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--method", help="a fixed method instead of the automatic choice")
    parser.add_argument("--samples")
    args = parser.parse_args()
    if shutil.which("xvfb-run") is None:
        print("demo_fps: needs xvfb-run (apt-get install xvfb)", file=sys.stderr)
        return 2
    extra = (["--method", args.method] if args.method else []) + \
        (["--samples", args.samples] if args.samples else [])
    print(f"atmos demo at {args.size}, load average {os.getloadavg()[0]:.1f} "
          f"on {os.cpu_count()} CPUs")
    print(f"{'scene':14s} {'motion':11s} {'method':28s} {'median ms':>9s} {'fps':>6s} {'scales':>10s}")
    with tempfile.TemporaryDirectory(prefix="atmos-fps-") as tmp:
        motions = scripts(args.frames)
        # A still view with and without anti-aliasing one after the other (the load of a
        # shared machine drifts), then the motions.
        order = [(name, scene) for scene in PRESETS for name in ("still", "still no AA")] + \
            [("sun moving", scene) for scene in PRESETS] + [("flight", "noon_horizon")]
        for name, scene in order:
            script, options = motions[name]
            frames = run(scene, script, args.size, extra + options, Path(tmp))["frames"]
            note = ""
            if name == "still":
                # The frames that supersampled the silhouette, then those that only show it.
                smoothing = next((i for i, f in enumerate(frames) if f["antialiased"]), len(frames))
                note = f"  (the first {smoothing} supersampled the silhouette)"
                frames = frames[smoothing:] or frames
            times = sorted(f["ms"] for f in frames)
            median = times[len(times) // 2]
            scales = sorted({f["scale"] for f in frames})
            method = frames[-1]["method"]
            print(f"{scene:14s} {name:11s} {method:28s} {median:9.1f} {1000.0 / median:6.1f} "
                  f"{','.join(map(str, scales)):>10s}{note}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
