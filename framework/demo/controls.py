"""What the demo shows, and how each control changes it: pure functions on a frozen state.

Nothing here touches OpenGL or the window, so every control is tested without one. The window
turns input into commands (framework/demo/input.py) and hands them to `apply`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..image import DEFAULT_TONE_MAP, TONE_MAPS
from ..methods import names as method_names
from ..scene import Atmosphere, Method, Scene, preset, preset_names, sun_direction
from .choice import DEFAULT_MAX_ERROR, next_max_error
from . import rig as rigs

VIEWS = ("single", "split", "difference")
MAX_SAMPLES = 512              # per ray; more stalls a lecture laptop for seconds per frame
EXPOSURE_STEP = 2.0 ** 0.25    # a quarter of a photographic stop per key press
EXPOSURE_RANGE = (1.0 / 64.0, 256.0)


@dataclass(frozen=True)
class DemoState:
    preset: str                 # the preset the view started from (P cycles, R returns to it)
    scene: Scene                # planet, atmosphere, sun, exposure and field of view; the
                                # camera's position and direction come from `rig`
    rig: rigs.Rig
    left: Method                # the method of the main view (the left half when split)
    right: Method               # the method of the right half and the difference's reference
    right_solutions: bool       # the right half runs the reference solutions, not --source
    view: str = "single"        # single | split | difference
    active: str = "left"        # which side the method and sample keys change
    mie_on: float = Atmosphere.mie   # Km restored when Mie scattering is switched back on
    max_error: float = DEFAULT_MAX_ERROR   # target mean relative error of the automatic choice
    auto: bool = False          # the methods are the automatic choice for max_error
    tone_map: str = DEFAULT_TONE_MAP
    hud: bool = True            # the heads-up display is drawn into the picture
    key_help: bool = False      # the key help is drawn over the picture
    antialias: bool = True      # a still single view's planet silhouette is supersampled
    land_texture: bool = True   # the ground's detail near the camera (the graded model has none)
    methods: tuple[str, ...] = ()   # what the method key cycles through (empty: every method)

    @property
    def altitude(self) -> float:
        """World units above sea level."""
        return self.rig.altitude

    @property
    def altitude_fraction(self) -> float:
        """Altitude in units of the atmosphere's thickness T (1 at the top of the atmosphere)."""
        return self.rig.altitude / self.scene.thickness

    def current_scene(self) -> Scene:
        """The scene the window shows: the rig's camera placed into it (validated)."""
        position, forward, up = rigs.camera_vectors(self.rig, self.scene.planet.radius)
        return self.scene.with_camera(position=position, forward=forward, up=up)

    def sun_angles(self) -> tuple[float, float]:
        """The sun's elevation and azimuth in degrees, seen from the point under the camera
        (azimuth 0 along the local frame's -z, 90 along +x, as in scene.sun_direction)."""
        x, y, z = rigs.to_local(self.rig, self.scene.sun.direction)
        elevation = math.degrees(math.asin(max(-1.0, min(1.0, float(y)))))
        azimuth = math.degrees(math.atan2(float(x), float(-z))) % 360.0
        return elevation, azimuth

    def method_of(self, side: str) -> Method:
        return self.left if side == "left" else self.right


def initial_state(scene_name: str, method: Method, source_is_solutions: bool,
                  right: Method | None = None) -> DemoState:
    """The state for a preset (or scene file). With a student's source, the right half compares
    the same method against the solutions; otherwise it shows `right`, by default another
    course method of the same speed class (the same N; the slow integral's partner is the LUT)."""
    scene = preset(scene_name)
    if not source_is_solutions:
        right = method
    elif right is None:
        right = Method("closed" if method.name != "closed" else "lut", method.view_samples,
                       method.light_samples, method.table_size)
    mie_on = scene.atmosphere.mie if scene.atmosphere.mie > 0.0 else Atmosphere.mie
    return DemoState(preset=scene_name, scene=scene,
                     rig=rigs.rig_from_camera(scene.camera, scene.planet.radius),
                     left=method, right=right, right_solutions=not source_is_solutions,
                     mie_on=mie_on)


# --- the controls -----------------------------------------------------------------------

def climb(state: DemoState, notches: float) -> DemoState:
    s = state.scene
    return replace(state, rig=rigs.climb(state.rig, notches, s.thickness, s.planet.radius))


def _degrees_per_pixel(state: DemoState, height_px: int) -> float:
    return state.scene.camera.fov_y / max(height_px, 1)


def look(state: DemoState, dx_px: float, dy_px: float, height_px: int) -> DemoState:
    """Drag the view: what is under the cursor follows it (dragging right turns left)."""
    k = _degrees_per_pixel(state, height_px)
    return replace(state, rig=rigs.look(state.rig, -dx_px * k, dy_px * k))


def orbit(state: DemoState, dx_px: float, dy_px: float, height_px: int) -> DemoState:
    """Drag the planet: looking down, the ground under the cursor roughly follows it. The arc
    per pixel grows with the altitude, so the planet turns as fast from sea level as from space."""
    s = state.scene
    reach = max(state.rig.altitude, rigs.ALTITUDE_OFFSET * s.thickness)
    k = math.radians(_degrees_per_pixel(state, height_px)) * reach / s.planet.radius
    return replace(state, rig=rigs.orbit(state.rig, -dx_px * k, dy_px * k))


def move_sun(state: DemoState, elevation_change: float, azimuth_change: float) -> DemoState:
    """Raise (or lower) the sun and turn it about the local vertical, in degrees."""
    elevation, azimuth = state.sun_angles()
    elevation = min(max(elevation + elevation_change, -90.0), 90.0)
    azimuth = (azimuth + azimuth_change) % 360.0
    direction = rigs.to_world(state.rig, sun_direction(elevation, azimuth))
    return replace(state, scene=state.scene.with_sun(direction))


def scale_exposure(state: DemoState, steps: int) -> DemoState:
    low, high = EXPOSURE_RANGE
    exposure = min(max(state.scene.exposure * EXPOSURE_STEP ** steps, low), high)
    return replace(state, scene=replace(state.scene, exposure=exposure))


def _set_active(state: DemoState, method: Method) -> DemoState:
    side = state.active if state.view != "single" else "left"
    return replace(state, **{side: method})


def _active_method(state: DemoState) -> Method:
    return state.method_of(state.active if state.view != "single" else "left")


def set_method(state: DemoState, name: str) -> DemoState:
    return replace(_set_active(state, replace(_active_method(state), name=name)), auto=False)


def cycle_method(state: DemoState, step: int = 1) -> DemoState:
    """The next method of the state's methods (by default the registry, framework/methods.py)."""
    names = state.methods or method_names()
    current = _active_method(state).name
    index = names.index(current) if current in names else -1
    return set_method(state, names[(index + step) % len(names)])


def _scaled(samples: int, factor: float) -> int:
    return int(min(max(round(samples * factor), 1), MAX_SAMPLES))


def scale_samples(state: DemoState, view_factor: float = 1.0, light_factor: float = 1.0) -> DemoState:
    """Multiply N (view samples) and M (light samples) of the active side, within 1..MAX_SAMPLES."""
    m = _active_method(state)
    return replace(_set_active(state, replace(m, view_samples=_scaled(m.view_samples, view_factor),
                                              light_samples=_scaled(m.light_samples, light_factor))),
                   auto=False)


def step_max_error(state: DemoState, step: int) -> DemoState:
    """The automatic choice's target error a step up or down; the window chooses again."""
    return replace(state, max_error=next_max_error(state.max_error, step), auto=True)


def look_at_planet(state: DemoState) -> DemoState:
    """Turn the camera to the planet's centre (straight down the local vertical)."""
    return replace(state, rig=rigs.look(state.rig, 0.0, -rigs.MAX_PITCH - state.rig.pitch))


def cycle_tone_map(state: DemoState) -> DemoState:
    return replace(state, tone_map=TONE_MAPS[(TONE_MAPS.index(state.tone_map) + 1) % len(TONE_MAPS)])


def toggle_mie(state: DemoState) -> DemoState:
    """Mie scattering off (Km = 0: the shader is specialised without it) or back on."""
    mie = state.scene.atmosphere.mie
    if mie > 0.0:
        return replace(state, scene=state.scene.with_atmosphere(mie=0.0), mie_on=mie)
    return replace(state, scene=state.scene.with_atmosphere(mie=state.mie_on))


def toggle_terrain(state: DemoState) -> DemoState:
    planet = state.scene.planet
    return replace(state, scene=replace(state.scene, planet=replace(planet, terrain=not planet.terrain)))


def load_preset(state: DemoState, name: str) -> DemoState:
    """Another preset's planet, atmosphere, sun and camera; methods and view are kept."""
    scene = preset(name)
    mie_on = scene.atmosphere.mie if scene.atmosphere.mie > 0.0 else Atmosphere.mie
    return replace(state, preset=name, scene=scene, mie_on=mie_on,
                   rig=rigs.rig_from_camera(scene.camera, scene.planet.radius))


def cycle_preset(state: DemoState, step: int = 1) -> DemoState:
    names = preset_names()
    index = names.index(state.preset) if state.preset in names else -1 if step > 0 else 0
    return load_preset(state, names[(index + step) % len(names)])


def cycle_view(state: DemoState) -> DemoState:
    return replace(state, view=VIEWS[(VIEWS.index(state.view) + 1) % len(VIEWS)])


def toggle_active(state: DemoState) -> DemoState:
    return replace(state, active="right" if state.active == "left" else "left")


def toggle_compare(state: DemoState) -> DemoState:
    return replace(state, right_solutions=not state.right_solutions)


# Commands that change the state: name -> function(state, *arguments, height_px=...).
_COMMANDS = {
    "climb": lambda s, notches, h: climb(s, notches),
    "look": lambda s, dx, dy, h: look(s, dx, dy, h),
    "orbit": lambda s, dx, dy, h: orbit(s, dx, dy, h),
    "sun": lambda s, de, da, h: move_sun(s, de, da),
    "exposure": lambda s, steps, h: scale_exposure(s, steps),
    "method": lambda s, name, h: set_method(s, name),
    "next_method": lambda s, h: cycle_method(s, 1),
    "samples": lambda s, vf, lf, h: scale_samples(s, vf, lf),
    "mie": lambda s, h: toggle_mie(s),
    "terrain": lambda s, h: toggle_terrain(s),
    "preset": lambda s, step, h: cycle_preset(s, step),
    "reset": lambda s, h: load_preset(s, s.preset),
    "view": lambda s, h: cycle_view(s),
    "side": lambda s, h: toggle_active(s),
    "compare": lambda s, h: toggle_compare(s),
    "max_error": lambda s, step, h: step_max_error(s, step),
    "auto": lambda s, h: replace(s, auto=True),
    "look_at_planet": lambda s, h: look_at_planet(s),
    "tone_map": lambda s, h: cycle_tone_map(s),
    "hud": lambda s, h: replace(s, hud=not s.hud),
    "help": lambda s, h: replace(s, key_help=not s.key_help),
    "antialias": lambda s, h: replace(s, antialias=not s.antialias),
    "land_texture": lambda s, h: replace(s, land_texture=not s.land_texture),
}


def is_state_command(name: str) -> bool:
    return name in _COMMANDS


def apply(state: DemoState, command: tuple, height_px: int) -> DemoState:
    """The state after one command, e.g. ("climb", 2.0) or ("look", dx, dy)."""
    name, *arguments = command
    return _COMMANDS[name](state, *arguments, height_px)


def describe(state: DemoState) -> str:
    """One line for the window title: scene, methods, altitude, sun."""
    label = Method.label.fget
    elevation, azimuth = state.sun_angles()
    parts = [state.scene.name]
    if state.view == "single":
        parts.append(label(state.left))
    else:
        mark = {"left": "*", "right": ""} if state.active == "left" else {"left": "", "right": "*"}
        right = label(state.right) + (" (solutions)" if state.right_solutions else "")
        joiner = " | " if state.view == "split" else " vs "
        parts.append(f"{state.view}: {mark['left']}{label(state.left)}{joiner}{mark['right']}{right}")
    parts.append(f"alt {state.altitude:.4g} ({state.altitude_fraction:.3g} T)")
    parts.append(f"sun {elevation:.1f}/{azimuth:.0f} deg")
    parts.append(f"exp {state.scene.exposure:.3g}")
    flags = [name for name, on in (("mie", state.scene.atmosphere.mie > 0.0),
                                   ("terrain", state.scene.planet.terrain),
                                   ("texture", state.scene.planet.terrain and state.land_texture)) if on]
    parts.append("+".join(flags) if flags else "rayleigh only")
    return "  ".join(parts)
