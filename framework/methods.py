"""The registry of scattering methods: everything the framework needs to know about each one.

A method is a GLSL file that render.frag includes as SCATTERING, selected by a define. The
course's three (the assignments' slow integral, lookup table and O'Neil's closed form) keep
their `#if defined(METHOD_...)` branch in render.frag; every other method's file defines
the two macros render.frag calls itself:

    IN_SCATTERING(eye, dir, t_start, t_end, view_transmittance) -> vec3 radiance
    OPTICAL_DEPTH_TO_SUN(p) -> float D(p -> top) towards the sun

A method that reads an optical-depth table names the fragment shader that builds it
(framework/lut.py builds and caches the table; the renderer binds it as u_optical_depth_table).

The slow integral split at the shadow is the handout's bonus assignment A: its integral is
in solutions/shadow_split.glsl (the student's own file in a release), so a release renders
it with the student's work, as it does the course's three; the Chapman closed form for every
ray is bonus assignment B (solutions/closed_form_all.glsl), both rendered the same way. The
sky-view table's mapping and lookup are bonus assignment C (solutions/skyview.glsl); the
framework's sky-view method has a mapping of its own (shaders/skyview_mapping.glsl: no acos
per pixel, and a table of 128 columns for 192), and a method in its bonus form
(Method.bonus_form, which the grader's scene tests of a bonus use) is drawn by the bonus's
own functions instead, the student's in a grade. The other
splits and the fitted closed form for every ray are written out as the assignments'
integrals improved: their GLSL would show a student the structure of assignments 4-6, so
they stay in the staff's repository and are not in a student release (course/release.py
leaves their files out; registry(release=True) leaves them out of what a release offers).
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class MethodInfo:
    name: str                     # what --method takes
    scattering_file: str          # included by render.frag as SCATTERING
    define: str                   # the define that selects it in render.frag
    models: str                   # what it models, one line
    cost: str                     # its cost per pixel, one line (N view, M light samples)
    table_builder: str | None = None   # fragment shader building its optical-depth table
    light_samples: bool = False   # whether M (inner samples) is used
    scale_fit: bool = False       # whether it evaluates scale() (O'Neil's or a fitted one)
    fitted_scale: bool = False    # whether its scale() is always the one fitted to the scene
    shadow_split: bool = False    # splits the view ray at the planet's shadow (HAS_SHADOW)
    shadow_per_sample: bool = False   # tests the shadow once per sample: its picture steps
                                      # (bands) where the shadow's edge is in view
    course: bool = False          # one of the assignments' methods (solutions/)
    bonus: str = ""               # the bonus assignment whose file holds its integral
    staff_only: bool = False      # withheld from a student release (see the module's note)
    # The scale heights H0 (fractions of T) where it holds, and why not outside: a scene
    # outside is refused for this method (scale_height_problem).
    scale_heights: tuple[float, float] = (0.0, math.inf)
    scale_height_limit: str = ""

    @property
    def needs_table(self) -> bool:
        return self.table_builder is not None

    def loop_iterations(self, view_samples: int, light_samples: int) -> int:
        """Loop iterations per pixel: N (2M + 1) with nested sums, N otherwise."""
        return view_samples * (2 * light_samples + 1) if self.light_samples else view_samples


ALL_METHODS: tuple[MethodInfo, ...] = (
    MethodInfo("slow", "scattering_slow.glsl", "METHOD_SLOW",
               "Nishita's nested sums, midpoint rule, shadow tested per sample",
               "N (2M + 1) density evaluations", light_samples=True, shadow_per_sample=True,
               course=True),
    MethodInfo("lut", "scattering_lut.glsl", "METHOD_LUT",
               "outer sum with optical depths from a D(h, mu) table, mu uniform",
               "N density evaluations, 2N + 2 table reads", table_builder="lut_build.frag",
               shadow_per_sample=True, course=True),
    MethodInfo("closed", "scattering_closed_form.glsl", "METHOD_CLOSED_FORM",
               "O'Neil's scale() closed form; no planet shadow, valid up to 90 degrees",
               "N density evaluations, 2N + 2 scale() calls", scale_fit=True, course=True),
    MethodInfo("slow_split", "scattering_slow_split.glsl", "METHOD_SLOW_SPLIT",
               "nested sums over the sunlit parts of the view ray (shadow split in closed form), "
               "two-point Gauss-Legendre panels (bonus assignment A)",
               "N (2M + 1) density evaluations and one shadow interval", light_samples=True,
               shadow_split=True, bonus="shadow_split"),
    MethodInfo("lut_split", "scattering_lut_split.glsl", "METHOD_LUT_SPLIT",
               "the lookup table (mu uniform) with the outer sum over the sunlit parts of the view ray",
               "N density evaluations, 2N + 2 table reads, one shadow interval",
               table_builder="lut_build.frag", shadow_split=True, staff_only=True),
    MethodInfo("precomputed", "precomputed_scattering.glsl", "METHOD_PRECOMPUTED",
               "Bruneton's precomputed single-scattering table J(r, mu, mu_s, nu), built once per "
               "atmosphere, with each ray's optical depth beside J",
               "1 read of the table's slice at the camera (drawn every frame) or at the top of "
               "the atmosphere (from space), J and D together; 1 optical-depth read for lit ground",
               table_builder="lut_build.frag"),
    MethodInfo("skyview", "skyview_scattering.glsl", "METHOD_SKYVIEW",
               "Hillaire's sky-view table, ray-marched (N samples) every frame: for a camera in "
               "the air by the framework's mapping (bonus C's in its bonus form), from space a "
               "table of the camera's rays",
               "1 sky-view read, J and D together (the table drawn every frame over the texels "
               "the view reads; from space drawn whole); near the top of the air the LUT's march",
               table_builder="lut_build.frag", shadow_per_sample=True, bonus="skyview"),
    MethodInfo("lut_horizon", "scattering_lut_horizon.glsl", "METHOD_LUT_HORIZON",
               "a table of D / rho(h) parameterised for the horizon (Bruneton 2017), rays in "
               "the air only, outer sum over the sunlit parts of the view ray",
               "N density evaluations, 2N + 2 table reads, one shadow interval",
               table_builder="lut_build_horizon.frag", shadow_split=True, staff_only=True,
               scale_heights=(1 / 80, math.inf),
               scale_height_limit="its table holds D / rho(h), which spans exp(1 / H0) over the "
                                  "atmosphere: float32 overflows past exp(88) (NaN pixels from space "
                                  "at H0 = 0.002)"),
    MethodInfo("closed_all", "scattering_closed_all.glsl", "METHOD_CLOSED_ALL",
               "scale() fitted to the atmosphere, downward rays by the Chapman identity, "
               "the planet's shadow split in closed form",
               "N density evaluations, 2N + 2 closed-form depths, one shadow interval",
               fitted_scale=True, shadow_split=True, staff_only=True),
    MethodInfo("closed_chapman", "scattering_closed_chapman.glsl", "METHOD_CLOSED_CHAPMAN",
               "the Chapman function (Gaussian integral, erfcx) for scale heights up to H0 = 0.5, "
               "top and downward rays by subtraction, the planet's shadow split in closed form "
               "(bonus assignment B)",
               "N density evaluations, 2N + 2 closed-form depths (three exp each), one shadow interval",
               shadow_split=True, bonus="closed_form_all", scale_heights=(0.0, 0.5),
               scale_height_limit="its Chapman function is the asymptotic one for a thin atmosphere, "
                                  "R / (H0 T) large: within 1% on the presets up to H0 = 0.5 (0.72% "
                                  "at sunset), 1.9% at 1, 9% at 4, 124% at 100"),
)


def registry(release: bool = False) -> tuple[MethodInfo, ...]:
    """The methods a copy of the course has: every one in the staff's repository, all but
    the staff-only ones in a student release (Course.methods)."""
    return tuple(info for info in ALL_METHODS if not (info.staff_only and release))


def names(release: bool = False) -> tuple[str, ...]:
    return tuple(info.name for info in registry(release))


COURSE_METHODS = tuple(info.name for info in ALL_METHODS if info.course)
# The methods a scene test may render: the course's and those of the bonus assignments.
GRADED_METHODS = tuple(info.name for info in ALL_METHODS if info.course or info.bonus)


def method_info(name: str) -> MethodInfo:
    """The registry entry of `name`; KeyError names the known methods."""
    for info in ALL_METHODS:
        if info.name == name:
            return info
    raise KeyError(f"unknown method {name!r}; choose one of {', '.join(names())}")


def scale_height_problem(name: str, scale_height: float) -> str | None:
    """Why method `name` does not hold at the scale height H0 (a fraction of T), or None."""
    info = method_info(name)
    low, high = info.scale_heights
    if low <= scale_height <= high:
        return None
    bound = f"at least {low:g}" if scale_height < low else f"at most {high:g}"
    return (f"method {name}: atmosphere.scale_height must be {bound} for this method, got "
            f"{scale_height!r}: {info.scale_height_limit}")


def listing(release: bool = False) -> list[str]:
    """One line per method for `atmos methods`: name, what it models, its cost per pixel."""
    methods = registry(release)
    width = max(len(info.name) for info in methods)
    return [f"{info.name:{width}s}  {info.models}; per pixel: {info.cost}" for info in methods]
