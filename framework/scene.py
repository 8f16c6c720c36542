"""Scene description: planet, atmosphere, sun and camera, loaded from TOML presets.

Units (see README, "The model"): lengths are world units (the planet radius is 10 in the
course's scenes, 6360 in the real-Earth preset, which is in km). The scale height is a
fraction of the atmosphere's thickness T = Ro - Ri, as in O'Neil's H0 = 0.25. Angles in scene
files are degrees. Directions are normalised on load; a zero-length one is rejected.
"""
from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .methods import COURSE_METHODS, method_info, names as method_names

PRESET_DIR = Path(__file__).parent / "scenes"


class SceneError(ValueError):
    """An impossible or malformed scene; the message names the file and the field."""


@dataclass(frozen=True)
class Planet:
    radius: float = 10.0          # Ri, world units
    terrain: bool = True          # shade the surface (albedo, Lambert); False: a black ground


@dataclass(frozen=True)
class Atmosphere:
    radius: float = 10.25                         # Ro, world units
    scale_height: float = 0.25                    # H0, fraction of T = Ro - Ri
    rayleigh: float = 0.0025                      # Kr; K_R(lambda) = Kr / lambda^4
    mie: float = 0.0010                           # Km, wavelength independent
    mie_g: float = -0.99                          # O'Neil's sign convention (see README)
    wavelengths: tuple[float, float, float] = (0.650, 0.570, 0.475)   # red, green, blue, um
    sun_intensity: float = 20.0                   # ESun


@dataclass(frozen=True)
class Sun:
    direction: tuple[float, float, float] = (0.0, 1.0, 0.0)   # unit vector towards the sun


@dataclass(frozen=True)
class Camera:
    position: tuple[float, float, float] = (0.0, 10.001, 0.0)
    forward: tuple[float, float, float] = (0.0, 0.0, -1.0)    # unit view direction
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)          # need not be orthogonal to forward
    fov_y: float = 60.0                                       # vertical field of view, degrees


@dataclass(frozen=True)
class Scene:
    name: str = "custom"
    description: str = ""
    planet: Planet = field(default_factory=Planet)
    atmosphere: Atmosphere = field(default_factory=Atmosphere)
    sun: Sun = field(default_factory=Sun)
    camera: Camera = field(default_factory=Camera)
    exposure: float = 2.0          # display: 1 - exp(-exposure * I)

    @property
    def thickness(self) -> float:
        """T = Ro - Ri, the unit in which optical depths are measured."""
        return self.atmosphere.radius - self.planet.radius

    @property
    def camera_altitude(self) -> float:
        """Camera altitude as a fraction of T: 0 at sea level, 1 at the top of the atmosphere."""
        return (float(np.linalg.norm(self.camera.position)) - self.planet.radius) / self.thickness

    def with_camera(self, **changes) -> "Scene":
        return validated(dataclasses.replace(self, camera=dataclasses.replace(self.camera, **changes)))

    def with_sun(self, direction) -> "Scene":
        return validated(dataclasses.replace(self, sun=Sun(tuple(direction))))

    def with_atmosphere(self, **changes) -> "Scene":
        return validated(dataclasses.replace(
            self, atmosphere=dataclasses.replace(self.atmosphere, **changes)))


def sun_direction(elevation_deg: float, azimuth_deg: float) -> tuple[float, float, float]:
    """World direction towards the sun: elevation above the x-z plane, azimuth about +y,
    0 deg along -z (the presets' default view direction), 90 deg along +x."""
    el, az = math.radians(elevation_deg), math.radians(azimuth_deg)
    return (math.cos(el) * math.sin(az), math.sin(el), -math.cos(el) * math.cos(az))


# --- validation -------------------------------------------------------------------------

def _unit(value, where: str) -> tuple[float, float, float]:
    v = np.asarray(value, dtype=np.float64)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise SceneError(f"{where}: expected three finite numbers, got {value!r}")
    n = float(np.linalg.norm(v))
    if n < 1e-12:
        raise SceneError(f"{where}: zero-length direction")
    if abs(n - 1.0) > 1e-12:     # already-unit vectors are kept bit for bit (TOML round trip)
        v = v / n
    return tuple(float(x) for x in v)


def _positive(value: float, where: str) -> None:
    if not (math.isfinite(value) and value > 0):
        raise SceneError(f"{where}: must be a positive number, got {value!r}")


def validated(scene: Scene, source: str = "scene") -> Scene:
    """Return the scene with unit directions, or raise SceneError naming the field."""
    p, a, c = scene.planet, scene.atmosphere, scene.camera
    _positive(p.radius, f"{source}: planet.radius")
    _positive(a.radius, f"{source}: atmosphere.radius")
    if a.radius <= p.radius:
        raise SceneError(f"{source}: atmosphere.radius ({a.radius}) must exceed planet.radius ({p.radius})")
    _positive(a.scale_height, f"{source}: atmosphere.scale_height")
    _positive(a.sun_intensity, f"{source}: atmosphere.sun_intensity")
    for name in ("rayleigh", "mie"):
        value = getattr(a, name)
        if not (math.isfinite(value) and value >= 0):
            raise SceneError(f"{source}: atmosphere.{name}: must be >= 0, got {value!r}")
    if not (-1.0 < a.mie_g < 1.0):
        raise SceneError(f"{source}: atmosphere.mie_g: must lie strictly inside (-1, 1), got {a.mie_g!r}")
    if len(a.wavelengths) != 3 or not all(math.isfinite(w) and w > 0 for w in a.wavelengths):
        raise SceneError(f"{source}: atmosphere.wavelengths: expected three positive numbers (um)")
    if not (0.0 < c.fov_y < 180.0):
        raise SceneError(f"{source}: camera.fov_y: must lie in (0, 180) degrees, got {c.fov_y!r}")
    _positive(scene.exposure, f"{source}: exposure")
    position = np.asarray(c.position, dtype=np.float64)
    if position.shape != (3,) or not np.all(np.isfinite(position)):
        raise SceneError(f"{source}: camera.position: expected three finite numbers")
    if np.linalg.norm(position) < p.radius * (1.0 - 1e-9):
        raise SceneError(f"{source}: camera.position: the camera is inside the planet "
                         f"(|position| = {np.linalg.norm(position):g} < planet.radius = {p.radius:g})")
    forward = _unit(c.forward, f"{source}: camera.forward")
    up = _unit(c.up, f"{source}: camera.up")
    if abs(float(np.dot(forward, up))) > 1.0 - 1e-9:
        raise SceneError(f"{source}: camera.up: parallel to camera.forward, the camera's roll is undefined")
    camera = dataclasses.replace(c, position=tuple(float(x) for x in position), forward=forward, up=up)
    sun = Sun(_unit(scene.sun.direction, f"{source}: sun.direction"))
    return dataclasses.replace(scene, camera=camera, sun=sun)


# --- TOML -------------------------------------------------------------------------------

def _section(cls, table: dict, where: str):
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(table) - known)
    if unknown:
        raise SceneError(f"{where}.{unknown[0]}: unknown key (known: {', '.join(sorted(known))})")
    values = {}
    for f in dataclasses.fields(cls):
        if f.name not in table:
            continue
        value = table[f.name]
        default = f.default
        if isinstance(default, bool):
            if not isinstance(value, bool):
                raise SceneError(f"{where}.{f.name}: expected true or false, got {value!r}")
        elif isinstance(default, float):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise SceneError(f"{where}.{f.name}: expected a number, got {value!r}")
            value = float(value)
        elif isinstance(default, tuple):
            if not isinstance(value, list) or not all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) for x in value):
                raise SceneError(f"{where}.{f.name}: expected a list of numbers, got {value!r}")
            value = tuple(float(x) for x in value)
        values[f.name] = value
    return cls(**values)


def scene_from_dict(data: dict, source: str = "scene") -> Scene:
    """Build a validated Scene from parsed TOML. The sun may be given as `direction` or as
    `elevation` and `azimuth` in degrees (see sun_direction); the camera may be given a
    `look_at` point instead of `forward`."""
    data = dict(data)
    top = {"name", "description", "exposure", "planet", "atmosphere", "sun", "camera"}
    unknown = sorted(set(data) - top)
    if unknown:
        raise SceneError(f"{source}: {unknown[0]}: unknown key (known: {', '.join(sorted(top))})")
    for key in ("planet", "atmosphere", "sun", "camera"):
        if not isinstance(data.get(key, {}), dict):
            raise SceneError(f"{source}: {key}: expected a table [{key}]")
    sun = dict(data.get("sun", {}))
    if "elevation" in sun or "azimuth" in sun:
        if "direction" in sun:
            raise SceneError(f"{source}: sun: give either direction or elevation/azimuth, not both")
        try:
            sun["direction"] = list(sun_direction(float(sun.pop("elevation", 90.0)),
                                                  float(sun.pop("azimuth", 0.0))))
        except (TypeError, ValueError):
            raise SceneError(f"{source}: sun.elevation/azimuth: expected numbers (degrees)") from None
    camera = dict(data.get("camera", {}))
    if "look_at" in camera:
        if "forward" in camera:
            raise SceneError(f"{source}: camera: give either forward or look_at, not both")
        target = camera.pop("look_at")
        try:
            camera["forward"] = list(np.asarray(target, float) - np.asarray(camera.get(
                "position", Camera.position), float))
        except (TypeError, ValueError):
            raise SceneError(f"{source}: camera.look_at: expected three numbers") from None
    name = data.get("name", "custom")
    description = data.get("description", "")
    exposure = data.get("exposure", 2.0)
    if not isinstance(name, str) or not isinstance(description, str):
        raise SceneError(f"{source}: name and description must be strings")
    if isinstance(exposure, bool) or not isinstance(exposure, (int, float)):
        raise SceneError(f"{source}: exposure: expected a number, got {exposure!r}")
    scene = Scene(
        name=name, description=description, exposure=float(exposure),
        planet=_section(Planet, data.get("planet", {}), f"{source}: planet"),
        atmosphere=_section(Atmosphere, data.get("atmosphere", {}), f"{source}: atmosphere"),
        sun=_section(Sun, sun, f"{source}: sun"),
        camera=_section(Camera, camera, f"{source}: camera"),
    )
    return validated(scene, source)


def load_scene(path: str | Path) -> Scene:
    """Load a scene TOML file; errors name the file and the field."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise SceneError(f"{path}: cannot read ({exc.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise SceneError(f"{path}: not valid TOML ({exc})") from None
    data.setdefault("name", path.stem)
    return scene_from_dict(data, str(path))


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


@dataclass(frozen=True)
class Method:
    """How the scattering integral is evaluated, and with how much work."""
    name: str = "slow"                        # a name of framework/methods.py
    view_samples: int = 16                    # N, outer samples along the view ray
    light_samples: int = 16                   # M, inner samples (slow integral only)
    table_size: tuple[int, int] = (64, 256)   # LUT texels: altitude x cosine (LUT only)
    scale_fit: str = "oneil"                  # closed form: O'Neil's scale() or one fitted to the scene

    def __post_init__(self):
        if self.name not in method_names():
            raise SceneError(f"method: unknown method {self.name!r}; choose one of {', '.join(method_names())}")
        if self.scale_fit not in SCALE_FITS:
            raise SceneError(f"method: unknown scale fit {self.scale_fit!r}; choose one of {', '.join(SCALE_FITS)}")
        for label, value in (("view samples", self.view_samples), ("light samples", self.light_samples)):
            if not (isinstance(value, int) and 1 <= value <= 4096):
                raise SceneError(f"method: {label} must be an integer in 1..4096, got {value!r}")
        if len(self.table_size) != 2 or not all(isinstance(v, int) and 2 <= v <= 8192
                                                for v in self.table_size):
            raise SceneError(f"method: table size must be two integers in 2..8192, got {self.table_size!r}")

    @property
    def label(self) -> str:
        info = method_info(self.name)
        if info.light_samples:
            return f"{self.name} N={self.view_samples} M={self.light_samples}"
        if info.needs_table:
            return f"{self.name} N={self.view_samples} table={self.table_size[0]}x{self.table_size[1]}"
        if info.scale_fit and self.scale_fit != "oneil":
            return f"{self.name} N={self.view_samples} fit={self.scale_fit}"
        return f"{self.name} N={self.view_samples}"
