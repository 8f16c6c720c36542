"""The course's texts: every cross-reference of the handout, the release's README, the staff's
README and the guides resolves where its reader reads it (the handout and the release's README
in the release `atmos release` writes, the rest in this repository); the handout has a figure
for every assignment, each drawn by the committed script; README.md stays short."""
from __future__ import annotations

import contextlib
import dataclasses
import io
import math
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from framework.course import release
from framework.layout import ASSIGNMENTS, ASSIGNMENTS_DIR, PROJECT_DIR

HANDOUT = ASSIGNMENTS_DIR / "README.md"
FIGURES = ASSIGNMENTS_DIR / "figures"
README = PROJECT_DIR / "README.md"
GUIDES = (PROJECT_DIR / "framework" / "course" / "STAFF.md", PROJECT_DIR / "framework" / "METHODS.md",
          PROJECT_DIR / "framework" / "demo" / "README.md")
CI_COMMAND = ("python3 -m venv .venv && .venv/bin/pip install -q -e '.[dev]' && "
              ".venv/bin/python -m pytest -q -rs")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
# A section named in words, in quotes, outside links and code: "After O'Neil" for the heading
# "After O'Neil: precomputed methods" (words that begin with a capital, the start of a heading).
QUOTED = re.compile(r'"([^"\n]{3,80})"')
FENCE = re.compile(r"^```.*?^```", re.M | re.S)


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation but - and _ removed, spaces to -."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(markdown: str) -> set[str]:
    """The anchors of a Markdown text's headings (a repeated heading's get -1, -2, ...)."""
    found: set[str] = set()
    for heading in re.findall(r"^#{1,6} +(.+?) *$", FENCE.sub("", markdown), re.M):
        base = anchor = slug(heading)
        count = 0
        while anchor in found:
            count += 1
            anchor = f"{base}-{count}"
        found.add(anchor)
    return found


def headings(markdown: str) -> set[str]:
    return {h.strip() for h in re.findall(r"^#{1,6} +(.+?) *$", FENCE.sub("", markdown), re.M)}


def release_files() -> dict[str, Path]:
    """What `atmos release` writes, as release path -> the file of this repository it holds
    (course/release.py: the students' README at the top, the handout, its committed figures
    and the stubs' names, and the framework's tracked text files but the staff's)."""
    tracked = release._tracked(PROJECT_DIR)
    if tracked is None:
        pytest.skip("git cannot list the tracked files here")
    withheld = ({f"framework/shaders/{name}" for name in release.staff_only_shaders()}
                | release.STAFF_ONLY_FILES | {"framework/course/release_files/README.md"})
    files = {"README.md": release.STUDENT_README, "assignments/README.md": HANDOUT}
    files.update({name: PROJECT_DIR / name for name in release.TOP_LEVEL_FILES if name in tracked})
    for name in tracked:
        path = Path(name)
        if name.startswith("framework/") and name not in withheld and path.suffix in release.TEXT_SUFFIXES:
            files[name] = PROJECT_DIR / name
        elif path.parent == release.FIGURES_RELATIVE and path.suffix == ".png":
            files[name] = PROJECT_DIR / name
    files.update({f"assignments/{name}.glsl": ASSIGNMENTS_DIR / f"{name}.glsl" for name in ASSIGNMENTS})
    files.update({f"tests/{path.name}": path for path in release.RELEASE_TESTS.glob("*.py")})
    return files


def unresolved(text: str, where: str, files: dict[str, Path]) -> list[str]:
    """The links and section mentions of `text` (read as the file at release or repository
    path `where`) that lead to no file or heading of `files`."""
    problems = []
    own = anchors(text)
    prose = FENCE.sub("", text)
    for target in LINK.findall(prose):
        if re.match(r"^[a-z]+:", target):
            continue                  # a web address
        path, _, anchor = target.partition("#")
        if path:
            resolved = (Path(where).parent / path).as_posix()
            resolved = re.sub(r"(^|/)[^/]+/\.\./", r"\1", resolved)
            while "/../" in resolved or resolved.startswith("../"):
                before, resolved = resolved, re.sub(r"(^|/)[^/.][^/]*/\.\./", r"\1", resolved)
                if before == resolved:
                    break
            if resolved not in files:
                problems.append(f"{where}: {target} (no file {resolved})")
                continue
            if anchor and anchor not in anchors(files[resolved].read_text(encoding="utf-8")):
                problems.append(f"{where}: {target} (no heading #{anchor} in {resolved})")
        elif anchor and anchor not in own:
            problems.append(f"{where}: #{anchor} (no such heading)")
    named = set().union(*(headings(path.read_text(encoding="utf-8")) for path in set(files.values())
                          if path.suffix == ".md"))
    words = re.sub(r"`[^`\n]*`", "", re.sub(r"!?\[[^\]]*\]\([^)]*\)", "", prose))
    for quoted in QUOTED.findall(words):
        if quoted[0].isupper() and " " in quoted and any(h.lower().startswith(quoted.lower()) for h in named):
            problems.append(f'{where}: "{quoted}" names a section in words: link it instead')
    return problems


def repository_files() -> dict[str, Path]:
    tracked = release._tracked(PROJECT_DIR) or set()
    return {name: PROJECT_DIR / name for name in tracked if (PROJECT_DIR / name).is_file()} | {
        path.relative_to(PROJECT_DIR).as_posix(): path for path in (HANDOUT, README, *GUIDES)}


def test_slugs_are_githubs():
    assert slug("After O'Neil (reading, not graded)") == "after-oneil-reading-not-graded"
    assert slug("1. The camera: `camera_ray`") == "1-the-camera-camera_ray"
    assert slug("Must hold: LUT and closed form at least 3x faster at N = M = 16") == \
        "must-hold-lut-and-closed-form-at-least-3x-faster-at-n--m--16"
    assert anchors("# A\n## A\n```\n# not a heading\n```\n") == {"a", "a-1"}


def test_a_broken_link_and_a_section_in_words_are_found():
    files = {"README.md": README, "assignments/README.md": HANDOUT}
    text = ('[x](../README.md#no-such-heading) [y](missing.md) [z](#nowhere) (README, "Setting up")'
            ' [ok](#scores) [see "Setting up"](../README.md#setting-up) "Accurate Atmospheric Scattering"'
            '\n## Scores\n')
    problems = unresolved(text, "assignments/README.md", files)
    assert len(problems) == 4, problems
    assert unresolved("[ok](../README.md#setting-up)", "assignments/README.md", files) == []


def test_the_handout_and_the_release_readme_resolve_in_the_release():
    files = release_files()
    problems = []
    for where in ("README.md", "assignments/README.md", *(p.relative_to(PROJECT_DIR).as_posix() for p in GUIDES)):
        problems += unresolved(files[where].read_text(encoding="utf-8"), where, files)
    assert problems == [], "\n".join(problems)


def test_the_readme_and_the_guides_resolve_in_the_repository():
    files = repository_files()
    problems = []
    for path in (README, *GUIDES):
        where = path.relative_to(PROJECT_DIR).as_posix()
        problems += unresolved(path.read_text(encoding="utf-8"), where, files)
    assert problems == [], "\n".join(problems)


def test_the_readme_is_short_and_keeps_the_ci_command():
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) < 300
    assert f"```\n{CI_COMMAND}\n```" in text
    assert CI_COMMAND in (PROJECT_DIR / ".ci" / "run").read_text().splitlines()
    assert "sudo apt-get install xvfb xauth chromium" in text


def test_the_release_readme_lists_every_file_to_upload():
    text = release.STUDENT_README.read_text(encoding="utf-8")
    submitting = text[text.index("## Submitting"):]
    missing = [name for name in ASSIGNMENTS if f"`{name}.glsl`" not in submitting]
    assert missing == []


def _sections(markdown: str) -> dict[str, str]:
    """The handout's assignment sections (## 1. ... ## 6., ### Bonus A ... C) by heading."""
    parts = re.split(r"^(#{2,3} (?:\d\. |Bonus [ABC]:).*)$", markdown, flags=re.M)
    return {parts[i]: re.split(r"^## ", parts[i + 1], flags=re.M)[0] for i in range(1, len(parts) - 1, 2)}


def test_every_assignment_has_a_figure_from_the_script():
    from framework.course.handout_figures import RENDERED
    from framework.course.figures import all_figures     # matplotlib is imported only to draw
    drawn = set(all_figures()) | set(RENDERED)
    text = HANDOUT.read_text(encoding="utf-8")
    sections = _sections(text)
    assert len(sections) == 9, list(sections)
    for heading, body in sections.items():
        assert re.search(r"!\[[^\]]+\]\(figures/[^)]+\.png\)", body), f"no figure in {heading}"
    linked = set(re.findall(r"\]\(figures/([^)]+)\)", text))
    committed = {path.name for path in FIGURES.glob("*.png")}
    assert linked == committed == drawn
    assert len(drawn - set(RENDERED)) >= 10
    too_big = [path.name for path in FIGURES.glob("*.png") if path.stat().st_size >= 150_000]
    assert too_big == []


def test_the_figure_command_draws_a_figure(tmp_path):
    pytest.importorskip("matplotlib")
    done = subprocess.run([sys.executable, "-m", "framework.course.handout_figures", "--out", str(tmp_path),
                           "--only", "camera_basis.png"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    from PIL import Image
    with Image.open(tmp_path / "camera_basis.png") as image:
        assert image.size[0] == 640
    wrong = subprocess.run([sys.executable, "-m", "framework.course.handout_figures", "--out", str(tmp_path),
                            "--only", "nothing.png"], capture_output=True, text=True, timeout=120)
    assert wrong.returncode == 2 and wrong.stdout.count("\n") == 1 and "nothing.png" in wrong.stdout


STUB_FUNCTION = re.compile(r"^\w+\s+(\w+)\s*\(([^)]*)\)\s*\{", re.M)
HANDOUT_CALL = re.compile(r"`(\w+)\(([^()`]*)\)`")


def stub_parameters() -> dict[str, list[str]]:
    """Every function a stub holds, by name: its parameters' names in order."""
    functions = {}
    for name in ASSIGNMENTS:
        text = (ASSIGNMENTS_DIR / f"{name}.glsl").read_text(encoding="utf-8")
        for function, parameters in STUB_FUNCTION.findall(text):
            functions[function] = [part.split()[-1] for part in parameters.split(",") if part.strip()]
    return functions


def misnamed_parameters(text: str, functions: dict[str, list[str]]) -> list[str]:
    """The handout's `name(a, b)` of a stub's function whose names are not the stub's
    parameters, in order (`name(a, ...)` names the first ones; `name()` only the function)."""
    problems = []
    for function, listed in HANDOUT_CALL.findall(text):
        if function not in functions or not listed.strip():
            continue
        names = [part.strip() for part in listed.split(",")]
        if names[-1] == "...":
            names, expected = names[:-1], functions[function][:len(names) - 1]
        else:
            expected = functions[function]
        if names != expected:
            problems.append(f"`{function}({listed})`: the stub's parameters are ({', '.join(functions[function])})")
    return problems


def test_a_misnamed_parameter_is_found():
    functions = {"seen_through_air": ["in_scattered", "surface", "view_transmittance"], "scale": ["cos_angle"]}
    text = ("`seen_through_air(Iv, Ie, view_transmittance)` `scale(cos_angle)` `scale()` "
            "`seen_through_air(in_scattered, ...)` `seen_through_air(surface, ...)` `altitude(p)`")
    assert misnamed_parameters(text, functions) == [
        "`seen_through_air(Iv, Ie, view_transmittance)`: the stub's parameters are "
        "(in_scattered, surface, view_transmittance)",
        "`seen_through_air(surface, ...)`: the stub's parameters are (in_scattered, surface, view_transmittance)"]


def test_the_handout_names_each_function_with_its_stubs_parameters():
    functions = stub_parameters()
    assert {"camera_ray", "seen_through_air", "scale", "skyview_direction"} <= set(functions)
    assert misnamed_parameters(HANDOUT.read_text(encoding="utf-8"), functions) == []


def test_the_release_readme_quotes_the_graders_fix_first_line():
    from framework.grading.diagnosis import Failure
    from framework.grading.feedback import fix_first
    from framework.grading.spec import TestSpec
    earlier = Failure(name="T", functions=frozenset({"phase"}), share=1.0, plain=True, hinted=True)
    later = TestSpec(name="in_scattering_slow: sunlit rays", kind="probe", points=5.0)
    line = fix_first(later, "5 of 40 cases wrong.", earlier, frozenset({"phase"})).splitlines()[-1]
    quoted = re.search(r"\*\*(Fix 'T' first)\*\*", release.STUDENT_README.read_text(encoding="utf-8"))
    assert quoted and line.startswith(quoted[1] + ":"), line


ATMOS_LINE = re.compile(r"^(?:exec )?(?:\.venv/bin/)?atmos (.*)$")
ATMOS_INLINE = re.compile(r"`((?:\.venv/bin/)?atmos [^`]+)`")


def atmos_commands(markdown: str) -> list[str]:
    """The `atmos` command lines of a text: in its code blocks (a trailing `# ...` is a
    comment) and in backticks in its prose (which may wrap onto the next line)."""
    lines = [match[1] for block in FENCE.findall(markdown) for line in block.splitlines()
             if (match := ATMOS_LINE.match(line.strip()))]
    inline = [" ".join(text.split()[1:]) for text in ATMOS_INLINE.findall(FENCE.sub("", markdown))]
    return [line.split(" #")[0].strip() for line in lines] + inline


def refused_commands(commands: list[str], parser) -> list[str]:
    """The commands the command line refuses, each with argparse's last line."""
    refused = []
    for command in commands:
        errors = io.StringIO()
        try:
            with contextlib.redirect_stderr(errors):
                parser.parse_args(shlex.split(command))
        except SystemExit:
            refused.append(f"atmos {command}: {errors.getvalue().strip().splitlines()[-1]}")
    return refused


def release_parser():
    from framework.cli import build_parser
    from framework.grading.course import Course
    return build_parser(dataclasses.replace(Course.from_environment(), release=True))


def test_the_commands_of_a_text_are_found_and_a_wrong_one_is_refused():
    text = ("```\n.venv/bin/atmos grade --html report   # a report\nexec .venv/bin/atmos grade --fail-under 50\n```\n"
            "Try `atmos render --scene twilight\n--method slow_split` or `atmos render --method skyview`.")
    commands = atmos_commands(text)
    assert commands == ["grade --html report", "grade --fail-under 50",
                        "render --scene twilight --method slow_split", "render --method skyview"]
    refused = refused_commands(commands + ["grade --no-such-option", "render --scene sunset --method precomputed"],
                               release_parser())
    assert [line.split(":")[0] for line in refused] == ["atmos render --method skyview", "atmos grade --no-such-option"]


def test_every_command_the_handout_and_the_release_readme_show_runs_in_a_release():
    texts = (HANDOUT, release.STUDENT_README)
    commands = [command for path in texts for command in atmos_commands(path.read_text(encoding="utf-8"))]
    assert len(commands) >= 20
    assert refused_commands(commands, release_parser()) == []


# A test's tolerance quoted in an assignment's prose: "within 0.6% + 1e-4" (relative +
# absolute), "within 1%", "within 1e-3 rad" (absolute), and a convergence test's gain, "at least
# 10-fold". Figures measured rather than allowed are written otherwise ("at most 0.4% off").
NUMBER = r"\d[\d.]*(?:e-?\d+)?"
QUOTED_TOLERANCE = re.compile(rf"within ({NUMBER})(%?)(?: \+ ({NUMBER}))?|at least (\d+)-fold")


def unheld_tolerances(prose: str, tests) -> list[str]:
    """The tolerances `prose` quotes that none of `tests` (an assignment's TestSpecs) holds."""
    from framework.grading.probes import LADDERS
    relative = [t.tolerance if t.kind == "scene" else t.rtol for t in tests]
    pairs = [(t.rtol, t.atol) for t in tests]
    gains = [t.convergence_gain for t in tests if t.probe in LADDERS]
    unheld = []
    for quoted in QUOTED_TOLERANCE.finditer(" ".join(prose.split())):
        number, percent, absolute, gain = quoted.groups()
        if gain is not None:
            held = float(gain) in gains
        elif absolute is not None:
            held = any(math.isclose(float(number) / 100, r) and math.isclose(float(absolute), a) for r, a in pairs)
        elif percent:
            held = any(math.isclose(float(number) / 100, r) for r in relative)
        else:
            held = any(math.isclose(float(number), a) for _, a in pairs)
        if not held:
            unheld.append(quoted.group(0))
    return unheld


def test_a_tolerance_the_tests_do_not_hold_is_found():
    from framework.grading.spec import TestSpec
    depths = TestSpec("depths", "probe", 1.0, probe="chapman_depth_thick", rtol=2e-3, atol=1e-4)
    directions = TestSpec("directions", "probe", 1.0, probe="skyview_direction_texel_centres", atol=1.5e-3)
    prose = ("the depths within 0.6% + 1e-4, the directions within 1e-3 rad; the depths within\n"
             "0.2% + 1e-4, within 0.2%, the directions within 1.5e-3 in each component, at least 10-fold")
    assert unheld_tolerances(prose, [depths, directions]) == ["within 0.6% + 1e-4", "within 1e-3", "at least 10-fold"]


def test_every_tolerance_the_handout_quotes_is_one_its_assignments_tests_hold():
    from framework.grading.spec import load_specs
    specs = load_specs()
    unheld = {}
    for heading, body in _sections(HANDOUT.read_text(encoding="utf-8")).items():
        prose, marker, rest = body.partition("<!-- tests: ")
        assert marker, f"no table of tests in {heading}"
        spec = specs[rest.split(" ")[0]]
        if unheld_tolerances(prose, spec.tests):
            unheld[heading] = unheld_tolerances(prose, spec.tests)
    assert unheld == {}
