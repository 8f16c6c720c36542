"""The `atmos` command: a thin layer over the library; every error is one clear message."""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from .gl_context import ContextUnavailable
from .grading.course import Course, CourseError
from .scene import SceneError
from .shader_program import ShaderCompileError
from .shader_source import ShaderSourceError
from .grading.spec import SpecError
from .stubs import StubError

USER_ERRORS = (SceneError, ShaderSourceError, ShaderCompileError, ContextUnavailable, StubError, SpecError, OSError,
               CourseError)


def parse_size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, e.g. 128x96, got {text!r}") from None
    if not (1 <= width <= 8192 and 1 <= height <= 8192):
        raise argparse.ArgumentTypeError(f"image size must be 1..8192 pixels a side, got {text!r}")
    return width, height


def parse_samples(text: str) -> tuple[int, int | None]:
    try:
        values = [int(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected N or N,M, e.g. 16,8, got {text!r}") from None
    if len(values) not in (1, 2):
        raise argparse.ArgumentTypeError(f"expected N or N,M, got {text!r}")
    return values[0], (values[1] if len(values) == 2 else None)


def parse_max_error(text: str) -> float:
    """--max-error PCT as a fraction: a number of percent above 0 and at most 100."""
    try:
        percent = float(text)
    except ValueError:
        percent = math.nan
    if not 0.0 < percent <= 100.0:
        raise SceneError(f"--max-error: expected a percentage above 0 and at most 100, e.g. 1 "
                         f"for 1%, got {text!r}")
    return percent / 100.0


def add_picture_options(p: argparse.ArgumentParser) -> None:
    from .image import DEFAULT_TONE_MAP, TONE_MAPS, WHITE_POINT
    p.add_argument("--tone-map", choices=TONE_MAPS, default=DEFAULT_TONE_MAP,
                   help="display mapping of x = exposure I: hue (the default; the brightest channel "
                        "m shows 1 - exp(-m), the others keep their ratio to it, c = x (1 - exp(-m)) / m, "
                        f"then c + (1 - c) max(0, 1 - {WHITE_POINT:g} / m): only beyond m = {WHITE_POINT:g} "
                        "towards white), "
                        "oneil (1 - exp(-x) per channel, O'Neil's; a bright glow turns white), "
                        "filmic (ACES curve + sRGB), srgb (1 - exp(-x) + sRGB)")


def method_from_args(name: str, samples: tuple[int, int | None] | None,
                     table_size: tuple[int, int] | None):
    from .scene import Method
    view, light = samples if samples else (Method.view_samples, None)
    return Method(name, view, light if light is not None else view,
                  table_size or Method.table_size)


def cmd_scenes(args) -> int:
    from .scene import preset, preset_names
    for name in preset_names():
        print(f"{name:20s} {preset(name).description}")
    return 0


def cmd_methods(args) -> int:
    from .methods import listing
    for line in listing(args.course.release):
        print(line)
    return 0


def cmd_render(args) -> int:
    from .gl_context import create_context, renderer_name
    from .antialias import antialiased
    from .image import save_hdr, save_png
    from .renderer import Renderer, loop_limit_warning
    from .scene import preset
    max_error = parse_max_error(args.max_error) if args.max_error is not None else None
    if max_error is not None and args.samples is not None:
        raise SceneError("--max-error chooses the sample counts, so it takes no --samples "
                         "(--method NAME --max-error PCT chooses that method's samples)")
    if max_error is None and args.method is None and args.samples is None \
            and args.source is None and not args.course.release:
        # Neither a method nor samples asked for: the fastest within the default accuracy
        # (the slow integral's default N shows bands at a shadow's edge, e.g. at twilight).
        # A student's files (--source, or a student's release) render with their own slow
        # integral.
        from .accuracy import DEFAULT_MAX_ERROR
        max_error = DEFAULT_MAX_ERROR
    scene = preset(args.scene)
    method = method_from_args(args.method or "slow", args.samples, args.table_size)
    met = True
    ctx = create_context()
    try:
        renderer = Renderer(ctx, args.source, release=args.course.release)
        width, height = args.size
        if max_error is not None:
            from .choice_cache import cached_choice
            choice = cached_choice(args.course.cache_dir, renderer, scene, max_error, width, height,
                                   [args.method] if args.method else list(names_of(args.course)),
                                   args.table_size or method.table_size, retime=args.retime)
            print(choice.describe(scene.name), flush=True)
            method, met = choice.method, choice.met
        warning = loop_limit_warning(ctx, method)
        if warning:
            print(warning, file=sys.stderr)
        frame = renderer.render(scene, method, width, height)
        # The picture's silhouette is supersampled; the .npy keeps the radiance as rendered.
        picture = frame.hdr if args.no_antialias else antialiased(renderer, scene, method, frame.hdr)
        name = renderer_name(ctx)
        # The sky-view method says whether its table or the ray march drew the view.
        path = f" ({renderer.pre_passes['skyview'].last_path})" if method.name == "skyview" else ""
    finally:
        ctx.release()
    out = args.out or Path(f"{scene.name}_{method.name}.png")
    save_png(out, picture, scene.exposure, args.tone_map)
    if args.hdr:
        save_hdr(args.hdr, frame.hdr)
    gpu = "GPU time unknown (first draw)" if math.isnan(frame.gpu_ms) else f"GPU {frame.gpu_ms:.2f} ms"
    print(f"{scene.name}: {method.label}{path}, {width}x{height}, {gpu} "
          f"on {name} -> {out}" + (f", {args.hdr}" if args.hdr else ""))
    return 0 if met else 1


def cmd_gallery(args) -> int:
    from .gallery import run_gallery
    return run_gallery(args.out, args.size, args.samples, args.scenes, args.method, args.html,
                       args.tone_map, args.course.release)


def staff_only(command: str, course: Course) -> int | None:
    """Exit status 2, said in one line, for a staff command run in the student release."""
    if not course.release:
        return None
    print(f"atmos {command}: needs the staff repository (with solutions/); this copy of the course "
          f"is the student release", file=sys.stderr)
    return 2


def submission_problem(folder: Path) -> str | None:
    """Why `folder` cannot be graded at all (missing, not a folder, no GLSL file), else None."""
    from .layout import ASSIGNMENTS
    if not folder.exists():
        return f"{folder}: no such folder"
    if not folder.is_dir():
        return f"{folder} is not a folder; give the folder that holds your .glsl files"
    if not any((folder / f"{name}.glsl").exists() for name in ASSIGNMENTS):
        return (f"{folder} has none of the assignment files ({', '.join(f'{n}.glsl' for n in ASSIGNMENTS)}); "
                f"give the folder that holds them")
    return None


def cmd_grade(args) -> int:
    import dataclasses
    import tempfile
    from .grading.watch import SaidOnce, watch
    from .grading import reports
    from .course.submission_upload import misnamed
    from .grading.runner import grade_submission
    from .layout import ASSIGNMENTS
    unknown = [a for a in args.assignment or [] if a not in ASSIGNMENTS]
    if unknown:
        raise SceneError(f"unknown assignment {unknown[0]!r}; choose one of {', '.join(ASSIGNMENTS)}")
    if args.fail_under is not None and not 0 <= args.fail_under <= 100:
        raise SceneError(f"--fail-under is a percentage from 0 to 100, got {args.fail_under:g}")
    problem = submission_problem(args.submission)
    if problem:
        raise SceneError(problem)
    percent = [0.0]
    said = SaidOnce()

    def grade_once() -> None:
        with tempfile.TemporaryDirectory(prefix="atmos-images-") as images:
            grade = grade_submission(args.submission, args.assignment,
                                     Path(images) if args.html else None, args.jobs, args.time_limit,
                                     leaderboard=not args.no_leaderboard, course=args.course)
            grade.notes += misnamed(args.submission)
            # Under --watch a note is said on the first grading it appears in, not on every save.
            print(reports.terminal_summary(dataclasses.replace(grade, notes=said.new(grade.notes))), flush=True)
            if args.json:
                reports.write_json(grade, args.json)
                print(f"JSON report: {args.json.resolve()}")
            if args.gradescope:
                reports.write_gradescope(grade, args.gradescope)
                print(f"Gradescope results: {args.gradescope.resolve()}")
            if args.html:
                path = reports.write_html(grade, args.html, Path(images))
                print(f"HTML report: {path.resolve()} (open it in a browser)")
        percent[0] = graded_percent(grade)

    if args.watch:
        watch(args.submission, grade_once)
        return 0
    grade_once()
    if args.fail_under is not None and percent[0] < args.fail_under:
        print(f"atmos grade: {percent[0]:.1f}% of the points graded is below --fail-under {args.fail_under:g}%",
              file=sys.stderr)
        return 1
    return 0


def graded_percent(grade) -> float:
    """The percent --fail-under compares: of the course's assignments graded, or of the bonus
    assignments where only those were graded."""
    if grade.max_score:
        return 100.0 * grade.score / grade.max_score
    if grade.bonus_max_score:
        return 100.0 * grade.bonus_score / grade.bonus_max_score
    return 0.0


def cmd_stubs(args) -> int:
    from .course.handout_tests import handout_with_current_tables, write_tables
    from .layout import ASSIGNMENTS_DIR
    from .stubs import drifted, write_stubs
    refused = staff_only("stubs", args.course)
    if refused:
        return refused
    handout = ASSIGNMENTS_DIR / "README.md"
    if args.check:
        stale = drifted()
        if handout_with_current_tables(handout) != handout.read_text(encoding="utf-8"):
            stale.append("README.md (the tables of tests)")
        if stale:
            print("assignments/ has drifted from solutions/ and the specs: " + ", ".join(stale)
                  + "; run `atmos stubs` to regenerate", file=sys.stderr)
            return 1
        print("assignments/ matches solutions/ and the specs")
        return 0
    changed = [f"assignments/{n}" for n in write_stubs(force=args.force)]
    if write_tables(handout):
        changed.append("the tables of tests in assignments/README.md")
    print("wrote " + (", ".join(changed) if changed else "nothing (up to date)"))
    return 0


def cmd_demo(args) -> int:
    from .demo import resolve_source, run_demo
    if args.source == "solutions":
        refused = staff_only("demo --source solutions", args.course)
        if refused:
            return refused
    from .demo.app import DemoOptions
    max_error = parse_max_error(args.max_error)
    if args.record_fps <= 0.0:
        raise SceneError(f"--record-fps: expected a positive number of frames a second, "
                         f"got {args.record_fps}")
    chosen = args.method is None and args.samples is None and args.table_size is None
    method = None if chosen else method_from_args(args.method or "slow", args.samples, args.table_size)
    options = DemoOptions(hud=not args.no_hud, max_error=max_error,
                          progressive=not args.no_progressive, stats=args.stats,
                          record=args.record, record_fps=args.record_fps, tone_map=args.tone_map,
                          antialias=not args.no_antialias, methods=demo_methods(args.course.release),
                          release=args.course.release)
    return run_demo(args.scene, resolve_source(args.source), method, args.script, args.size,
                    args.out, options)


def demo_methods(release: bool) -> tuple[str, ...]:
    """The automatic choice's candidates in the window: in a student release the methods whose
    integrals the student writes (the course's and the bonus assignments'), everywhere else
    every method (an empty tuple)."""
    from .methods import ALL_METHODS
    if not release:
        return ()
    return tuple(i.name for i in ALL_METHODS if (i.course or i.bonus) and not i.staff_only)


def cmd_bench(args) -> int:
    import dataclasses
    from .bench import SECTIONS, BenchPlan, run_bench
    if args.profile:
        from .bench import profile
        from .scene import preset
        frames = profile.FRAMES if args.frames is None else max(args.frames, 1)
        presets = tuple(args.scenes) if args.scenes else profile.PRESETS
        for name in presets:
            preset(name)                       # an unknown name is a SceneError, said clearly
        profile.run_profile(presets, args.size or profile.SIZE, frames, args.out or profile.RESULTS,
                            release=args.course.release)
        return 0
    args.out = args.out or Path("bench_results")
    plan = BenchPlan.quick(args.course.release) if args.quick else BenchPlan.full(args.course.release)
    changes = {}
    if args.size:
        changes["size"] = args.size
    if args.scenes:
        from .scene import preset
        for name in args.scenes:
            preset(name)                       # an unknown name is a SceneError, said clearly
        changes["presets"] = changes["methods_presets"] = tuple(args.scenes)
    if args.method:
        changes["methods"] = tuple(args.method)
    if args.frames is not None:
        if args.frames < 1:
            print(f"atmos bench: --frames must be at least 1, got {args.frames}", file=sys.stderr)
            return 2
        changes["frames"] = args.frames
    if args.validity_map:
        changes["sections"] = ("validity",)
    elif args.only:
        unknown = sorted(set(args.only) - set(SECTIONS))
        if unknown:
            print(f"atmos bench: unknown section {unknown[0]!r}; choose from {', '.join(SECTIONS)}",
                  file=sys.stderr)
            return 2
        changes["sections"] = tuple(s for s in SECTIONS if s in args.only)
    run_bench(args.out, dataclasses.replace(plan, **changes), progress=not args.no_progress)
    return 0


def cmd_release(args) -> int:
    refused = staff_only("release", args.course)
    if refused:
        return refused
    from .course.release import ReleaseError, make_release
    try:
        summary = make_release(args.out, replace=args.replace, course=args.course)
    except ReleaseError as exc:
        print(f"atmos release: {exc}", file=sys.stderr)
        return 2
    print(summary.describe())
    return 0


def cmd_gradescope(args) -> int:
    refused = staff_only("gradescope", args.course)
    if refused:
        return refused
    from .course.gradescope import AutograderError, make_autograder
    try:
        names = make_autograder(args.out, leaderboard=not args.no_leaderboard)
    except AutograderError as exc:
        print(f"atmos gradescope: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {args.out}: setup.sh, run_autograder and {len(names) - 2} files of the project "
          f"(solutions and every test included: for Gradescope only, never for students)")
    return 0


def cmd_grade_class(args) -> int:
    refused = staff_only("grade-class", args.course)
    if refused:
        return refused
    from .course.class_grading import grade_class
    from .layout import ASSIGNMENTS
    unknown = [a for a in args.assignments or [] if a not in ASSIGNMENTS]
    if unknown:
        raise SceneError(f"unknown assignment {unknown[0]!r}; choose one of {', '.join(ASSIGNMENTS)}")
    from .course.gradescope import available_cores
    jobs = args.jobs if args.jobs is not None else available_cores()
    if jobs < 1:
        raise SceneError("--jobs must be at least 1")
    report = grade_class(args.submissions, args.out, jobs=jobs, regrade=args.regrade,
                         leaderboard=not args.no_leaderboard, time_limit=args.time_limit,
                         assignments=args.assignments, progress=not args.quiet, html=not args.no_html,
                         course=args.course)
    print(report.summary)
    print(report.describe())
    return 0


def cmd_bench_class(args) -> int:
    import json
    from .course.throughput import bench
    results = bench(args.students, args.jobs, not args.no_leaderboard, course=args.course)
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))
    return 0


def build_parser(course: Course) -> argparse.ArgumentParser:
    """The command line of `course` (its methods are the choices of --method)."""
    methods = names_of(course)
    parser = argparse.ArgumentParser(prog="atmos", description="Real-time atmospheric scattering course framework")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("scenes", help="list the scene presets")
    p.set_defaults(run=cmd_scenes)

    p = sub.add_parser("methods", help="list the scattering methods: what each models, its cost per pixel")
    p.set_defaults(run=cmd_methods)

    p = sub.add_parser("render", help="render one scene with one method to PNG (and .npy HDR)")
    p.add_argument("--scene", required=True, help="preset name (see `atmos scenes`) or a scene .toml")
    p.add_argument("--method", choices=methods,
                   help="see `atmos methods` (without --max-error: N = 16 unless --samples; "
                        "with it, only this method's samples are chosen)")
    p.add_argument("--samples", type=parse_samples,
                   help="N (view) or N,M (view, light), default 16; alone, for the slow "
                        "integral; not with --max-error")
    p.add_argument("--max-error", metavar="PCT",
                   help="render with the fastest method and samples whose mean relative error of "
                        "the HDR radiance is at most PCT percent (e.g. 1), measured for this scene "
                        "against the float64 reference on a thumbnail and checked, over the pixels "
                        "the display shows (those reaching half an 8-bit level at the scene's "
                        "exposure; black space and the night side are left out); candidates "
                        "whose frame times lie within 20%% of the fastest's are a tie, taken most "
                        "accurate first, so a view gets the same choice on every run; prints the "
                        "choice; exit status 1 (picture written) where nothing reaches it. "
                        "The default without --method, --samples and --source (outside a "
                        "student's release): --max-error 1. A view's choice is kept in the cache "
                        "folder (ATMOS_CACHE, default ~/.cache/atmos) and used again, said so, for "
                        "the same scene, size, target, methods, table size, driver, cores and "
                        "sources; see --retime")
    p.add_argument("--retime", action="store_true",
                   help="with --max-error (or its default): choose again, timing every candidate, "
                        "instead of using the choice an earlier run made for this view (after the "
                        "machine's load or thread count has changed), and keep the new one")
    p.add_argument("--table-size", type=parse_size, help="LUT texels, altitude x cosine (default 64x256)")
    p.add_argument("--size", type=parse_size, default=(640, 480), help="WIDTHxHEIGHT (default 640x480)")
    p.add_argument("--source", type=Path, help="folder of GLSL to render with instead of assignments/ (it must "
                   "hold every assignment file the method uses)" if course.release else
                   "folder of GLSL that shadows solutions/ (e.g. assignments)")
    p.add_argument("--out", type=Path, help="PNG file (default SCENE_METHOD.png)")
    p.add_argument("--hdr", type=Path, help="also write the HDR radiance as .npy (float32, H x W x 3)")
    add_picture_options(p)
    p.add_argument("--no-antialias", action="store_true",
                   help="one sample per pixel on the planet's silhouette too (the PNG only)")
    p.set_defaults(run=cmd_render)

    p = sub.add_parser("gallery", help="render every preset with every method, compare with the "
                                       "float64 reference, print times and errors")
    p.add_argument("--out", type=Path, default=Path("gallery"), help="folder for the PNGs (default gallery/)")
    p.add_argument("--size", type=parse_size, default=(128, 96), help="WIDTHxHEIGHT (default 128x96)")
    p.add_argument("--samples", type=int, default=16, help="N (and M for the slow integral), default 16")
    p.add_argument("--scenes", nargs="*", help="presets to render (default: all)")
    p.add_argument("--method", nargs="+", choices=methods, metavar="NAME",
                   help="methods to render (default: the course's three; see `atmos methods`)")
    p.add_argument("--html", action="store_true",
                   help="also write index.html, a contact sheet with each picture's time and error "
                        "(every method unless --method)")
    add_picture_options(p)
    p.set_defaults(run=cmd_gallery)

    p = sub.add_parser("grade", help="grade a submission (default assignments/) against the solutions")
    p.add_argument("submission", nargs="?", type=Path, default=Path("assignments"),
                   help="folder with the six GLSL files (default assignments/)")
    p.add_argument("--assignment", action="append",
                   help="grade only this one (e.g. ray_sphere; may be given more than once)")
    p.add_argument("--json", type=Path, help="write the full result as JSON")
    p.add_argument("--gradescope", type=Path, help="write Gradescope's results.json")
    p.add_argument("--html", type=Path, help="write an HTML report with pictures into this folder")
    p.add_argument("--jobs", type=int, help="assignments graded at once (default: the number of cores)")
    p.add_argument("--time-limit", type=float, help="CPU seconds per assignment (default: from each spec)")
    p.add_argument("--no-leaderboard", action="store_true",
                   help="do not measure the scattering shaders' frame time and error")
    p.add_argument("--fail-under", type=float, metavar="PCT",
                   help="exit with status 1 when the total is below PCT percent (for a pre-commit hook or CI)")
    p.add_argument("--watch", action="store_true",
                   help="grade again whenever a file in the folder changes (Ctrl-C stops)")
    p.set_defaults(run=cmd_grade)

    p = sub.add_parser("stubs", help="regenerate assignments/ from the marked regions of solutions/ "
                                     "and the handout's tables of tests from the specs")
    p.add_argument("--check", action="store_true", help="only check that assignments/ is up to date")
    p.add_argument("--force", action="store_true",
                   help="also replace files edited since they were generated (keeping NAME.bak)")
    p.set_defaults(run=cmd_stubs)

    p = sub.add_parser("demo", help="the instructor's window: fly from the ground to space, move "
                                    "the sun, compare methods (H in the window lists the keys)")
    p.add_argument("--scene", default="noon_horizon", help="preset name or scene .toml (default noon_horizon)")
    p.add_argument("--source", help="assignments (the default) or a folder of GLSL to draw with instead, "
                                    "holding every assignment file" if course.release else
                                    "solutions (the default), assignments, or a folder of GLSL that "
                                    "shadows solutions/")
    p.add_argument("--method", choices=methods,
                   help="see `atmos methods` (default: the fastest within --max-error, measured at "
                        "start; with --samples or --table-size alone, slow)")
    p.add_argument("--max-error", metavar="PCT", default="1",
                   help="the automatic method's target mean relative error of the HDR radiance, in "
                        "percent (default 1), over the pixels the display shows, as for atmos render")
    p.add_argument("--samples", type=parse_samples, help="N (view) or N,M (view, light), default 16")
    p.add_argument("--table-size", type=parse_size, help="LUT texels, altitude x cosine (default 64x256)")
    p.add_argument("--size", type=parse_size, default=(640, 480), help="window WIDTHxHEIGHT (default 640x480)")
    p.add_argument("--script", type=Path, help="play a script of input events and screenshots "
                                               "(TOML or JSON, see framework/demo/script.py), then exit")
    p.add_argument("--stats", type=Path, help="write every frame's time (ms) and more as JSON on exit")
    p.add_argument("--record", type=Path, help="with --script: every frame into a video (MP4 with "
                                               "ffmpeg, else animated WebP; .gif or .webp by name)")
    p.add_argument("--record-fps", type=float, default=30.0,
                   help="the recording's frame rate, whatever the machine's speed (default 30)")
    p.add_argument("--no-hud", action="store_true", help="start with the heads-up display off (U)")
    p.add_argument("--no-antialias", action="store_true",
                   help="start with the planet's silhouette not supersampled in still frames (X)")
    add_picture_options(p)
    p.add_argument("--no-progressive", action="store_true",
                   help="full resolution while the view moves too")
    p.add_argument("--out", type=Path, default=Path("."),
                   help="folder for the save key's PNG and scene TOML (default: the current folder)")
    p.set_defaults(run=cmd_demo)

    p = sub.add_parser("bench", help="measure speed against accuracy: every method and sample count "
                                     "on the presets, timed and compared with the float64 reference")
    p.add_argument("--quick", action="store_true", help="tiny sizes and sweep (seconds; for CI)")
    p.add_argument("--out", type=Path,
                   help="folder for the CSV, Markdown and pictures (default bench_results/; with "
                        "--profile, framework/bench/results/)")
    p.add_argument("--size", type=parse_size, help="the sweep's image size (default 256x192, quick 32x24)")
    p.add_argument("--scenes", nargs="+", help="presets to sweep (default: the six of the benchmark)")
    p.add_argument("--frames", type=int, help="timed frames per configuration (default 7, quick 2)")
    p.add_argument("--only", nargs="+", metavar="SECTION",
                   help="run only these sections: sweep headline scaling specialisation validity scale_fit "
                        "methods")
    p.add_argument("--method", nargs="+", choices=methods, metavar="NAME",
                   help="the methods section's methods (default: all, see `atmos methods`)")
    p.add_argument("--validity-map", action="store_true",
                   help="only the closed form's validity map (error over camera altitude and view angle)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--profile", action="store_true",
                   help="where a frame of the table methods goes: raster, camera and spheres, terrain, each "
                        "table read, the per-frame pass, the arithmetic, work no pixel takes and the display "
                        "pass, each a variant of the program, at 512x512 (--size, --scenes, --frames); writes "
                        "profile.md (profile-<GPU>.md on another driver)")
    p.set_defaults(run=cmd_bench)

    p = sub.add_parser("release", help="write the repository students get: no solutions, the public "
                                       "tests and the expected data they need (staff)")
    p.add_argument("out", type=Path, help="folder to write (must not exist, or be empty)")
    p.add_argument("--replace", action="store_true", help="overwrite an earlier release in that folder")
    p.set_defaults(run=cmd_release)

    p = sub.add_parser("gradescope", help="write the Gradescope autograder archive (staff)")
    p.add_argument("out", type=Path, help="the .zip to write, e.g. autograder.zip")
    p.add_argument("--no-leaderboard", action="store_true", help="no leaderboard in the results")
    p.set_defaults(run=cmd_gradescope)

    p = sub.add_parser("grade-class", help="grade every submission (folder or .zip) in a folder: a report "
                                           "per student, a class CSV and a summary (staff)")
    p.add_argument("submissions", type=Path, help="folder with one folder or .zip per student")
    p.add_argument("--out", type=Path, required=True, help="folder for the reports, class.csv and summary.md")
    p.add_argument("--jobs", type=int, help="assignments graded at once (default: the cores this process "
                                            "may use)")
    p.add_argument("--regrade", action="store_true", help="grade again the submissions graded before")
    p.add_argument("--no-leaderboard", action="store_true",
                   help="do not measure the scattering shaders' frame time and error")
    p.add_argument("--time-limit", type=float, help="CPU seconds per assignment (default: from each spec)")
    p.add_argument("--assignment", action="append", dest="assignments",
                   help="grade only this assignment (may be given more than once)")
    p.add_argument("--no-html", action="store_true", help="no HTML report per student (faster)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(run=cmd_grade_class)

    p = sub.add_parser("bench-class", help="measure how many submissions this machine grades per "
                                           "minute with 1 and 2 jobs (staff: to size a machine)")
    p.add_argument("--students", type=int, default=8, help="synthetic submissions (default 8)")
    p.add_argument("--jobs", type=int, nargs="+", default=[1, 2], help="job counts to try (default 1 2)")
    p.add_argument("--no-leaderboard", action="store_true", help="grade without the leaderboard's measures")
    p.add_argument("--json", type=Path, help="also write the figures as JSON")
    p.set_defaults(run=cmd_bench_class)
    return parser


def names_of(course: Course) -> tuple[str, ...]:
    return tuple(info.name for info in course.methods)


def main(argv: list[str] | None = None) -> int:
    """The entry point: the course is made here, once, from the environment, and handed to
    every command (args.course)."""
    try:
        course = Course.from_environment()
    except CourseError as exc:
        print(f"atmos: {exc}", file=sys.stderr)
        return 2
    args = build_parser(course).parse_args(argv)
    args.course = course
    try:
        return args.run(args)
    except BrokenPipeError:          # e.g. `atmos grade | head`
        return 0
    except USER_ERRORS as exc:
        print(f"atmos {args.command}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"atmos {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
