"""Scene description: planet, atmosphere, sun and camera, loaded from TOML presets.

Units (see README, "The model"): lengths are world units (the planet radius is 10 in the
course's scenes, 6360 in the real-Earth preset, which is in km). The scale height is a
fraction of the atmosphere's thickness T = Ro - Ri, as in O'Neil's H0 = 0.25. Angles in scene
files are degrees. Directions are normalised on load; a zero-length one is rejected.
"""
from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import numbers
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from .methods import COURSE_METHODS, method_info, names as method_names

PRESET_DIR = Path(__file__).parent / "scenes"


class SceneError(ValueError):
    """An impossible or malformed scene; the message names the file and the field."""


# What the float32 shaders can represent and resolve (framework/METHODS.md, "Stability at the extremes").
# Distances are squared in the ray-sphere tests: with these radii and MAX_CAMERA_DISTANCE the
# squares stay below 1e34 and above 1e-22 (float32: 1e-38 to 3e38). Measured: the images are the
# same at every scale from Ri = 1e-13 to 1e16; the LUT breaks at Ri = 1e-15, squares overflow
# for a camera 1e20 away.
RADIUS_RANGE = (1e-6, 1e12)            # planet and atmosphere radii, world units
# The altitude h = (|P| - Ri) / T of a float32 position near the ground is resolved to
# 2^-23 Ri / T: T >= 1e-4 Ri keeps that step below 1.2e-3 T, and a scale height in world
# units H0 T >= 1e-5 Ri keeps the density's rounding below about 1%.
MIN_THICKNESS = 1e-4                   # T / Ri
MIN_SCALE_HEIGHT = 1e-5                # H0 T / Ri
# H0 itself (a fraction of T): the float64 reference's Gauss-Legendre rules (48 nodes) resolve
# the density to 2e-3 (measured against 384 nodes on every preset: within 1e-5 there, 11% off
# on the grazing preset at 4.1e-4). Above 1e9 the density is 1 to within 1e-9, and H0 T stays
# inside float32 at the largest radii.
SCALE_HEIGHT_RANGE = (2e-3, 1e9)
# Rayleigh's 1 / lambda^4 law holds from the ultraviolet to the thermal infrared (um).
WAVELENGTH_RANGE = (0.1, 10.0)
MAX_COEFFICIENT = 1e3                  # Kr and Km: 4 pi K / lambda^4 stays far below float32's limit
# ESun: the radiance stays below about 1e21, and above float32's smallest normal numbers
# (1e-38; llvmpipe flushes smaller ones to 0) where the air scatters at all.
SUN_INTENSITY_RANGE = (1e-6, 1e6)
EXPOSURE_RANGE = (1e-6, 1e6)           # the display's exposure * radiance stays inside float32
# Sun elevation and azimuth in a scene file, degrees.
ELEVATION_RANGE = (-90.0, 90.0)
AZIMUTH_RANGE = (-360.0, 360.0)
# The Mie peak 2 / (1 + g)^2 needs 1 - |g| well above float32's 6e-8, and float32 rounds
# cos theta of two unit vectors a few ulps past -1 or 1, where the phase function's base
# (1 + g)^2 - 2 g (1 + cos) must stay positive: measured, g = -0.9999 gives NaN looking exactly
# into the sun with every method, g = -0.999 does not.
MAX_MIE_G = 1.0 - 1e-3
FOV_RANGE = (0.01, 180.0)              # degrees; narrower, float32 rays cannot tell pixels apart
# Farther than this, the float32 ray-sphere test (o - (o.d) d cancels to |o| 6e-8) cannot
# place the planet to better than 1% of its radius.
MAX_CAMERA_DISTANCE = 1e5              # atmosphere radii from the centre
MAX_QUOTED = 100                       # characters of a bad value quoted in a message


def _short(text: str) -> str:
    """text cut to MAX_QUOTED characters, so that a huge value makes a short message."""
    return text if len(text) <= MAX_QUOTED else f"{text[:MAX_QUOTED]}... ({len(text)} characters)"


def _quote(value) -> str:
    try:
        return _short(repr(value))
    except ValueError:             # an int too long for Python to print (over 4300 digits)
        return f"an {type(value).__name__} too long to print"


def _key(name: str) -> str:
    """A TOML key as a message shows it: bare if it reads as a name, else quoted."""
    return _short(name) if name.isidentifier() else _quote(name)


def _number(value, where: str) -> float:
    """The one type rule for numbers: int or float (numpy's too), never a string or a bool."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise SceneError(f"{where}: expected a number, got {_quote(value)}")
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise SceneError(f"{where}: expected a finite number, got {_quote(value)}")
    return number


def _in_range(value, where: str, low: float, high: float, why: str = "",
              low_open: bool = False, high_open: bool = False) -> float:
    number = _number(value, where)
    if number < low or number > high or (low_open and number == low) or (high_open and number == high):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise SceneError(f"{where}: must lie in {interval}{why}, got {_quote(value)}")
    return number


def _vector(value, where: str) -> tuple[float, float, float]:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise SceneError(f"{where}: expected three numbers, got {_quote(value)}")
    return tuple(_number(x, f"{where}[{i}]") for i, x in enumerate(value))


def _length(v) -> float:
    """|v|, divided by its largest component first so that no square overflows or underflows
    (inf only where the length itself is past float64)."""
    v = np.asarray(v, dtype=np.float64)
    largest = float(np.abs(v).max())
    return largest * float(np.linalg.norm(v / largest)) if largest > 0.0 else 0.0


def _unit(value, where: str) -> tuple[float, float, float]:
    """The direction normalised: any finite, non-zero vector has one."""
    v = np.asarray(_vector(value, where))
    largest = float(np.abs(v).max())
    if largest == 0.0:
        raise SceneError(f"{where}: zero-length direction")
    if abs(_length(v) - 1.0) > 1e-12:     # unit vectors are kept bit for bit (TOML round trip)
        v = v / largest
        v = v / float(np.linalg.norm(v))
    return tuple(float(x) for x in v)


def _set(obj, **values) -> None:
    """Store checked, normalised values in a frozen dataclass (from its __post_init__)."""
    for name, value in values.items():
        object.__setattr__(obj, name, value)


@dataclass(frozen=True)
class Planet:
    radius: float = 10.0          # Ri, world units
    terrain: bool = True          # shade the surface (albedo, Lambert); False: a black ground

    def __post_init__(self):
        if not isinstance(self.terrain, bool):
            raise SceneError(f"planet.terrain: expected true or false, got {_quote(self.terrain)}")
        _set(self, radius=_in_range(self.radius, "planet.radius", *RADIUS_RANGE, " world units"))


@dataclass(frozen=True)
class Atmosphere:
    radius: float = 10.25                         # Ro, world units
    scale_height: float = 0.25                    # H0, fraction of T = Ro - Ri
    rayleigh: float = 0.0025                      # Kr; K_R(lambda) = Kr / lambda^4
    mie: float = 0.0010                           # Km, wavelength independent
    mie_g: float = -0.99                          # O'Neil's sign convention (see README)
    wavelengths: tuple[float, float, float] = (0.650, 0.570, 0.475)   # red, green, blue, um
    sun_intensity: float = 20.0                   # ESun

    def __post_init__(self):
        _set(self,
             radius=_in_range(self.radius, "atmosphere.radius", *RADIUS_RANGE, " world units"),
             scale_height=_in_range(self.scale_height, "atmosphere.scale_height", *SCALE_HEIGHT_RANGE,
                                    " (a fraction of Ro - Ri; under 0.002 the float64 reference's "
                                    "quadrature cannot resolve the density)"),
             rayleigh=_in_range(self.rayleigh, "atmosphere.rayleigh", 0.0, MAX_COEFFICIENT),
             mie=_in_range(self.mie, "atmosphere.mie", 0.0, MAX_COEFFICIENT),
             mie_g=_in_range(self.mie_g, "atmosphere.mie_g", -MAX_MIE_G, MAX_MIE_G,
                             " (closer to -1 or 1, the float32 phase function turns NaN at its peak)"),
             wavelengths=tuple(_in_range(w, f"atmosphere.wavelengths[{i}]", *WAVELENGTH_RANGE, " um")
                               for i, w in enumerate(_vector(self.wavelengths, "atmosphere.wavelengths"))),
             sun_intensity=_in_range(self.sun_intensity, "atmosphere.sun_intensity",
                                     *SUN_INTENSITY_RANGE, " (the radiance must stay inside float32)"))


@dataclass(frozen=True)
class Sun:
    direction: tuple[float, float, float] = (0.0, 1.0, 0.0)   # unit vector towards the sun

    def __post_init__(self):
        _set(self, direction=_unit(self.direction, "sun.direction"))


@dataclass(frozen=True)
class Camera:
    position: tuple[float, float, float] = (0.0, 10.001, 0.0)
    forward: tuple[float, float, float] = (0.0, 0.0, -1.0)    # unit view direction
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)          # need not be orthogonal to forward
    fov_y: float = 60.0                                       # vertical field of view, degrees

    def __post_init__(self):
        forward, up = _unit(self.forward, "camera.forward"), _unit(self.up, "camera.up")
        if abs(float(np.dot(forward, up))) > 1.0 - 1e-9:
            raise SceneError("camera.up: parallel to camera.forward, the camera's roll is undefined")
        _set(self, position=_vector(self.position, "camera.position"), forward=forward, up=up,
             fov_y=_in_range(self.fov_y, "camera.fov_y", *FOV_RANGE, " degrees", high_open=True))


@dataclass(frozen=True)
class Scene:
    name: str = "custom"
    description: str = ""
    planet: Planet = field(default_factory=Planet)
    atmosphere: Atmosphere = field(default_factory=Atmosphere)
    sun: Sun = field(default_factory=Sun)
    camera: Camera = field(default_factory=Camera)
    exposure: float = 2.0          # display: 1 - exp(-exposure * I)

    def __post_init__(self):
        """What no single section can check: the sections against each other."""
        for name, cls in (("planet", Planet), ("atmosphere", Atmosphere), ("sun", Sun), ("camera", Camera)):
            if not isinstance(getattr(self, name), cls):
                raise SceneError(f"{name}: expected a {cls.__name__}, got {_quote(getattr(self, name))}")
        for name in ("name", "description"):
            if not isinstance(getattr(self, name), str):
                raise SceneError(f"{name}: expected a string, got {_quote(getattr(self, name))}")
        _set(self, exposure=_in_range(self.exposure, "exposure", *EXPOSURE_RANGE))
        ri, ro, h0 = self.planet.radius, self.atmosphere.radius, self.atmosphere.scale_height
        if ro <= ri * (1.0 + MIN_THICKNESS):
            raise SceneError(f"atmosphere.radius ({ro!r}) must exceed planet.radius ({ri!r}) by at least "
                             f"{MIN_THICKNESS:g} of it, so that float32 resolves altitude")
        if h0 * (ro - ri) < MIN_SCALE_HEIGHT * ri:
            raise SceneError(f"atmosphere.scale_height: H0 (Ro - Ri) must be at least {MIN_SCALE_HEIGHT:g} "
                             f"planet.radius, so that float32 resolves the density; got H0 = {h0!r}")
        distance = _length(self.camera.position)
        if distance < ri * (1.0 - 1e-9):
            where = "at the planet's centre" if distance == 0.0 else "inside the planet"
            raise SceneError(f"camera.position: the camera is {where} (|position| = {distance:g}, "
                             f"must be at least planet.radius = {ri:g})")
        if distance > MAX_CAMERA_DISTANCE * ro:
            raise SceneError(f"camera.position: |position| = {distance:g} is more than {MAX_CAMERA_DISTANCE:g} "
                             f"atmosphere radii away; float32 cannot place the planet there")

    @property
    def thickness(self) -> float:
        """T = Ro - Ri, the unit in which optical depths are measured."""
        return self.atmosphere.radius - self.planet.radius

    @property
    def camera_altitude(self) -> float:
        """Camera altitude as a fraction of T: 0 at sea level, 1 at the top of the atmosphere."""
        return (float(np.linalg.norm(self.camera.position)) - self.planet.radius) / self.thickness

    def with_camera(self, **changes) -> "Scene":
        return dataclasses.replace(self, camera=dataclasses.replace(self.camera, **changes))

    def with_sun(self, direction) -> "Scene":
        return dataclasses.replace(self, sun=Sun(tuple(direction)))

    def with_atmosphere(self, **changes) -> "Scene":
        return dataclasses.replace(self, atmosphere=dataclasses.replace(self.atmosphere, **changes))


def sun_direction(elevation_deg: float, azimuth_deg: float) -> tuple[float, float, float]:
    """World direction towards the sun: elevation above the x-z plane, azimuth about +y,
    0 deg along -z (the presets' default view direction), 90 deg along +x."""
    el, az = math.radians(elevation_deg), math.radians(azimuth_deg)
    return (math.cos(el) * math.sin(az), math.sin(el), -math.cos(el) * math.cos(az))


def validated(scene: Scene, source: str = "scene") -> Scene:
    """The scene, checked again with `source` named in the message. Every Scene, Planet,
    Atmosphere, Sun and Camera checks its fields when it is made (__post_init__), from the
    Python API and from TOML alike, and stores directions normalised."""
    with _named(source):
        return dataclasses.replace(scene)


@contextlib.contextmanager
def _named(source: str):
    """Prefix the SceneErrors raised inside with the file (or other source) they come from."""
    try:
        yield
    except SceneError as exc:
        raise SceneError(f"{source}: {exc}") from None


# --- TOML -------------------------------------------------------------------------------

MAX_SCENE_FILE_BYTES = 64 * 1024       # a scene file holds a few dozen numbers


def _section(cls, table: dict, where: str):
    """A section from its TOML table: unknown keys are refused here, values by cls itself."""
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(table) - known)
    if unknown:
        raise SceneError(f"{where}.{_key(unknown[0])}: unknown key (known: {', '.join(sorted(known))})")
    return cls(**table)


def _sun_table(sun: dict) -> dict:
    """The [sun] table with `elevation` and `azimuth` (degrees) turned into `direction`."""
    if "elevation" not in sun and "azimuth" not in sun:
        return sun
    if "direction" in sun:
        raise SceneError("sun: give either direction or elevation/azimuth, not both")
    elevation = _in_range(sun.pop("elevation", 90.0), "sun.elevation", *ELEVATION_RANGE, " degrees")
    azimuth = _in_range(sun.pop("azimuth", 0.0), "sun.azimuth", *AZIMUTH_RANGE, " degrees")
    return {**sun, "direction": sun_direction(elevation, azimuth)}


def _camera_table(camera: dict) -> dict:
    """The [camera] table with a `look_at` point turned into `forward`."""
    if "look_at" not in camera:
        return camera
    if "forward" in camera:
        raise SceneError("camera: give either forward or look_at, not both")
    target = np.asarray(_vector(camera.pop("look_at"), "camera.look_at"))
    position = np.asarray(_vector(camera.get("position", Camera.position), "camera.position"))
    with np.errstate(over="ignore"):
        forward = target - position
    if not np.isfinite(forward).all():
        raise SceneError("camera.look_at: too far from camera.position, the direction between "
                         "them overflows")
    if not forward.any():
        raise SceneError("camera.look_at: the same point as camera.position, no direction to look in")
    return {**camera, "forward": tuple(forward)}


def scene_from_dict(data: dict, source: str = "scene") -> Scene:
    """Build a validated Scene from parsed TOML; errors name `source` and the field. The sun
    may be given as `direction` or as `elevation` and `azimuth` in degrees (see
    sun_direction); the camera may be given a `look_at` point instead of `forward`."""
    with _named(source):
        data = dict(data)
        top = {"name", "description", "exposure", "planet", "atmosphere", "sun", "camera"}
        unknown = sorted(set(data) - top)
        if unknown:
            raise SceneError(f"{_key(unknown[0])}: unknown key (known: {', '.join(sorted(top))})")
        for key in ("planet", "atmosphere", "sun", "camera"):
            if not isinstance(data.get(key, {}), dict):
                raise SceneError(f"{key}: expected a table [{key}]")
        return Scene(
            name=data.get("name", "custom"), description=data.get("description", ""),
            exposure=data.get("exposure", Scene.exposure),
            planet=_section(Planet, data.get("planet", {}), "planet"),
            atmosphere=_section(Atmosphere, data.get("atmosphere", {}), "atmosphere"),
            sun=_section(Sun, _sun_table(dict(data.get("sun", {}))), "sun"),
            camera=_section(Camera, _camera_table(dict(data.get("camera", {}))), "camera"))


def load_scene(path: str | Path) -> Scene:
    """Load a scene TOML file (at most MAX_SCENE_FILE_BYTES); errors name the file and the field."""
    path = Path(path)
    try:
        with path.open("rb") as file:
            raw = file.read(MAX_SCENE_FILE_BYTES + 1)
    except OSError as exc:
        raise SceneError(f"{path}: cannot read ({exc.strerror})") from None
    if len(raw) > MAX_SCENE_FILE_BYTES:
        raise SceneError(f"{path}: larger than {MAX_SCENE_FILE_BYTES // 1024} KiB, too large for a "
                         f"scene file (a few dozen numbers)")
    return _scene_of_bytes(raw, str(path), path.stem)


@lru_cache(maxsize=256)
def _scene_of_bytes(raw: bytes, where: str, stem: str) -> Scene:
    """The scene a file at `where` holding `raw` describes; the same bytes are parsed once (a
    Scene is frozen)."""
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except (ValueError, RecursionError) as exc:   # TOML or UTF-8 errors, huge ints, deep nesting
        raise SceneError(f"{where}: not valid TOML ({_short(str(exc))})") from None
    data.setdefault("name", stem)
    return scene_from_dict(data, where)


def preset_names() -> list[str]:
    return sorted(p.stem for p in PRESET_DIR.glob("*.toml"))


def preset(name_or_path: str) -> Scene:
    """A preset by name (see `atmos scenes`) or a path to a scene TOML file."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        return load_scene(path)
    candidate = PRESET_DIR / f"{name_or_path}.toml"
    if not candidate.exists():
        raise SceneError(f"unknown scene {name_or_path!r}; presets: {', '.join(preset_names())}")
    return load_scene(candidate)


def scene_to_toml(scene: Scene) -> str:
    """The scene as TOML that load_scene reads back to an equal Scene."""
    def vec(v):
        return "[" + ", ".join(repr(float(x)) for x in v) + "]"
    a, c = scene.atmosphere, scene.camera
    return "\n".join([
        f"name = {json.dumps(scene.name)}",
        f"description = {json.dumps(scene.description)}",
        f"exposure = {scene.exposure!r}",
        "", "[planet]", f"radius = {scene.planet.radius!r}",
        f"terrain = {'true' if scene.planet.terrain else 'false'}",
        "", "[atmosphere]", f"radius = {a.radius!r}", f"scale_height = {a.scale_height!r}",
        f"rayleigh = {a.rayleigh!r}", f"mie = {a.mie!r}", f"mie_g = {a.mie_g!r}",
        f"wavelengths = {vec(a.wavelengths)}", f"sun_intensity = {a.sun_intensity!r}",
        "", "[sun]", f"direction = {vec(scene.sun.direction)}",
        "", "[camera]", f"position = {vec(c.position)}", f"forward = {vec(c.forward)}",
        f"up = {vec(c.up)}", f"fov_y = {c.fov_y!r}", "",
    ])


# The course's methods (the assignments'); framework/methods.py lists every method.
METHODS = COURSE_METHODS
# The closed form's scale() coefficients: O'Neil's (H0 = 0.25, T/Ri = 0.025), or fitted to the
# scene's own H0 and T/Ri (framework/scale_fit.py).
SCALE_FITS = ("oneil", "fitted")


def _is_count(value) -> bool:
    """A whole number of samples or texels: an int, never a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def offered_problem(name: str, release: bool) -> str | None:
    """Why this copy of the course cannot render method `name` (a student `release` has no
    staff-only method: its shaders are left out), in one line naming the field; else None."""
    if name in method_names(release):
        return None
    return (f"method: {name!r} is a staff-only method, not in the student release; choose one of "
            f"{', '.join(method_names(release))}")


@dataclass(frozen=True)
class Method:
    """How the scattering integral is evaluated, and with how much work."""
    name: str = "slow"                        # a name of framework/methods.py
    view_samples: int = 16                    # N, outer samples along the view ray
    light_samples: int = 16                   # M, inner samples (slow integral only)
    table_size: tuple[int, int] = (64, 256)   # LUT texels: altitude x cosine (LUT only)
    scale_fit: str = "oneil"                  # closed form: O'Neil's scale() or one fitted to the scene
    # True: the bonus assignment's own functions where the framework's method has a form of its
    # own (the sky-view table's mapping: bonus C's, not the framework's); the grader renders so.
    bonus_form: bool = False

    def __post_init__(self):
        if self.name not in method_names():
            raise SceneError(f"method: unknown method {self.name!r}; choose one of {', '.join(method_names())}")
        if self.scale_fit not in SCALE_FITS:
            raise SceneError(f"method: unknown scale fit {self.scale_fit!r}; choose one of {', '.join(SCALE_FITS)}")
        for label, value in (("view samples", self.view_samples), ("light samples", self.light_samples)):
            if not (_is_count(value) and 1 <= value <= 4096):
                raise SceneError(f"method: {label} must be an integer in 1..4096, got {value!r}")
        if len(self.table_size) != 2 or not all(_is_count(v) and 2 <= v <= 8192
                                                for v in self.table_size):
            raise SceneError(f"method: table size must be two integers in 2..8192, got {self.table_size!r}")
        if not isinstance(self.bonus_form, bool):
            raise SceneError(f"method: bonus form must be true or false, got {self.bonus_form!r}")

    @property
    def label(self) -> str:
        info = method_info(self.name)
        if info.light_samples:
            return f"{self.name} N={self.view_samples} M={self.light_samples}"
        if info.needs_table:
            form = " (bonus form)" if self.bonus_form and info.bonus else ""
            return f"{self.name} N={self.view_samples} table={self.table_size[0]}x{self.table_size[1]}{form}"
        if info.scale_fit and self.scale_fit != "oneil":
            return f"{self.name} N={self.view_samples} fit={self.scale_fit}"
        return f"{self.name} N={self.view_samples}"
