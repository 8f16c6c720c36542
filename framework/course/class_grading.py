"""`atmos grade-class DIR --jobs N --out OUT`: every submission of a class.

Every folder, .zip or .glsl file directly under DIR is one student's submission (the name,
less .zip or .glsl, gives the student's id: student_id): an export of Gradescope's
submissions, or a folder of uploads; every other entry is listed in the summary with why. A lone
.glsl file (frank.glsl) is graded as the one assignment whose stub's functions it defines
(lone_assignment_file). Each is made
into a folder of assignment files (submission_upload.py), then each of its assignments is
graded in its own process with its time limit (grading/runner.py), N at a time across the
class, so a submission that crashes, hangs or is malformed costs only itself.

OUT gets, per student, students/ID/grade.json (the full grade, with the submission's
fingerprint) and students/ID/report.html (with the comparison pictures), and for the class
class.csv (one row per student: status, a column per assignment, the total, the time taken,
the leaderboard's measures, the points blocked by another assignment, and what went wrong:
compile errors, missing files, time limits, blocked tests), summary.md, summary.html and two
summary CSV files (summary.py), for exactly the submissions of this run (the reports of
students no longer in DIR are moved to OUT/removed/). A rerun skips every student whose grade.json has the same fingerprint (the same
files, graded by the same grader with the same options) unless `regrade`.
"""
from __future__ import annotations

import csv
import hashlib
import json
import os
import shutil
import sys
import threading
import time
import traceback
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ..layout import ASSIGNMENTS, PROJECT_DIR, SHADER_DIR, is_bonus
from .submission_upload import printable

if TYPE_CHECKING:
    from ..grading.course import Course

GRADE_FILE = "grade.json"
HIDDEN_PREFIXES = (".", "__")             # .DS_Store, .git, __MACOSX: never a student's
SUBMISSION_SUFFIXES = (".zip", ".glsl")   # besides folders
ID_CHARACTERS = "-_.@"                    # besides letters and digits
ID_HASH_LENGTH = 6
REMOVED_FOLDER = "removed"                # reports of students no longer in the class folder


@dataclass
class Student:
    student: str
    source: Path
    fingerprint: str = ""
    folder: Path | None = None          # the prepared assignment files
    prepared: object = None             # their submission_upload.PreparedSubmission
    notes: list[str] = field(default_factory=list)
    failure: str = ""                   # why nothing could be graded
    status: str = "malformed"           # the status recorded when nothing could be graded
    reports: dict = field(default_factory=dict)     # assignment -> AssignmentReport
    started: float = 0.0


# -- finding and fingerprinting submissions ----------------------------------------------------------

def student_id(name: str) -> str:
    """The id of a submission named `name` (a folder's name, a file's less .zip or .glsl):
    the name itself when it is already a safe id (letters, digits and -_.@, not starting with
    '.'), else the name made safe plus the first ID_HASH_LENGTH hex digits of the SHA-256 of
    the original name, so that it can never take the id of another submission, whatever
    else the folder holds: "gina smith" is "gina_smith-4a0c1e", never "gina_smith"."""
    if name and not name.startswith(".") and all(c.isalnum() or c in ID_CHARACTERS for c in name):
        return name
    safe = "".join(c if c.isalnum() or c in ID_CHARACTERS else "_" for c in name).lstrip(".") or "student"
    return f"{safe}-{hashlib.sha256(name.encode('utf-8', 'surrogateescape')).hexdigest()[:ID_HASH_LENGTH]}"


@dataclass
class ClassFolder:
    """What a class folder holds: the submissions by id, the ids claimed by more than one
    entry (a folder and a .zip of the same student), and a line for every other entry."""
    submissions: list[tuple[str, Path]]
    conflicts: dict[str, list[Path]]
    not_submissions: list[str]


def discover(root: Path, out: Path | None = None) -> ClassFolder:
    """Every folder, .zip and lone .glsl file directly under `root` is a submission (its id
    from student_id); every other entry (a link, another kind of file, hidden or metadata
    names such as .DS_Store and __MACOSX, the output folder `out`) is listed with why."""
    if not root.is_dir():
        raise FileNotFoundError(f"{root}: no such folder")
    claims: dict[str, list[Path]] = {}
    skipped = []
    for path in sorted(root.iterdir()):
        shown = printable(path.name) + ("/" if path.is_dir() and not path.is_symlink() else "")
        if path.name.startswith(HIDDEN_PREFIXES):
            skipped.append(f"{shown}: hidden or metadata (a name starting with '.' or '__'), not a submission")
        elif path.is_symlink():
            skipped.append(f"{shown}: a symbolic link, not followed; put the folder or file itself here")
        elif out is not None and path.is_dir() and path.resolve() == out.resolve():
            skipped.append(f"{shown}: the output folder of grade-class")
        elif path.is_dir():
            claims.setdefault(student_id(path.name), []).append(path)
        elif path.is_file() and path.suffix.lower() in SUBMISSION_SUFFIXES:
            claims.setdefault(student_id(path.name[:-len(path.suffix)]), []).append(path)
        else:
            kind = "a file" if path.is_file() else "not a regular file or folder"
            skipped.append(f"{shown}: {kind}, not a submission (only folders, .zip and .glsl files are read)")
    return ClassFolder(sorted((sid, paths[0]) for sid, paths in claims.items() if len(paths) == 1),
                       {sid: paths for sid, paths in sorted(claims.items()) if len(paths) > 1}, skipped)


LONE_FILE_MAX_BYTES = 1_000_000


def lone_assignment_file(path: Path, work: Path) -> tuple[Path, str]:
    """A lone .glsl file named after its student (frank.glsl) as the assignment file it is: a
    copy in `work` named after the one assignment whose stub's functions it all defines, and
    a note saying so. Any other submission is returned as it is, with no note. Raises
    SubmissionError, naming the fix, where the file defines the functions of no assignment or
    of several."""
    from ..glsl_interface import defined_functions
    from ..stubs import expected_stubs
    from .submission_upload import SubmissionError, match_assignment
    if not (path.is_file() and path.suffix.lower() == ".glsl") or match_assignment(path)[0]:
        return path, ""
    shown = printable(path.name)
    fix = (f"put the student's files, named as the assignments' (camera.glsl, ...), in a folder "
           f"{printable(path.stem)}/ or a .zip")
    if path.stat().st_size > LONE_FILE_MAX_BYTES:
        raise SubmissionError(f"{shown} is larger than {LONE_FILE_MAX_BYTES // 1000} kB; {fix}")
    defined = defined_functions(path.read_text(encoding="utf-8", errors="replace"))
    stubs = {file: defined_functions(text) for file, text in expected_stubs().items()}
    matches = sorted((f for f, needed in stubs.items() if needed <= defined),
                     key=lambda f: ASSIGNMENTS.index(f[:-len(".glsl")]))
    if len(matches) != 1:
        what = (f"the functions of {' and of '.join(matches)}" if matches else
                "the functions of no assignment's stub")
        raise SubmissionError(f"{shown}: a lone .glsl file is graded as the assignment whose functions it "
                              f"defines, and it defines {what}; {fix}")
    copy = work / "lone" / matches[0]
    copy.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(path, copy)
    functions = ", ".join(sorted(stubs[matches[0]]))
    return copy, f"{shown} graded as {matches[0]} (it defines {functions})"


def content_digest(path: Path) -> str:
    """SHA-256 of a submission's content: a file's bytes, or a folder's names and bytes
    (links by their target, never followed)."""
    digest = hashlib.sha256()
    if path.is_file():
        digest.update(path.read_bytes())
        return digest.hexdigest()
    for here, folders, files in os.walk(path, followlinks=False):
        folders.sort()
        for name in sorted(files) + [f for f in folders if (Path(here) / f).is_symlink()]:
            item = Path(here) / name
            digest.update(item.relative_to(path).as_posix().encode() + b"\0")
            if item.is_symlink():
                digest.update(b"link:" + os.readlink(item).encode())
            elif item.is_file():
                digest.update(hashlib.sha256(item.read_bytes()).digest())
    return digest.hexdigest()


def grader_digest(options: dict) -> str:
    """What else decides a grade: the specs, the solutions, the fixed shaders, the grader's
    code and the options. Changing any of them regrades everybody on the next run."""
    digest = hashlib.sha256(json.dumps(options, sort_keys=True).encode())
    folders = [PROJECT_DIR / "solutions", SHADER_DIR, PROJECT_DIR / "framework" / "grading",
               PROJECT_DIR / "framework" / "grading" / "specs"]
    for folder in folders:
        for path in sorted(folder.glob("*")):
            if path.is_file() and path.suffix in (".glsl", ".frag", ".vert", ".py", ".toml"):
                digest.update(path.name.encode() + hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()


# -- progress ------------------------------------------------------------------------------------------

class Progress:
    """A progress bar with the time left, on stderr: redrawn in place on a terminal, one line
    per finished student otherwise."""

    def __init__(self, tasks: int, students: int, stream=None, enabled: bool = True):
        self.tasks, self.students = tasks, students
        self.done_tasks = self.done_students = 0
        self.started = time.perf_counter()
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.tty = enabled and hasattr(self.stream, "isatty") and self.stream.isatty()

    def line(self) -> str:
        elapsed = time.perf_counter() - self.started
        share = self.done_tasks / self.tasks if self.tasks else 1.0
        filled = int(30 * share)
        if self.done_tasks and self.done_tasks < self.tasks:
            left = f"~{format_duration(elapsed / self.done_tasks * (self.tasks - self.done_tasks))} left"
        elif self.done_tasks >= self.tasks:
            left = "done"
        else:
            left = "estimating the time left"
        return (f"[{'#' * filled}{'.' * (30 - filled)}] {self.done_students}/{self.students} submissions, "
                f"{self.done_tasks}/{self.tasks} assignments, {format_duration(elapsed)} elapsed, {left}")

    def task_done(self) -> None:
        self.done_tasks += 1
        if self.tty:
            self.stream.write("\r" + self.line())
            self.stream.flush()

    def student_done(self, student: str, summary: str) -> None:
        self.done_students += 1
        if not self.enabled:
            return
        if self.tty:
            self.stream.write("\r\033[K" + f"{student}: {summary}\n" + self.line())
        else:
            self.stream.write(f"{student}: {summary}  |  {self.line()}\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def format_duration(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}" if seconds >= 3600 \
        else f"{seconds // 60}:{seconds % 60:02d}"


# -- grading -------------------------------------------------------------------------------------------

@dataclass
class ClassReport:
    out: Path
    students: int
    graded: int          # graded in this run
    skipped: int         # already graded with the same fingerprint
    failed: int          # malformed or a grader error
    seconds: float
    summary: str         # the Markdown summary
    not_submissions: list[str] = field(default_factory=list)    # entries of the folder skipped, and why
    removed: list[str] = field(default_factory=list)            # earlier reports set aside

    def describe(self) -> str:
        return (f"{self.students} submissions: {self.graded} graded now, {self.skipped} already graded "
                f"(skipped), {self.failed} could not be graded; {len(self.not_submissions)} other entries of "
                f"the folder are not submissions and {len(self.removed)} earlier reports were set aside "
                f"(summary.md lists both); {format_duration(self.seconds)}. "
                f"Reports in {self.out}/students/, the class in {self.out}/class.csv, "
                f"the summary in {self.out}/summary.md and {self.out}/summary.html")


def grade_class(root: Path, out: Path, jobs: int = 1, regrade: bool = False, leaderboard: bool = True,
                time_limit: float | None = None, assignments: list[str] | None = None,
                progress: bool = True, html: bool = True, *, course: Course) -> ClassReport:
    """Grade every submission under `root` into `out` (see the module docstring) for `course`
    (grading/course.py: its entry point's)."""
    from ..grading.spec import load_specs
    from .submission_upload import SubmissionError, prepare
    started = time.perf_counter()
    specs = load_specs()
    chosen = [name for name in ASSIGNMENTS if not assignments or name in assignments]
    # The course seed draws the probes' cases: a class graded under another is graded again.
    options = {"leaderboard": leaderboard, "time_limit": time_limit, "assignments": chosen, "seed": course.seed}
    grader = grader_digest(options)
    out.mkdir(parents=True, exist_ok=True)
    (out / "students").mkdir(exist_ok=True)
    work = out / "work"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir()
    folder = discover(root, out)
    present = {name for name, _ in folder.submissions} | set(folder.conflicts)
    removed = set_aside_removed(out, present)
    students, skipped = [], 0
    for name, paths in folder.conflicts.items():
        shown = ", ".join(printable(p.name) + ("/" if p.is_dir() else "") for p in paths)
        students.append(Student(name, paths[0], failure=f"{len(paths)} submissions for this id ({shown}): "
                                f"not graded until only one is left", status="conflict"))
    for name, path in folder.submissions:
        student = Student(name, path)
        try:
            student.fingerprint = hashlib.sha256((content_digest(path) + grader).encode()).hexdigest()[:32]
        except OSError as exc:
            student.failure = f"cannot read the submission ({exc})"
        previous = read_grade(out / "students" / name)
        if (not regrade and previous and previous.get("fingerprint") == student.fingerprint
                and previous.get("status") != "error"):
            skipped += 1
            continue
        if not student.failure:
            try:
                upload, note = lone_assignment_file(path, work / name)
                prepared = prepare(upload, work / name)
                if note:
                    prepared.notes.insert(0, note)
                    prepared.uploaded[upload.name] = printable(path.name)
                student.folder, student.notes, student.prepared = prepared.folder, prepared.notes, prepared
            except SubmissionError as exc:
                student.failure = str(exc)
            except Exception as exc:          # a damaged upload must not stop the class
                student.failure = f"the upload could not be read ({type(exc).__name__}: {exc})"
        students.append(student)
    tasks = [(s, name) for s in students if s.folder is not None for name in chosen]
    bar = Progress(len(tasks), len(students) + skipped, enabled=progress)
    bar.done_students = skipped
    if skipped and progress:
        print(f"{skipped} submissions graded before with the same files and grader: skipped "
              f"(--regrade grades them again)", file=sys.stderr)
    lock = threading.Lock()
    failed = 0
    for s in students:
        if s.folder is None:
            finish(s, specs, chosen, out, html)
            failed += 1
            bar.student_done(s.student, f"not graded: {s.failure}")

    def grade_task(student: Student, assignment: str):
        from ..grading.runner import report, run_worker
        from ..grading.worker import failed_all
        if not student.started:
            student.started = time.perf_counter()
        images = work / student.student / "images"
        try:
            result = run_worker(specs[assignment], student.folder, images if html else None, time_limit, leaderboard,
                                course=course)
        except Exception as exc:            # the grader's own failure: recorded, never fatal
            problem = f"the grader failed on this assignment ({type(exc).__name__}: {exc})"
            traceback.print_exc()
            result = report(specs[assignment], failed_all(specs[assignment], problem), 0.0, problem)
        with lock:
            student.reports[assignment] = result
            bar.task_done()
            complete = len(student.reports) == len(chosen)
        if complete:
            summary = finish(student, specs, chosen, out, html)
            with lock:
                bar.student_done(student.student, summary)

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        for future in [pool.submit(grade_task, s, name) for s, name in tasks]:
            future.result()
    bar.close()
    shutil.rmtree(work, ignore_errors=True)
    grades = write_class_csv(out, chosen, sum(specs[n].max_score for n in chosen if not is_bonus(n)),
                             sorted(present))
    from .summary import write_summary
    text = write_summary(grades, out) + folder_notes_markdown(folder.not_submissions, removed)
    (out / "summary.md").write_text(text, encoding="utf-8")
    return ClassReport(out, len(students) + skipped, len(students) - failed, skipped, failed,
                       time.perf_counter() - started, text, folder.not_submissions, removed)


def set_aside_removed(out: Path, present: set[str]) -> list[str]:
    """Move the reports of students no longer in the class folder from out/students/ to
    out/removed/ (replacing an older copy there); return a note for each."""
    notes = []
    for folder in sorted((out / "students").iterdir()):
        if folder.is_dir() and folder.name not in present:
            target = out / REMOVED_FOLDER / folder.name
            shutil.rmtree(target, ignore_errors=True)
            target.parent.mkdir(exist_ok=True)
            shutil.move(str(folder), target)
            notes.append(f"{folder.name}: no longer in the class folder; its earlier report is now in "
                         f"{REMOVED_FOLDER}/{folder.name}/")
    return notes


def folder_notes_markdown(not_submissions: list[str], removed: list[str]) -> str:
    """summary.md's sections on the entries of the class folder that were not graded and on
    the reports of earlier runs set aside."""
    text = ""
    if not_submissions:
        text += (f"\n## Not submissions: {len(not_submissions)} entries of the class folder skipped\n\n"
                 + "".join(f"- {line}\n" for line in not_submissions))
    if removed:
        text += (f"\n## Removed since the last run: {len(removed)}\n\n"
                 + "".join(f"- {line}\n" for line in removed))
    return text


def read_grade(folder: Path) -> dict | None:
    try:
        return json.loads((folder / GRADE_FILE).read_text())
    except (OSError, ValueError):
        return None


def finish(student: Student, specs: dict, chosen: list[str], out: Path, html: bool) -> str:
    """Write the student's grade.json and report.html; return a one-line summary."""
    from ..grading import reports
    from ..grading.runner import grade_report
    from .submission_upload import with_own_names
    folder = out / "students" / student.student
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    seconds = round(time.perf_counter() - student.started, 2) if student.started else 0.0
    record = {"student": student.student, "source": str(student.source), "fingerprint": student.fingerprint}
    try:
        if student.failure:
            record.update(status=student.status, failure=student.failure, seconds=0.0, assignments=[],
                          notes=student.notes)
            (folder / GRADE_FILE).write_text(json.dumps(record, indent=1))
            return f"not graded: {student.failure}"
        grade = grade_report(student.student, [student.reports[n] for n in chosen],
                             student.notes + [n for n in _folder_notes(student, specs, chosen)], seconds)
        if student.prepared is not None:
            with_own_names(grade, student.prepared)
        record.update(status="graded", failure="", **reports.grade_json(grade))
        record["submission"] = student.student
        (folder / GRADE_FILE).write_text(json.dumps(record, indent=1))
        if html:
            reports.write_html(grade, folder, out / "work" / student.student / "images")
        problems = [f"{a.assignment}: {p}" for a in grade.assignments for p in reports.problems(a)]
        return (f"{grade.score:g} / {grade.max_score:g} in {seconds:.1f} s"
                + (f" ({'; '.join(problems)})" if problems else ""))
    except Exception as exc:               # never let one student's report stop the class
        traceback.print_exc()
        record.update(status="error", failure=f"the report could not be written ({type(exc).__name__}: {exc})",
                      assignments=[], seconds=seconds)
        (folder / GRADE_FILE).write_text(json.dumps(record, indent=1, default=str))
        return record["failure"]


def _folder_notes(student: Student, specs: dict, chosen: list[str]) -> list[str]:
    from ..grading.runner import submission_notes
    return [n for n in submission_notes(student.folder, specs, chosen) if not n.startswith("ignored files")]


def assignment_problems(entry: dict) -> list[str]:
    """An assignment's problems from its grade.json entry (reports.problems; an entry written
    before problems were recorded gives its one problem)."""
    if "problems" in entry:
        return list(entry["problems"])
    return [entry["problem"]] if entry.get("problem") else []


def write_class_csv(out: Path, chosen: list[str], max_total: float, students: list[str] | None = None) -> list[dict]:
    """class.csv from the students/ID/grade.json of `students` (default: every one there);
    returns them."""
    folders = [out / "students" / s for s in students] if students is not None else \
        sorted(p for p in (out / "students").iterdir() if p.is_dir())
    grades = [g for g in (read_grade(p) for p in folders) if g]
    measured = sorted({a["assignment"] for g in grades for a in g.get("assignments", []) if a.get("measurement")},
                      key=ASSIGNMENTS.index)
    course = [name for name in chosen if not is_bonus(name)]
    bonus = [name for name in chosen if is_bonus(name)]
    fields = (["student", "status"] + chosen + ["total", "max", "percent"] + (["bonus"] if bonus else [])
              + ["seconds"]
              + [f"{name} {kind}" for name in measured for kind in ("frame ms", "error %")]
              + ["blocked", "problems", "source"])
    with open(out / "class.csv", "w", newline="", encoding="utf-8") as file:
        writer = csv.DictWriter(file, fieldnames=fields, extrasaction="ignore")
        writer.writeheader()
        for g in grades:
            by_name = {a["assignment"]: a for a in g.get("assignments", [])}
            row = {"student": g.get("student"), "status": g.get("status"), "seconds": g.get("seconds", 0.0),
                   "source": g.get("source", "")}
            problems = [g["failure"]] if g.get("failure") else []
            for name in chosen:
                a = by_name.get(name)
                row[name] = a["score"] if a else 0.0
                for problem in assignment_problems(a) if a else []:
                    problems.append(f"{name}: {problem}")
            for name in measured:
                m = (by_name.get(name) or {}).get("measurement") or {}
                row[f"{name} frame ms"] = "" if m.get("frame_ms") is None else round(m["frame_ms"], 3)
                row[f"{name} error %"] = "" if m.get("error") is None else round(100 * m["error"], 4)
            # The total and percent are the course's; the bonus assignments' points are apart.
            row["total"] = round(sum(row[n] for n in course), 2)
            if bonus:
                row["bonus"] = round(sum(row[n] for n in bonus), 2)
            row["max"] = float(g.get("max_score", max_total))
            row["percent"] = round(100.0 * row["total"] / row["max"], 1) if row["max"] else 0.0
            row["blocked"] = round(sum(a.get("blocked_points", 0.0) for a in by_name.values()), 2)
            row["problems"] = "; ".join(problems)
            writer.writerow(row)
    return grades
