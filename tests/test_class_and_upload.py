"""Class grading, uploads and the Gradescope entry point against hostile or unusual input:
the worker's environment on a many-core machine, entries of a class folder that are not
submissions, students' ids, reruns, and odd zip members and file names."""
import csv
import json
import os
import zipfile
from pathlib import Path

import pytest

from framework.course import class_grading, gradescope
from framework.course.submission_upload import SubmissionError, prepare, safe_extract
from framework.grading import runner
from framework.layout import SOLUTIONS_DIR

CAMERA = (SOLUTIONS_DIR / "camera.glsl").read_text()


def folder_of(path: Path, files: dict[str, str]) -> Path:
    path.mkdir(parents=True)
    for name, text in files.items():
        (path / name).write_text(text)
    return path


# -- the worker's threads ---------------------------------------------------------------------------

def test_the_workers_keep_two_llvmpipe_threads_on_a_many_core_container(tmp_path, monkeypatch):
    """A container granting 64 cores, with LP_NUM_THREADS set to them by its image: the
    workers of a submission's run and of the self-check still get llvmpipe's 2 threads."""
    seen = []

    def no_worker(command, env, *args):
        seen.append((env["LP_NUM_THREADS"], env["OPENBLAS_NUM_THREADS"]))
        return runner.WorkerExit(1, 0.0, 0, False, "")

    monkeypatch.setattr(gradescope, "available_cores", lambda: 64)
    monkeypatch.setenv("LP_NUM_THREADS", "64")
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "64")
    monkeypatch.setattr(runner, "run_limited", no_worker)
    root = tmp_path / "autograder"
    folder_of(root / "submission", {"camera.glsl": CAMERA})
    assert gradescope.run(root) == 0
    assert json.loads((root / "results" / "results.json").read_text())["score"] == 0
    assert seen and set(seen) == {("2", "1")}
    seen.clear()
    assert gradescope.selfcheck() == 1          # no worker ran: the self-check fails, as it must
    assert seen and set(seen) == {("2", "1")}
