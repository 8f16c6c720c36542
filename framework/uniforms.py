"""Scene values into a program's uniforms (float32, as GLSL wants them)."""
from __future__ import annotations

import moderngl

from .methods import method_info
from .scene import Method, Scene

ONEIL_SCALE_FIT = (-0.00287, 0.459, 3.83, -6.80, 5.25)   # GPU Gems 2, 16.4.1


def scene_uniforms(scene: Scene, method: Method, width: int, height: int) -> dict[str, object]:
    a, c = scene.atmosphere, scene.camera
    return {
        "u_eye": c.position, "u_forward": c.forward, "u_up": c.up, "u_fov_y": c.fov_y,
        "u_resolution": (float(width), float(height)),
        "u_sun_dir": scene.sun.direction, "u_sun_intensity": a.sun_intensity,
        "u_planet_radius": scene.planet.radius, "u_atmosphere_radius": a.radius,
        "u_scale_height": a.scale_height, "u_wavelength": a.wavelengths,
        "u_rayleigh": a.rayleigh, "u_mie": a.mie, "u_mie_g": a.mie_g,
        "u_scale_fit": scale_fit_coefficients(scene, method),
        "u_view_samples": method.view_samples, "u_light_samples": method.light_samples,
        **sunlight_factors(scene),
    }


def sunlight_factors(scene: Scene) -> dict[str, object]:
    """The constants of ESun (K_R F(theta, 0) + K_M F(theta, g)) in scattered_sunlight.glsl,
    in float64: R = ESun K_R 3/4 per channel, M = ESun K_M 3 (1 - g^2) / (2 (2 + g^2)) (0
    without Mie), and the Mie denominator's (near, slope, side)."""
    a = scene.atmosphere
    rayleigh = tuple(0.75 * a.sun_intensity * a.rayleigh / w ** 4 for w in a.wavelengths)
    g = a.mie_g
    mie = a.sun_intensity * a.mie * 1.5 * (1.0 - g * g) / (2.0 + g * g) if a.mie > 0.0 else 0.0
    denominator = ((1.0 + g) ** 2, -2.0 * g, 1.0) if g <= 0.0 else ((1.0 - g) ** 2, 2.0 * g, -1.0)
    return {"u_sunlight_rayleigh": rayleigh, "u_sunlight_mie": mie, "u_mie_denominator": denominator}


def scale_fit_coefficients(scene: Scene, method: Method) -> tuple[float, ...]:
    """c0..c4 of the closed form's scale(): O'Neil's, or fitted to the scene's H0 and T/Ri
    (asked for, or always for a method of framework/methods.py with fitted_scale)."""
    if method.scale_fit == "fitted" or method_info(method.name).fitted_scale:
        from .scale_fit import fit_for_scene
        return fit_for_scene(scene)
    return ONEIL_SCALE_FIT


def set_uniforms(program: moderngl.Program, values: dict[str, object]) -> None:
    """Set the uniforms the program uses; the compiler drops unused ones, which is fine, and
    shortens an array to the highest element read (u_scale_fit[1] alone keeps two). One lookup a
    name: `name in program` walks the program's members (moderngl's Program has no __contains__),
    a tenth of a millisecond of Python in a sky-view frame."""
    for name, value in values.items():
        uniform = program.get(name, None)
        if uniform is not None:
            if isinstance(value, tuple) and uniform.array_length > 1:
                value = value[:uniform.array_length]
            uniform.value = value
