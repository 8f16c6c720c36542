"""A submission as a student uploads it, made into a folder of assignment files.

Students upload either the GLSL files they changed or a .zip of them; a zip may hold the files
at its top level or inside one folder (e.g. assignments/). Gradescope puts the upload into
/autograder/submission (a zip as is, or unpacked); a class folder has one folder, one .zip or
one file per student. `prepare` finds the assignment files in any of these, by name (forgiving capitals,
copy suffixes like " (1)" and, for GLSL content, another extension), and copies them, as
regular files, into a folder named assignments/; `own_names` turns the grader's messages about
that folder back into the names the student uploaded.

Zip archives are extracted by `safe_extract`, never by zipfile's own extractall: a member whose
name is absolute, has a drive letter, `..` or a NUL, a symbolic link or other special file, an
encrypted member, one past the size limits or an earlier entry of a name that comes again
(the later one is extracted, as zip tools do) is skipped and named in a note, and
nothing is ever written outside the extraction folder (files are created with O_EXCL and
O_NOFOLLOW, in folders the extraction itself made).
"""
from __future__ import annotations

import os
import re
import stat
import zipfile
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

from ..glsl.declarations import declarations
from ..glsl.reader import MAX_FILE_BYTES, ReadError, decode
from ..layout import ASSIGNMENTS

ASSIGNMENT_FILES = tuple(f"{name}.glsl" for name in ASSIGNMENTS)
MAX_MEMBERS = 2000
MAX_MEMBER_BYTES = 8 * 1024 * 1024       # a GLSL file is refused past 1 MB anyway (with a message)
MAX_TOTAL_BYTES = 64 * 1024 * 1024
MAX_NOTES = 12
SEARCH_DEPTH = 4                          # folders below the upload searched for assignment files
DEEP_SEARCH_DEPTH = 32                    # searched further only to say where the files are
IGNORED_PARTS = {"__MACOSX", ".git", ".venv", "__pycache__", "node_modules"}
CHUNK = 1 << 16
MISSING = "is missing from the submission"       # the grader's words (worker.student_file)
PREPARED_PATH = re.compile(r"(?<![\w/.-])assignments/(\w+\.glsl)\b")


# Suffixes that copying a file adds to its name: "ray_sphere (1)", "camera-1", "terrain copy",
# "terrain - Copy (2)", "camera_2".
COPY_SUFFIX = re.compile(r"(?:\s*\(\d+\)|[-_ ]\d+|\s*-?\s*copy(?:\s*\(?\d+\)?)?)+$", re.I)
NEAR_MISS_CUTOFF = 0.7
SHOWN_FOUND = 12


class SubmissionError(ValueError):
    """Nothing gradable in the upload; the message is for the student."""


def printable(name: str) -> str:
    """A file name as it can be shown on one line of a message or in JSON: bytes that are
    not UTF-8 (which Python reads as lone surrogates) as \\xff, control characters (a
    newline) and invisible format characters (a right-to-left override) as escapes, and a
    name with spaces at an end in quotes."""
    text = name.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
    text = "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in text)
    return f"'{text}'" if text != text.strip() else text


def may_be_glsl(path: Path) -> bool:
    """Whether a file that is no assignment file could be one misnamed (worth a "did you
    mean"): a .glsl file, a file with no extension, or one that holds GLSL (not a picture)."""
    extension = stem_and_extension(path.name)[1].strip()
    return extension in ("", ".glsl") or (path.is_file() and not path.is_symlink() and looks_like_glsl(path))


def stem_and_extension(name: str) -> tuple[str, str]:
    """("ray_sphere (1)", ".glsl") from "Ray_Sphere (1).GLSL": lower case, the name cut at
    its first dot."""
    stem, dot, extension = name.lower().partition(".")
    return stem.strip(), dot + extension


def assignment_stem(name: str) -> str:
    """The name less its extension, capitals and copy suffixes: "ray_sphere" for
    "Ray_Sphere (1).glsl"."""
    stem = stem_and_extension(name)[0]
    return COPY_SUFFIX.sub("", stem).strip() or stem


def looks_like_glsl(path: Path) -> bool:
    """Whether a file with another extension holds GLSL: a function definition, read as the
    grader reads GLSL (framework/glsl), in its first MAX_FILE_BYTES."""
    try:
        with open(path, "rb") as file:
            text = decode(file.read(MAX_FILE_BYTES), path.name).text
    except (OSError, ReadError):
        return False
    return any(d.kind == "function" for d in declarations(text))


def match_assignment(path: Path) -> tuple[str | None, str]:
    """The assignment file an uploaded file is (None if none), and why, for a note ("" when
    the name is exact): capitals and copy suffixes are forgiven, and another extension when
    the file holds GLSL."""
    if path.name in ASSIGNMENT_FILES:
        return path.name, ""
    stem, extension = stem_and_extension(path.name)
    target = f"{assignment_stem(path.name)}.glsl"
    if target not in ASSIGNMENT_FILES:
        return None, ""
    if extension == ".glsl":
        return target, f"{printable(path.name)} graded as {target}"
    if path.is_file() and not path.is_symlink() and looks_like_glsl(path):
        return target, f"{printable(path.name)} graded as {target} (it holds GLSL; name it {target} next time)"
    return None, ""


def near_miss(name: str) -> str | None:
    """The assignment file a name probably meant, if any: "camera.glsl" for "camra.glsl",
    "scattering_closed_form.glsl" for "ClosedForm.glsl" (the letters of a name alone, a part
    of them, or a spelling close to them)."""
    import difflib

    def letters(text: str) -> str:
        return re.sub(r"[^a-z0-9]", "", text.lower())

    guess = letters(assignment_stem(name))
    stems = {letters(f.removesuffix(".glsl")): f for f in ASSIGNMENT_FILES}
    containing = [file for compact, file in stems.items() if len(guess) >= 4 and guess in compact]
    if len(containing) == 1:
        return containing[0]
    close = difflib.get_close_matches(guess, list(stems), n=1, cutoff=NEAR_MISS_CUTOFF)
    return stems[close[0]] if close else None


@dataclass
class PreparedSubmission:
    folder: Path                          # .../assignments, the assignment files found
    found: list[str]                      # their names
    notes: list[str] = field(default_factory=list)   # what was skipped or chosen, and why
    uploaded: dict[str, str] = field(default_factory=dict)   # assignment file -> the student's path
    meant: dict[str, str] = field(default_factory=dict)      # assignment file -> a near miss uploaded

    def own_names(self, text: str) -> str:
        """A grader's message with the student's own paths: `assignments/camera.glsl` (the
        prepared folder, which the student never named) becomes the file they uploaded."""
        text = text.replace(f"{self.folder}{os.sep}", "assignments/")
        text = PREPARED_PATH.sub(lambda m: self.uploaded.get(m.group(1), m.group(1)), text)
        for file, near in self.meant.items():
            missing = f"{file} {MISSING}"
            if missing in text and near not in text:
                text = text.replace(missing, f"{missing} (you uploaded {near}: name it {file})")
        return text


def _is_link_or_special(mode: int) -> str | None:
    kind = stat.S_IFMT(mode)
    if kind == stat.S_IFLNK:
        return "a symbolic link"
    if kind not in (0, stat.S_IFREG, stat.S_IFDIR):
        return "not a regular file"
    return None


def member_problem(info: zipfile.ZipInfo) -> tuple[str | None, tuple[str, ...]]:
    """Why a zip member must not be extracted (None if it may), and its path parts."""
    name = info.filename
    if "\0" in name:
        return "its name contains a NUL byte", ()
    posix = name.replace("\\", "/")
    if posix.startswith("/") or re.match(r"^[A-Za-z]:", posix):
        return "an absolute path", ()
    parts = tuple(p for p in PurePosixPath(posix).parts if p not in ("", "."))
    if ".." in parts:
        return "its path leads out of the folder ('..')", ()
    if not parts:
        return "an empty name", ()
    special = _is_link_or_special(info.external_attr >> 16)
    if special:
        return special, ()
    if info.flag_bits & 0x1:
        return "encrypted", ()
    return None, parts


def _inside(path: Path, root: Path) -> bool:
    return os.path.realpath(path).startswith(os.path.realpath(root) + os.sep) or \
        os.path.realpath(path) == os.path.realpath(root)


def _make_folders(root: Path, parts: tuple[str, ...]) -> Path | None:
    """root/parts[0]/..., created one by one; None if one exists and is not a real folder."""
    folder = root
    for part in parts:
        folder = folder / part
        if folder.is_symlink() or (folder.exists() and not folder.is_dir()):
            return None
        if not folder.exists():
            folder.mkdir()
    return folder if _inside(folder, root) else None


def safe_extract(archive: Path, dest: Path) -> list[str]:
    """Extract the safe members of the zip `archive` into `dest` (created if needed); return
    a note for every member skipped, naming it and saying why."""
    dest.mkdir(parents=True, exist_ok=True)
    notes: list[str] = []
    total = 0
    try:
        with zipfile.ZipFile(archive) as zf:
            members = zf.infolist()
            if len(members) > MAX_MEMBERS:
                notes.append(f"{archive.name}: only the first {MAX_MEMBERS} of {len(members)} entries were read")
                members = members[:MAX_MEMBERS]
            checked = [(info, *member_problem(info)) for info in members]
            # Zip tools read the last entry of a name (an archive appended to has the newer copy last).
            last = {parts: i for i, (info, problem, parts) in enumerate(checked)
                    if problem is None and not info.is_dir()}
            for i, (info, problem, parts) in enumerate(checked):
                if problem is None and not info.is_dir() and last[parts] != i:
                    notes.append(f"{printable(archive.name)}: {info.filename!r} is in the archive twice: "
                                 f"the later entry is graded, the earlier one skipped")
                    continue
                if problem is None and (any(part in IGNORED_PARTS for part in parts)
                                        or parts[-1].startswith("._")):
                    continue              # macOS metadata and the like: not worth a note
                if problem is None and info.is_dir():
                    if _make_folders(dest, parts) is None:
                        problem = "a folder that clashes with a file or a link"
                    else:
                        continue
                if problem is None:
                    problem, written = _extract_file(zf, info, dest, parts, MAX_TOTAL_BYTES - total)
                    total += written
                if problem is not None:
                    notes.append(f"{printable(archive.name)}: skipped {info.filename!r}: {problem}")
    except (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, EOFError, NotImplementedError) as exc:
        notes.append(f"{printable(archive.name)}: not a readable zip archive ({exc})")
    return notes


def _extract_file(zf: zipfile.ZipFile, info: zipfile.ZipInfo, dest: Path, parts: tuple[str, ...],
                  budget: int) -> tuple[str | None, int]:
    folder = _make_folders(dest, parts[:-1])
    if folder is None:
        return "a folder on its path clashes with a file or a link", 0
    target = folder / parts[-1]
    limit = min(MAX_MEMBER_BYTES, budget)
    try:
        fd = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o644)
    except FileExistsError:
        return "a second entry of the same name", 0
    written = 0
    try:
        with os.fdopen(fd, "wb") as out, zf.open(info) as source:
            while True:
                chunk = source.read(CHUNK)
                if not chunk:
                    break
                written += len(chunk)
                if written > limit:
                    break
                out.write(chunk)
    except (zipfile.BadZipFile, OSError, EOFError, NotImplementedError, RuntimeError) as exc:
        target.unlink(missing_ok=True)
        return f"cannot be read ({exc})", 0
    if written > limit:
        target.unlink(missing_ok=True)
        return (f"larger than {MAX_MEMBER_BYTES // (1024 * 1024)} MB" if limit == MAX_MEMBER_BYTES
                else f"the archive unpacks to more than {MAX_TOTAL_BYTES // (1024 * 1024)} MB"), 0
    return None, written


def _walk(root: Path, depth: int = SEARCH_DEPTH, folders_too: bool = False):
    """Regular files and links under root (and its folders, if `folders_too`), not following
    links, skipping ignored folders."""
    for here, folders, files in os.walk(root, followlinks=False):
        level = len(Path(here).relative_to(root).parts)
        folders[:] = sorted(f for f in folders if f not in IGNORED_PARTS and level < depth
                            and not (Path(here) / f).is_symlink())
        for name in sorted(files + (folders if folders_too else [])):
            yield Path(here) / name


def too_deep(roots: list[Path]) -> str | None:
    """Where assignment files lie deeper than SEARCH_DEPTH folders, for the message of an
    upload in which none was found: "camera.glsl and 8 more are 5 folders deep (in a/b/c/d/e)"."""
    for root in roots:
        deep = [p for p in _walk(root, DEEP_SEARCH_DEPTH) if match_assignment(p)[0]]
        if deep:
            where = deep[0].parent.relative_to(root)
            more = f" and {len(deep) - 1} more" if len(deep) > 1 else ""
            verb = "are" if more else "is"
            return (f"{printable(deep[0].name)}{more} {verb} {len(where.parts)} folders deep "
                    f"(in {printable(where.as_posix())}); only {SEARCH_DEPTH} folders down are searched: "
                    f"put the files at the top of the upload or one folder down")
    return None


def project_of(folder: Path, root: Path) -> Path | None:
    """The copy of the course's repository (or of its release) inside the upload `root` that
    `folder` lies in: the nearest folder from `folder` up to `root` with both framework/ and
    assignments/ in it; None if none. An upload of a whole repository is graded from its
    assignments/, never from the pristine stubs its framework/ holds
    (framework/grading/expected/stubs/)."""
    for above in (folder, *folder.parents):
        if (above / "framework").is_dir() and (above / "assignments").is_dir():
            return above
        if above == root:
            break
    return None


def prepare(upload: Path, work: Path) -> PreparedSubmission:
    """Find the assignment files in `upload` (a folder, a .zip or one file) and copy them into
    work/assignments; `work` is a folder of the caller's (created if needed). A file counts
    when its name is an assignment file's, forgiving capitals, copy suffixes (" (1)", "-1",
    " copy") and, for a file that holds GLSL, another extension (match_assignment). Raises
    SubmissionError, saying what the upload holds, when nothing gradable is found."""
    work.mkdir(parents=True, exist_ok=True)
    unpacked = work / "unpacked"
    notes: list[str] = []
    roots: list[tuple[Path, str]] = []         # (folder to search, how to name it to the student)
    if upload.is_symlink():
        raise SubmissionError(f"{upload.name} is a symbolic link; upload the files themselves")
    if upload.is_file():
        if zipfile.is_zipfile(upload):
            notes += safe_extract(upload, unpacked / upload.stem)
            roots.append((unpacked / upload.stem, upload.name))
        elif upload.suffix.lower() == ".zip":
            raise SubmissionError(f"{upload.name} is not a readable zip archive")
        elif match_assignment(upload)[0]:
            single = work / "single"
            single.mkdir(exist_ok=True)
            _copy_regular(upload, single / upload.name)
            roots.append((single, ""))
        else:
            guess = near_miss(upload.name)
            raise SubmissionError(f"{upload.name} is neither an assignment file ({', '.join(ASSIGNMENT_FILES)}) "
                                  f"nor a .zip of them" + (f": did you mean {guess}?" if guess else ""))
    elif upload.is_dir():
        roots.append((upload, ""))
        for path in _walk(upload, depth=1):
            if path.suffix.lower() == ".zip" and not path.is_symlink() and path.is_file():
                if zipfile.is_zipfile(path):
                    notes += safe_extract(path, unpacked / path.stem)
                    roots.append((unpacked / path.stem, path.name))
                else:
                    notes.append(f"{path.name} is not a readable zip archive")
    else:
        raise SubmissionError(f"{upload} does not exist")
    candidates: dict[Path, dict[str, tuple[Path, str, str]]] = {}   # folder -> file -> (path, shown, why)
    root_of: dict[Path, Path] = {}             # folder -> the root it was found under
    links: list[str] = []
    others: list[str] = []                     # what else the upload holds, as the student named it
    meant: dict[str, str] = {}
    unmatched: list[str] = []                  # of those, what may have been meant as one
    for root, label in roots:
        if not root.is_dir():
            continue
        for path in _walk(root, folders_too=True):
            shown = printable(path.relative_to(root).as_posix())
            if path.is_dir() and not path.is_symlink():
                if path.name.lower().endswith(".glsl"):
                    notes.append(f"{shown}/ is a folder, not a file: not graded")
                continue
            if path.suffix.lower() == ".zip" and root == upload and len(path.relative_to(root).parts) == 1:
                continue                       # unpacked above
            if path.suffix.lower() == ".zip":
                notes.append(f"{shown}: a zip inside the upload is not opened; put its files in the upload itself")
                others.append(shown)
                continue
            file, why = match_assignment(path)
            if file is None:
                guess = near_miss(path.name) if may_be_glsl(path) else None
                others.append(shown + (f" (did you mean {guess}?)" if guess else ""))
                if guess:
                    meant.setdefault(guess, shown)
                if guess or path.name.lower().rstrip().endswith(".glsl"):
                    unmatched.append(others[-1])
                continue
            if path.is_symlink() or not path.is_file():
                links.append(f"{shown} is a symbolic link or not a regular file; submit the file itself")
                continue
            chosen = candidates.setdefault(path.parent, {})
            root_of.setdefault(path.parent, root)
            if file in chosen:
                first = chosen[file]
                keep_first = first[0].name == file or path.name != file
                kept, dropped = (first, (path, shown, why)) if keep_first else ((path, shown, why), first)
                chosen[file] = kept
                notes.append(f"{dropped[1]} ignored: {kept[1]} is graded as {file}")
            else:
                chosen[file] = (path, shown, why)
    notes += links
    if not candidates:
        held = too_deep([root for root, _ in roots if root.is_dir()]) or (
            f"the upload holds {', '.join(others[:SHOWN_FOUND])}"
            + (f" and {len(others) - SHOWN_FOUND} more files" if len(others) > SHOWN_FOUND else "")
            if others else "the upload holds no files")
        raise SubmissionError(f"no assignment files found: {held}. Upload " + ", ".join(ASSIGNMENT_FILES)
                              + " (any of them), or a .zip with them at its top level or in one folder"
                              + (f" ({'; '.join(notes[:3])})" if notes else ""))

    def rank(folder: Path):
        project = project_of(folder, root_of[folder])
        return (project is not None and folder != project / "assignments", -len(candidates[folder]),
                len(folder.parts), str(folder))

    chosen_folder = sorted(candidates, key=rank)[0]
    ignored = [p for folder, files in candidates.items() if folder != chosen_folder for p in files]
    if ignored:
        where = ("the project's assignments/" if project_of(chosen_folder, root_of[chosen_folder]) is not None
                 else "the folder that has the most of them")
        notes.append(f"ignored {len(ignored)} other copies of assignment files outside {where}")
    if unmatched:
        notes.append(f"not assignment files, not graded: {', '.join(unmatched[:SHOWN_FOUND])}")
    target = work / "assignments"
    target.mkdir(exist_ok=True)
    found, uploaded = [], {}
    for file, (path, shown, why) in sorted(candidates[chosen_folder].items()):
        problem = _copy_regular(path, target / file)
        if problem:
            notes.append(f"{shown}: {problem}")
            continue
        found.append(file)
        uploaded[file] = shown
        if why:
            notes.append(why)
    if len(notes) > MAX_NOTES:
        notes = notes[:MAX_NOTES] + [f"... and {len(notes) - MAX_NOTES} more"]
    return PreparedSubmission(target, found, notes, uploaded,
                              {file: near for file, near in meant.items() if file not in found})


def misnamed(folder: Path) -> list[str]:
    """Notes on the files of a folder graded as is (`atmos grade`) that are probably assignment
    files under another name ("Terrain.glsl: not graded; did you mean terrain.glsl?")."""
    notes = []
    for path in sorted(folder.iterdir()) if folder.is_dir() else []:
        if path.name in ASSIGNMENT_FILES or not path.is_file():
            continue
        file, _ = match_assignment(path)
        guess = file or (near_miss(path.name) if may_be_glsl(path) else None)
        if guess and not (folder / guess).exists():
            notes.append(f"{printable(path.name)} is not graded: did you mean {guess}? (rename it)")
    return notes


def with_own_names(grade, prepared: PreparedSubmission):
    """The grade (a runner.GradeReport, changed in place and returned) with every message in
    the student's own file names (PreparedSubmission.own_names)."""
    for a in grade.assignments:
        a.problem = prepared.own_names(a.problem)
        for t in a.tests:
            t.output = prepared.own_names(t.output)
    grade.notes = [prepared.own_names(n) for n in grade.notes]
    return grade


def _copy_regular(source: Path, target: Path) -> str | None:
    """Copy a regular file's bytes (at most MAX_MEMBER_BYTES), never through a link."""
    try:
        fd = os.open(source, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError as exc:
        return f"cannot be read ({exc.strerror})"
    with os.fdopen(fd, "rb") as file:
        if not stat.S_ISREG(os.fstat(file.fileno()).st_mode):
            return "not a regular file"
        data = file.read(MAX_MEMBER_BYTES + 1)
    if len(data) > MAX_MEMBER_BYTES:
        return f"larger than {MAX_MEMBER_BYTES // (1024 * 1024)} MB; skipped"
    target.write_bytes(data)
    return None
