"""The course's layout: where its files are, the assignments in the handout's order, and
whether this copy is the staff's repository or a student release (decided here, once)."""
from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
SHADER_DIR = PACKAGE_DIR / "shaders"
PROJECT_DIR = PACKAGE_DIR.parent
ASSIGNMENTS_DIR = PROJECT_DIR / "assignments"
SOLUTIONS_DIR = PROJECT_DIR / "solutions"

# The course's assignments (600 points), then the handout's bonus assignments (extensions
# graded by the same rules, their points outside the 600), all in the handout's order.
COURSE_ASSIGNMENTS = ("camera", "ray_sphere", "terrain", "scattering_slow", "scattering_lut",
                      "scattering_closed_form")
BONUS_ASSIGNMENTS = ("shadow_split", "closed_form_all", "skyview")
ASSIGNMENTS = COURSE_ASSIGNMENTS + BONUS_ASSIGNMENTS


def is_bonus(assignment: str) -> bool:
    return assignment in BONUS_ASSIGNMENTS


def is_release() -> bool:
    """A student release is the staff's repository without solutions/: there the student's
    own files stand in for the reference, and the grader compares with stored data."""
    return not SOLUTIONS_DIR.is_dir()
