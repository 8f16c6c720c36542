"""A submission as a student uploads it, made into a folder of assignment files.

Students upload either the GLSL files they changed or a .zip of them; a zip may hold the files
at its top level or inside one folder (e.g. assignments/). Gradescope puts the upload into
/autograder/submission (a zip as is, or unpacked); a class folder has one folder or one .zip
per student. `prepare` finds the assignment files in any of these and copies them, as regular
files, into a folder named assignments/ (so messages read `assignments/camera.glsl:12`).

Zip archives are extracted by `safe_extract`, never by zipfile's own extractall: a member whose
name is absolute, has a drive letter, `..` or a NUL, a symbolic link or other special file, an
encrypted member, one past the size limits or a duplicate is skipped and named in a note, and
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

from ..programs import ASSIGNMENTS

ASSIGNMENT_FILES = tuple(f"{name}.glsl" for name in ASSIGNMENTS)
MAX_MEMBERS = 2000
MAX_MEMBER_BYTES = 8 * 1024 * 1024       # a GLSL file is refused past 1 MB anyway (with a message)
MAX_TOTAL_BYTES = 64 * 1024 * 1024
MAX_NOTES = 12
SEARCH_DEPTH = 4                          # folders below the upload searched for assignment files
IGNORED_PARTS = {"__MACOSX", ".git", ".venv", "__pycache__", "node_modules"}
CHUNK = 1 << 16


class SubmissionError(ValueError):
    """Nothing gradable in the upload; the message is for the student."""


@dataclass
class PreparedSubmission:
    folder: Path                          # .../assignments, the assignment files found
    found: list[str]                      # their names
    notes: list[str] = field(default_factory=list)   # what was skipped or chosen, and why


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
            for info in members:
                problem, parts = member_problem(info)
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
                    notes.append(f"{archive.name}: skipped {info.filename!r}: {problem}")
    except (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, EOFError, NotImplementedError) as exc:
        notes.append(f"{archive.name}: not a readable zip archive ({exc})")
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


def _walk(root: Path, depth: int = SEARCH_DEPTH):
    """Regular files and links under root, not following links, skipping ignored folders."""
    for here, folders, files in os.walk(root, followlinks=False):
        level = len(Path(here).relative_to(root).parts)
        folders[:] = sorted(f for f in folders if f not in IGNORED_PARTS and level < depth
                            and not (Path(here) / f).is_symlink())
        for name in sorted(files):
            yield Path(here) / name


def prepare(upload: Path, work: Path) -> PreparedSubmission:
    """Find the assignment files in `upload` (a folder, a .zip or one .glsl file) and copy them
    into work/assignments; `work` is a folder of the caller's (created if needed). Raises
    SubmissionError when nothing gradable is found."""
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
        elif upload.name in ASSIGNMENT_FILES:
            single = work / "single"
            single.mkdir(exist_ok=True)
            _copy_regular(upload, single / upload.name)
            roots.append((single, ""))
        else:
            raise SubmissionError(f"{upload.name} is neither an assignment file ({', '.join(ASSIGNMENT_FILES)}) "
                                  f"nor a .zip of them")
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
    candidates: dict[Path, list[Path]] = {}
    links: list[str] = []
    for root, label in roots:
        if not root.is_dir():
            continue
        for path in _walk(root):
            if path.name not in ASSIGNMENT_FILES:
                continue
            shown = "/".join(filter(None, [label, path.relative_to(root).as_posix()]))
            if path.is_symlink() or not path.is_file():
                links.append(f"{shown} is a symbolic link or not a regular file; submit the file itself")
                continue
            candidates.setdefault(path.parent, []).append(path)
    notes += links
    if not candidates:
        raise SubmissionError("no assignment files found: upload " + ", ".join(ASSIGNMENT_FILES)
                              + " (any of them), or a .zip with them at its top level or in one folder"
                              + (f" ({'; '.join(notes[:3])})" if notes else ""))

    def rank(folder: Path):
        return (-len(candidates[folder]), len(folder.parts), str(folder))

    chosen = sorted(candidates, key=rank)[0]
    others = [p for folder, paths in candidates.items() if folder != chosen for p in paths]
    if others:
        notes.append(f"ignored {len(others)} other copies of assignment files outside the folder that "
                     f"has the most of them")
    target = work / "assignments"
    target.mkdir(exist_ok=True)
    found = []
    for path in sorted(candidates[chosen]):
        problem = _copy_regular(path, target / path.name)
        if problem:
            notes.append(f"{path.name}: {problem}")
        else:
            found.append(path.name)
    if len(notes) > MAX_NOTES:
        notes = notes[:MAX_NOTES] + [f"... and {len(notes) - MAX_NOTES} more"]
    return PreparedSubmission(target, found, notes)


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
