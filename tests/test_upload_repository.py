"""A zip of a whole repository (the staff's or a release's) is graded from its assignments/,
not from the pristine stubs under framework/grading/expected/stubs/ or any other folder that
happens to hold more assignment-named files."""
import zipfile
from pathlib import Path

import pytest

from framework.course.submission_upload import ASSIGNMENT_FILES, prepare
from framework.layout import SOLUTIONS_DIR

STUB = "// the pristine stub\n"


def repository_zip(path: Path, top: str, own: dict[str, str]) -> Path:
    """A zip laid out as a release folder: every stub under framework/grading/expected/stubs/
    and a copy in the framework's sources, the student's own files in assignments/."""
    with zipfile.ZipFile(path, "w") as zf:
        for name in ASSIGNMENT_FILES:
            zf.writestr(f"{top}framework/grading/expected/stubs/{name}", STUB)
            zf.writestr(f"{top}framework/stubs/{name}", STUB)
        zf.writestr(f"{top}README.md", "# the course\n")
        for name, text in own.items():
            zf.writestr(f"{top}assignments/{name}", text)
    return path


@pytest.mark.parametrize("top", ["", "release/", "atmos-main/"])
def test_a_zipped_repository_is_graded_from_its_assignments(tmp_path, top):
    own = {name: (SOLUTIONS_DIR / name).read_text() for name in ("camera.glsl", "ray_sphere.glsl")}
    upload = repository_zip(tmp_path / "repo.zip", top, own)
    prepared = prepare(upload, tmp_path / "work")
    assert sorted(prepared.found) == sorted(own)
    for name, text in own.items():
        assert (prepared.folder / name).read_text() == text
    assert any("outside the project's assignments/" in note for note in prepared.notes), prepared.notes


def test_a_plain_zip_still_takes_the_folder_with_the_most_files(tmp_path):
    camera = (SOLUTIONS_DIR / "camera.glsl").read_text()
    upload = tmp_path / "work.zip"
    with zipfile.ZipFile(upload, "w") as zf:
        zf.writestr("old/camera.glsl", "// an old copy\n")
        zf.writestr("new/camera.glsl", camera)
        zf.writestr("new/terrain.glsl", STUB)
    prepared = prepare(upload, tmp_path / "work")
    assert (prepared.folder / "camera.glsl").read_text() == camera
    assert any("outside the folder that has the most of them" in note for note in prepared.notes)
