"""`atmos release OUT_DIR`: the repository students get.

What it holds: the framework, assignments/ (the stubs, generated afresh from the solutions, and
the handout assignments/README.md), a README.md written for students (release_files/README.md:
setup, their commands, how the local grade works, how to submit), pyproject.toml, a .gitignore
(the project's, and what the student's own commands write: report/, grade.json...), the public
tests (the specs with only the tests whose visibility is "visible"), the expected data those tests need in place of
the solutions (framework/grading/expected/: the solution's and the stub's render of every
public scene test, the solution's optical-depth table for the LUT probes; the probes' other
expected values come from the float64 reference, which ships), and a tests/ folder whose
tests pass there (a smoke test of the installation; students run the README's test command).

What it does not hold: solutions/, the hidden tests and their data, the staff's tests (their
corpus of alternative solutions and mutants is made of solution code), anything compiled, and
no line of a solution, and no Markdown link to a file it leaves out. `check_release` verifies
both on the written tree: every line that a solution has inside `// BEGIN SOLUTION ... // END
SOLUTION` and its stub does not (that is, the solution's own code and comments), unless it is
a line of the public GLSL anyway, must appear in no file of the release.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ..glsl.reader import decode, includes, lines as glsl_lines
from ..layout import ASSIGNMENTS, ASSIGNMENTS_DIR, PROJECT_DIR, SHADER_DIR, SOLUTIONS_DIR
from ..stubs import BEGIN, CONTINUATION, END, STUB, TODO, expected_stubs

if TYPE_CHECKING:
    from ..grading.course import Course

TOP_LEVEL_FILES = ("pyproject.toml", ".gitignore", "LICENSE")
# What a student's own commands write into their copy (the README's `atmos grade --html report`
# and `--json grade.json`, the renders and the demo's saves), kept out of their commits.
# Top-level pictures only: the handout's figures and the expected data are part of the course.
STUDENT_OUTPUTS = ("/report/", "/grade.json", "/results.json", "/*.png", "/*.npy", "/atmos_demo_*.toml")
# The release's README is written for students (release_files/README.md), not the staff's.
STUDENT_README = Path(__file__).parent / "release_files" / "README.md"
MARKDOWN_LINK = re.compile(r"\]\(([^)\s]+)\)|<img[^>]*\ssrc=['\"]([^'\"]+)")
# What may be copied from framework/: source and data in text form only (no caches, no binaries).
TEXT_SUFFIXES = {".py", ".glsl", ".vert", ".frag", ".toml", ".md", ".txt", ".json"}
SKIPPED_PARTS = {"__pycache__", ".pytest_cache"}
EXPECTED_RELATIVE = Path("framework/grading/expected")
SPECS_RELATIVE = Path("framework/grading/specs")
RELEASE_TESTS = Path(__file__).parent / "release_files"
# Lines of solution code shorter than this are too common to say anything (`}`, `return t;`).
MIN_LEAK_CHARS = 12
DATA_SUFFIXES = {".npy", ".npz"}
# The handout's figures (course/handout_figures.py renders them): pictures, the only binary
# files a release has besides the expected data.
FIGURES_RELATIVE = Path("assignments/figures")


class ReleaseError(RuntimeError):
    """The release cannot be made (or would not be safe); the message says why."""


@dataclass
class ReleaseSummary:
    folder: Path
    files: int
    bytes: int
    renderer: str
    public: dict[str, tuple[int, float]]      # assignment: (tests, points) shipped
    hidden: dict[str, tuple[int, float]]      # assignment: (tests, points) kept for Gradescope
    skipped: list[str] = field(default_factory=list)   # framework files left out (not text)

    def describe(self) -> str:
        lines = [f"release written to {self.folder}: {self.files} files, {self.bytes / 1e6:.1f} MB; "
                 f"expected data rendered with {self.renderer}",
                 f"{'assignment':24s} {'public tests':>14s} {'hidden (Gradescope only)':>26s}"]
        for name in self.public:
            (pn, pp), (hn, hp) = self.public[name], self.hidden[name]
            lines.append(f"{name:24s} {pn:4d} ({pp:5.1f} pts) {hn:14d} ({hp:5.1f} pts)")
        if self.skipped:
            lines.append("left out (not Python, GLSL, TOML or Markdown): " + ", ".join(self.skipped))
        return "\n".join(lines)


# -- the solution text that must not leave the staff's repository ---------------------------------

def solution_only_lines(solution: str) -> list[str]:
    """The lines inside a solution's marked blocks that its stub does not keep (the TODO
    comments and `// stub:` lines are kept), stripped."""
    lines, inside, in_todo = [], False, False
    for line in glsl_lines(decode(solution.encode("utf-8"), "solution").text):
        if BEGIN.match(line):
            inside, in_todo = True, False
            continue
        if END.match(line):
            inside = False
            continue
        if not inside:
            continue
        if TODO.match(line) or (in_todo and CONTINUATION.match(line)):
            in_todo = True
            continue
        in_todo = False
        if not STUB.match(line) and line.strip():
            lines.append(line.strip())
    return lines


def secret_lines(solutions: Path = SOLUTIONS_DIR) -> set[str]:
    """Solution lines that must appear nowhere in a release: long enough to be specific, and
    not lines of the public GLSL (the framework's shaders, the stubs) anyway."""
    public = set()
    for path in list(SHADER_DIR.iterdir()):
        if path.is_file():
            public |= {line.strip() for line in glsl_lines(decode(path.read_bytes(), path.name).text)}
    for text in expected_stubs(solutions).values():
        public |= {line.strip() for line in glsl_lines(text)}
    secret = set()
    for name in ASSIGNMENTS:
        secret |= {line for line in solution_only_lines((solutions / f"{name}.glsl").read_text())
                   if len(line) >= MIN_LEAK_CHARS and line not in public}
    return secret


def check_release(folder: Path, solutions: Path = SOLUTIONS_DIR) -> list[str]:
    """What in a release could give a solution away: solution lines, a solutions/ folder,
    binary files other than the expected data's arrays. Empty when the release is clean."""
    problems = []
    if (folder / "solutions").exists():
        problems.append("the release has a solutions/ folder")
    secret = secret_lines(solutions)
    withheld = staff_only_shaders()
    for path in sorted(folder.rglob("*")):
        if path.is_symlink():
            problems.append(f"{path.relative_to(folder)} is a symbolic link")
            continue
        if not path.is_file():
            continue
        relative = path.relative_to(folder)
        data = path.read_bytes()
        if path.suffix in DATA_SUFFIXES and relative.is_relative_to(EXPECTED_RELATIVE):
            continue          # float32 arrays of rendered radiance and optical depth
        if path.suffix == ".png" and relative.parent == FIGURES_RELATIVE:
            continue          # the handout's figures
        if b"\0" in data or path.suffix not in TEXT_SUFFIXES | {""}:
            problems.append(f"{relative} is not source text (binary or compiled files must not ship)")
            continue
        if relative.parent.as_posix() == "framework/shaders" and relative.name in withheld:
            problems.append(f"{relative} is a staff-only method's shader (framework/methods.py)")
        if relative.as_posix() in STAFF_ONLY_FILES:
            problems.append(f"{relative} shows or edits an assignment's solution: for the staff only")
        text = data.decode("utf-8", errors="replace")
        for line in secret:
            if line in text:
                problems.append(f"{relative} contains a line of a solution: {line[:40]!r}...")
        if path.suffix == ".md":
            problems += [f"{relative} links {target}, which the release does not have"
                         for target in broken_links(path, folder)]
    return problems


def broken_links(markdown: Path, folder: Path) -> list[str]:
    """The relative links and pictures of a Markdown file that lead to nothing in `folder`."""
    broken = []
    for match in MARKDOWN_LINK.finditer(markdown.read_text(encoding="utf-8", errors="replace")):
        target = (match.group(1) or match.group(2)).split("#")[0]
        if not target or re.match(r"^[a-z]+:", target):
            continue          # a web address, a mail address or an anchor in the same page
        resolved = (markdown.parent / target).resolve()
        if not resolved.is_relative_to(folder.resolve()) or not resolved.exists():
            broken.append(target)
    return broken


# -- the public specs ----------------------------------------------------------------------------

def _blocks(text: str) -> list[list[str]]:
    """The spec's text cut before each [table] or [[array]] header; the comment lines just
    above a header go with it."""
    blocks: list[list[str]] = [[]]
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("[") and not stripped.startswith("#"):
            previous = blocks[-1]
            keep = len(previous)
            while keep > 0 and (previous[keep - 1].strip().startswith("#") or not previous[keep - 1].strip()):
                keep -= 1
            blocks[-1], carried = previous[:keep], previous[keep:]
            blocks.append(carried + [line])
        else:
            blocks[-1].append(line)
    return blocks


def public_spec_text(text: str) -> str:
    """A spec's text with only its public tests (comments and other tables kept)."""
    from ..grading.spec import PUBLIC_VISIBILITIES
    out = []
    for block in _blocks(text):
        body = "\n".join(block)
        header = next((line.strip() for line in block if line.strip().startswith("[")), "")
        if header.startswith("[[test]]"):
            test = tomllib.loads(body)["test"][0]
            if test.get("visibility", "visible") not in PUBLIC_VISIBILITIES:
                continue
        out.append(body)
    return "\n".join(out).rstrip("\n") + "\n"


def write_public_specs(target: Path, source: Path) -> None:
    """The public specs into `target`, checked to load as exactly the public subset."""
    from ..grading.spec import load_spec
    target.mkdir(parents=True, exist_ok=True)
    for name in ASSIGNMENTS:
        (target / f"{name}.toml").write_text(public_spec_text((source / f"{name}.toml").read_text()))
        if load_spec(name, target) != load_spec(name, source).public():
            raise ReleaseError(f"the public spec of {name} does not load as the public tests of "
                               f"{source / (name + '.toml')}")


# -- writing the release ---------------------------------------------------------------------------

# Python that would show a student an assignment's solution: O'Neil's closed form and bonus B's
# in float64, line for line (a release stores their probes' expected values instead,
# expected.py), and the leaderboard's noise bench, which edits lines of the solutions.
STAFF_ONLY_FILES = {"framework/grading/closed_form.py", "framework/grading/chapman_model.py",
                    "framework/bench/leaderboard_noise.py"}


def _included(shader_dir: Path, roots: set[str]) -> set[str]:
    """`roots` and every framework shader they include, transitively."""
    found, pending = set(), list(roots)
    while pending:
        name = pending.pop()
        path = shader_dir / name
        if name in found or not path.is_file():
            continue
        found.add(name)
        pending += includes(decode(path.read_bytes(), name).text)
    return found


def staff_only_shaders(shader_dir: Path = SHADER_DIR) -> set[str]:
    """The shaders only the staff-only methods use (framework/methods.py): their files and
    what those include, but for what the other methods, any other shader or an assignment's
    file (its stub includes what its solution does) use."""
    from ..methods import ALL_METHODS

    def files(infos):
        return {name for info in infos for name in (info.scattering_file, info.table_builder) if name}
    candidates = (_included(shader_dir, files(i for i in ALL_METHODS if i.staff_only))
                  - files(i for i in ALL_METHODS if not i.staff_only))
    others = {p.name for p in shader_dir.iterdir() if p.is_file()} - candidates
    for name in ASSIGNMENTS:
        solution = SOLUTIONS_DIR / f"{name}.glsl"
        if solution.is_file():
            others |= set(includes(decode(solution.read_bytes(), solution.name).text))
    return candidates - _included(shader_dir, others)


def _tracked(project: Path) -> set[str] | None:
    """The files git tracks in the project (relative POSIX paths), or None without git: a
    release is made of what the staff committed, never of work in progress beside it."""
    try:
        listed = subprocess.run(["git", "-C", str(project), "ls-files", "-z"], capture_output=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if listed.returncode != 0:
        return None
    return {name for name in listed.stdout.decode("utf-8", errors="replace").split("\0") if name}


def _copy_framework(source: Path, target: Path, tracked: set[str] | None) -> list[str]:
    """The framework's tracked text files into `target` (`tracked`: _tracked's), but for the
    staff's; returns the files left out for not being text."""
    skipped = []
    withheld = {f"framework/shaders/{name}" for name in staff_only_shaders(source / "shaders")} | STAFF_ONLY_FILES
    for path in sorted(source.rglob("*")):
        relative = path.relative_to(source)
        if SKIPPED_PARTS & set(relative.parts) or path.is_dir() or path.resolve() == STUDENT_README.resolve():
            continue          # (the students' README is written at the top of the release)
        in_project = ("framework" / relative).as_posix()
        if in_project in withheld or (tracked is not None and in_project not in tracked):
            continue          # the staff-only methods' shaders; files git does not track
        in_repo = Path("framework") / relative
        if in_repo.is_relative_to(EXPECTED_RELATIVE) or in_repo.is_relative_to(SPECS_RELATIVE):
            continue
        if path.is_symlink() or path.suffix not in TEXT_SUFFIXES:
            skipped.append(in_repo.as_posix())
            continue
        (target / relative).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, target / relative)
    return skipped


def write_gitignore(path: Path) -> None:
    """The release's .gitignore: the project's (copied already, if it has one), then what the
    student's own commands write."""
    project = path.read_text(encoding="utf-8").splitlines() if path.is_file() else []
    added = [line for line in STUDENT_OUTPUTS if line not in project]
    path.write_text("\n".join(project + ["", "# written by atmos grade, render and demo"] + added) + "\n",
                    encoding="utf-8")


def _looks_like_release(folder: Path) -> bool:
    return (folder / EXPECTED_RELATIVE / "manifest.json").is_file() and not (folder / "solutions").exists()


def make_release(out: Path, replace: bool = False, project: Path = PROJECT_DIR, *, course: Course) -> ReleaseSummary:
    """Write the student release into `out` (which must not exist, be empty, or, with
    `replace`, be an earlier release); `course` (grading/course.py, the staff's) gives the
    cache of the solution's renders."""
    from ..gl_context import create_context
    from ..grading.expected import write_expected
    from ..grading.reference_images import ReferenceImages
    from ..grading.spec import SPEC_DIR, load_specs
    solutions = project / "solutions"
    if not solutions.is_dir():
        raise ReleaseError(f"{solutions} is missing: a release is made from the staff's repository")
    out = out.resolve()
    if out.exists() and any(out.iterdir()):
        if not replace:
            raise ReleaseError(f"{out} exists and is not empty (give --replace to overwrite an earlier release)")
        if not _looks_like_release(out):
            raise ReleaseError(f"{out} does not look like an earlier release; refusing to delete it")
    if out == project.resolve() or project.resolve().is_relative_to(out) or out.is_relative_to(project.resolve() / "framework"):
        raise ReleaseError(f"{out} is the project or holds it; choose a folder outside it")
    partial = out.parent / f".{out.name}.partial"
    if partial.exists():
        shutil.rmtree(partial)
    partial.mkdir(parents=True)
    try:
        for name in TOP_LEVEL_FILES:
            if (project / name).is_file():
                shutil.copyfile(project / name, partial / name)
        write_gitignore(partial / ".gitignore")
        shutil.copyfile(STUDENT_README, partial / "README.md")
        tracked = _tracked(project)
        skipped = _copy_framework(project / "framework", partial / "framework", tracked)
        write_public_specs(partial / SPECS_RELATIVE, SPEC_DIR)
        (partial / "assignments").mkdir()
        for name, text in expected_stubs(solutions).items():
            (partial / "assignments" / name).write_text(text, encoding="utf-8")
        handout = ASSIGNMENTS_DIR / "README.md"
        if handout.is_file():
            shutil.copyfile(handout, partial / "assignments" / "README.md")
        figures = sorted(p for p in (project / FIGURES_RELATIVE).glob("*.png")
                         if tracked is None or (FIGURES_RELATIVE / p.name).as_posix() in tracked)
        if figures:
            (partial / FIGURES_RELATIVE).mkdir()
            for path in figures:
                shutil.copyfile(path, partial / FIGURES_RELATIVE / path.name)
        (partial / "tests").mkdir()
        for path in sorted(RELEASE_TESTS.glob("*.py")):
            shutil.copyfile(path, partial / "tests" / path.name)
        specs = {name: spec.public() for name, spec in load_specs().items()}
        ctx = create_context()
        references = ReferenceImages(course.cache_dir)
        manifest = write_expected(partial / EXPECTED_RELATIVE, specs, ctx, references, course.cache_dir)
        ctx.release()
        problems = check_release(partial, solutions)
        if problems:
            raise ReleaseError("the release would give solutions away:\n  " + "\n  ".join(problems[:20]))
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    if out.exists():
        shutil.rmtree(out)
    partial.rename(out)
    every = load_specs()
    public = {n: (len(s.tests), s.max_score) for n, s in specs.items()}
    hidden = {n: (len(every[n].tests) - len(s.tests), every[n].max_score - s.max_score) for n, s in specs.items()}
    files = [p for p in out.rglob("*") if p.is_file()]
    return ReleaseSummary(out, len(files), sum(p.stat().st_size for p in files), manifest["renderer"],
                          public, hidden, skipped)
