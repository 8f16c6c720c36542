"""The course a grading run is for, as one frozen value: where its solutions are, whether
this copy is a student release, what the tests compare with, the course seed, the limits of a
worker process and where the solution's renders are cached.

It is built once at each entry point (the `atmos` command line, the worker's main, the
Gradescope run, the demo) from that entry point's arguments and environment
(Course.from_environment), and passed down; no module below an entry point reads an
environment variable or asks whether this is a release. A worker process gets its parent's
course on its command line (to_json / from_json), so both grade under the same value.

    ATMOS_EXPECTED            a folder of stored expected data to grade against
    ATMOS_PROBE_SEED          the course seed (a whole number >= 0; default 0)
    ATMOS_WORKER_MEMORY_GIB   a worker's address space limit in GiB (default 1.5)
    ATMOS_CACHE               the cache folder of the solution's renders and the reference's probe
                              sets (default ~/.cache/atmos)
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from ..layout import SOLUTIONS_DIR, is_release
from ..methods import MethodInfo, registry
from .expected import EXPECTED_DIR, MANIFEST, ExpectedDataError, ExpectedSource

EXPECTED_VARIABLE = "ATMOS_EXPECTED"
# The probes' cases and the scenes' draws take the seed from the course (make_probe(name,
# seed)); a worker gets it with the rest of its parent's course, on its command line.
PROBE_SEED_VARIABLE = "ATMOS_PROBE_SEED"
MEMORY_VARIABLE = "ATMOS_WORKER_MEMORY_GIB"
CACHE_VARIABLE = "ATMOS_CACHE"
# A worker grading the scattering assignments peaks at about 0.8-1.0 GiB of address space with
# llvmpipe (measured, VmPeak), most of it reserved and never touched (RSS 0.13-0.3 GB).
MEMORY_LIMIT_GIB = 1.5
# The wall clock is only a backstop, this many times a worker's CPU limit, for a worker that
# waits instead of working.
WALL_CLOCK_FACTOR = 4.0


class CourseError(ValueError):
    """An environment variable that does not say what it must; the message names it."""


@dataclass(frozen=True)
class Course:
    solutions_dir: Path = SOLUTIONS_DIR     # the reference files (absent from a release)
    release: bool = False           # a student release: no solutions/, stored expected data
    expected_folder: Path | None = None     # stored expected data; None: the live solutions
    seed: int = 0                   # the course seed of the probes' cases and scene draws
    # Whether each submission's probe cases are drawn from the course seed mixed with a digest
    # of the file they grade (probe_seed): a student's run on Gradescope, where a failing
    # probe's printed expected values would otherwise answer the next upload.
    cases_per_submission: bool = False
    memory_gib: float = MEMORY_LIMIT_GIB
    wall_clock_factor: float = WALL_CLOCK_FACTOR
    cache_dir: Path = Path.home() / ".cache" / "atmos"
    # The variables the entry point's process had, which its worker processes inherit (a
    # course made without them gives its workers only their PYTHONPATH and thread counts).
    environment: tuple[tuple[str, str], ...] = field(default=(), repr=False, compare=False)

    @classmethod
    def from_environment(cls, environ: Mapping[str, str] | None = None, **changes) -> "Course":
        """The course of this copy under `environ` (by default the process's environment),
        with `changes` (field values) on top."""
        environ = os.environ if environ is None else environ
        release = is_release()
        override = environ.get(EXPECTED_VARIABLE)
        if override:
            expected = Path(override).resolve()
        elif release and (EXPECTED_DIR / MANIFEST).is_file():
            expected = EXPECTED_DIR
        else:
            expected = None
        try:
            seed = course_seed(environ.get(PROBE_SEED_VARIABLE, ""))
        except ValueError as exc:
            raise CourseError(str(exc)) from None
        cache = Path(environ.get(CACHE_VARIABLE, Path.home() / ".cache" / "atmos"))
        values = dict(release=release, expected_folder=expected, seed=seed, memory_gib=memory_gib(environ),
                      cache_dir=cache, environment=tuple(sorted(environ.items())))
        return cls(**{**values, **changes})

    @property
    def methods(self) -> tuple[MethodInfo, ...]:
        """The methods this copy of the course has (a release has no staff-only ones)."""
        return registry(self.release)

    def probe_seed(self, graded_text: str) -> int:
        """The seed of the probes' cases for an assignment whose file compiles as `graded_text`:
        the course seed, or with cases_per_submission one drawn from a digest of the course seed
        and that text, so that any edit of the file draws other cases and the same file always
        the same ones. The digest is of the one assignment's file, as the grader compiles it:
        its cases move only with it (an edit of another assignment changes nothing here), and two
        uploads that compile the same text get the same cases. The scene tests' views keep the
        course seed (their solution renders are made once, in the Gradescope archive's setup step)."""
        if not self.cases_per_submission:
            return self.seed
        digest = hashlib.sha256(f"{self.seed}\n".encode() + graded_text.encode("utf-8")).digest()
        return int.from_bytes(digest[:8], "big")

    def expected_source(self) -> ExpectedSource:
        """Where the tests' expected data comes from; raises ExpectedDataError where there is
        nothing to grade against."""
        if self.expected_folder is not None:
            return ExpectedSource(self.expected_folder)
        if not self.release:
            return ExpectedSource(None, self.cache_dir)
        raise ExpectedDataError("there is nothing to grade against: neither solutions/ nor the stored "
                                f"expected data of a release ({EXPECTED_DIR / MANIFEST})")

    def to_json(self) -> str:
        """The course as a worker's command line carries it (without the environment, which
        the worker process inherits)."""
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "environment"}
        return json.dumps({k: str(v) if isinstance(v, Path) else v for k, v in values.items()})

    @classmethod
    def from_json(cls, text: str) -> "Course":
        values = json.loads(text)
        paths = {f.name for f in dataclasses.fields(cls) if "Path" in str(f.type)}
        return cls(**{k: Path(v) if k in paths and v is not None else v for k, v in values.items()})


def course_seed(text: str) -> int:
    """The course seed as $ATMOS_PROBE_SEED gives it (empty: 0), or a one-line error."""
    try:
        seed = int(text or 0)
    except ValueError:
        raise ValueError(f"{PROBE_SEED_VARIABLE} must be a whole number >= 0, not {text!r}") from None
    if seed < 0:
        raise ValueError(f"{PROBE_SEED_VARIABLE} must be a whole number >= 0, not {text!r}")
    return seed


def memory_gib(environ: Mapping[str, str]) -> float:
    """A worker's address space limit: $ATMOS_WORKER_MEMORY_GIB, else MEMORY_LIMIT_GIB."""
    text = environ.get(MEMORY_VARIABLE, "")
    try:
        value = float(text) if text else MEMORY_LIMIT_GIB
    except ValueError:
        raise CourseError(f"{MEMORY_VARIABLE}={text!r}: expected a number of GiB") from None
    if not value > 0:
        raise CourseError(f"{MEMORY_VARIABLE}={text!r}: must be > 0")
    return value
