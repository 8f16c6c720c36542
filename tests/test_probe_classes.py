"""Every kind of case a probe's description names is among its cases under every course seed:
the hand-picked cases move with the seed but stay in their kind (a tangent stays a tangent, an
origin on the sphere stays on it), and the random ones are drawn so that no kind can be missing.
The kinds are told here from the cases' inputs by the geometry, in float64 (the float32 values
the GLSL reads, where a kind is exact)."""
import numpy as np
import pytest

from framework import reference
from framework.scene import preset

SEEDS = (0, 3, 7, 8, 21)          # as the other seed tests: the run draws each set once (conftest.probe_sets)
NOON = preset("noon_horizon")


def f32(a):
    return np.asarray(a, dtype=np.float32).astype(np.float64)


def closest(origin, direction):
    b = np.sum(origin * direction, axis=1)
    return np.linalg.norm(origin - b[:, None] * direction, axis=1)


def ray_sphere_cases(probe):
    origin, radius, direction = probe.inputs[0][:, :3], probe.inputs[0][:, 3], probe.inputs[1][:, :3]
    return origin, direction, radius


def outside(probe):
    o, d, r = ray_sphere_cases(probe)
    meets, ahead = closest(o, d) < r, np.sum(o * d, axis=1) < 0
    t0, t1 = probe.expected.T
    return {"origins outside": bool((np.linalg.norm(o, axis=1) > r).all()),
            "hits": bool((meets & ahead & (t0 > 0)).any()),
            "misses": bool((~meets & (t0 == -1) & (t1 == -1)).any()),
            "spheres behind (both roots negative)": bool((meets & (t1 < 0) & (t0 < t1)).any())}


def inside(probe):
    o, d, r = ray_sphere_cases(probe)
    t0, t1 = probe.expected.T
    return {"origins inside": bool((np.linalg.norm(o, axis=1) < r).all()),
            "its centre": bool((np.linalg.norm(o, axis=1) == 0).any()),
            "one root behind, one ahead": bool(((t0 < 0) & (t1 > 0)).all())}


def tangent_and_surface(probe):
    o, d, r = (f32(a) for a in ray_sphere_cases(probe))
    # Exact in float32: every coordinate of a tangent case and of an origin on the sphere is.
    assert np.array_equal(o, ray_sphere_cases(probe)[0]) and np.array_equal(r, ray_sphere_cases(probe)[2])
    on = np.sum(o * o, axis=1) == r * r
    axis_aligned = np.count_nonzero(d, axis=1) == 1
    tangent = axis_aligned & ~on & (np.abs(closest(o, d) - r) == 0)
    along = np.sum(o * d, axis=1)
    return {"tangent, heading for the tangent point": bool((tangent & (along < 0)).any()),
            "tangent, the point behind": bool((tangent & (along > 0)).any()),
            "on the sphere looking in": bool((on & (along < 0)).any()),
            "on the sphere looking out": bool((on & (along > 0)).any()),
            "on the sphere looking along it": bool((on & (along == 0)).any()),
            "radii near 1, 4, 10 and 6360": sorted({round(float(np.log10(x)), 0) for x in r}) == [0.0, 1.0, 4.0]
            and bool(((r > 3) & (r < 5.1)).any())}


def far_camera(probe):
    o, d, r = ray_sphere_cases(probe)
    distance = np.linalg.norm(o, axis=1) / r
    return {"1e3 to 1e4 radii": bool(((distance >= 1e3) & (distance <= 1e4)).all()),
            "aimed at the sphere": bool((closest(o, d) < r).all())}


def camera_hand_picked(probe):
    pixel, resolution = probe.inputs[0][:, :2], probe.inputs[0][:, 2:]
    fov = probe.inputs[1][:, 3]
    shapes = {"landscape": resolution[:, 0] > resolution[:, 1], "portrait": resolution[:, 0] < resolution[:, 1],
              "square": resolution[:, 0] == resolution[:, 1]}
    kinds = {}
    for shape, mask in shapes.items():
        kinds[f"{shape}: centre"] = bool((mask & np.all(pixel == resolution / 2, axis=1)).any())
        kinds[f"{shape}: corners"] = all(bool((mask & np.all(pixel == corner, axis=1)).any()) for corner in
                                         (np.array([0.5, 0.5]), resolution[mask][0] - 0.5))
    for nominal in (45.0, 60.0, 90.0):
        kinds[f"fov near {nominal:g}"] = bool((np.abs(fov - nominal) <= 5.0).any())
    forward, up = probe.inputs[1][:, :3], probe.inputs[2][:, :3]
    kinds["an up not orthogonal to forward"] = bool((np.abs(np.sum(forward * up, axis=1)) > 0.1).any())
    return kinds


def phase_function(probe):
    cos, g = probe.inputs[0][:, 0], probe.inputs[0][:, 1]
    rayleigh = g == 0
    return {"Rayleigh straight back, ahead and across": all(bool((rayleigh & (cos == c)).any()) for c in (-1, 1, 0)),
            "Mie from -0.99 to -0.5": bool(((g >= -0.99) & (g <= -0.98)).any()) and bool(((g >= -0.55) & (g <= -0.5)).any()),
            "positive g": bool((g > 0).any())}


def phase_near_minus_one(probe):
    cos, g = probe.inputs[0][:, 0], probe.inputs[0][:, 1]
    return {"g within 1e-3 of -1": bool(((1 + g <= 1e-3) & (1 + g > 1e-4)).any()),
            "g within 1e-4 of -1": bool((1 + g <= 1e-4).any()),
            "at the peak (cos = -1)": bool((cos == -1).any()),
            "1e-5 from the peak": bool(((1 + cos > 0) & (1 + cos <= 1.3e-5)).any())}


def density(probe):
    h = probe.inputs[0][:, 0]
    return {"below": bool((h < 0).any()), "the ground": bool((h == 0).any()), "inside": bool(((h > 0) & (h < 1)).any()),
            "the top": bool((h == 1).any()), "above": bool((h > 1).any())}


def scale(probe):
    cos = probe.inputs[0][:, 0]
    return {"straight up": bool((cos == 1).any()), "horizontal": bool((cos == 0).any()),
            "straight down": bool((cos == -1).any()), "fitted range": bool(((cos > 0) & (cos < 1)).any()),
            "beyond it": bool(((cos < 0) & (cos > -1)).any())}


def lambert(probe):
    point, sun = probe.inputs[0][:, :3], probe.inputs[1][:, :3]
    cos = np.sum(point * sun, axis=1)
    return {"suns above the horizon": bool((cos > 0).any()), "suns below it": bool((cos < 0).any()),
            "below in fewer than half": bool((cos < 0).mean() < 0.5)}


def view_ray_kinds(probe, shadowed: bool):
    scene = probe.scene
    eye, t_start, d, t_end, sun = (probe.inputs[0][:, :3], probe.inputs[0][:, 3], probe.inputs[1][:, :3],
                                   probe.inputs[1][:, 3], probe.inputs[2][:, :3])
    altitude = (np.linalg.norm(eye, axis=1) - scene.planet.radius) / scene.thickness
    lit = []
    for e, a, v, b, s in zip(eye, t_start, d, t_end, sun):
        s_in, s_out = reference.shadow_interval(scene.with_sun(s), e + a * v, v, b - a)
        lit.append(1.0 - (s_out - s_in) / (b - a))
    lit = np.array(lit)
    kinds = {"cameras on the ground": bool((altitude < 0.001).any()),
             "in the air": bool(((altitude > 0.005) & (altitude < 1)).any()),
             "in space": bool((altitude > 1).any())}
    if shadowed:
        kinds["every ray partly in the shadow"] = bool(((lit > 0.19) & (lit < 0.81)).all())
    else:
        kinds["every ray in sunlight"] = bool((lit > 1 - 1e-9).all())
    return kinds


def limb(probe):
    scene = probe.scene
    eye, d = probe.inputs[0][:, :3], probe.inputs[1][:, :3]
    c = closest(eye, d)
    return {"cameras in space": bool((np.linalg.norm(eye, axis=1) > scene.atmosphere.radius).all()),
            "grazing the limb through the air": bool(((c > scene.planet.radius) & (c < scene.atmosphere.radius)).all())}


def towards_ground(expected: bool):
    def kinds(probe):
        a, b = probe.inputs[0][:, :3], probe.inputs[1][:, :3]
        u = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
        _, far = reference.ray_sphere(a, u, probe.scene.planet.radius)
        down = (np.sum(a * u, axis=1) < 0) & (far > 0)
        return {("every line goes on into the planet" if expected else "no line goes on into the planet"):
                bool((down == expected).all())}
    return kinds


def shadow_lines(probe):
    length, direction, sun = probe.inputs[0][:, 3], probe.inputs[1][:, :3], probe.inputs[2][:, :3]
    s_in, s_out = probe.expected.T
    shadowed = s_out - s_in
    along_sun = np.abs(np.sum(direction * sun, axis=1)) == 1
    return {"along the sun axis": bool(along_sun.any()),
            "across it": bool((np.sum(direction * sun, axis=1) == 0).any()),
            "wholly in the shadow": bool(((shadowed >= length - 1e-9) & (length > 0)).any()),
            "partly": bool(((shadowed > 0) & (shadowed < length - 1e-9)).any()),
            "wholly lit": bool(((shadowed <= 0) & (length > 0)).any()),
            "length 0": bool((length == 0).any()),
            "most meet the shadow": bool((shadowed > 0).mean() > 0.5)}


def skyview_horizon(probe):
    d, up, horizon, towards_sun = (probe.inputs[0][:, :3], probe.inputs[1][:, :3], probe.inputs[1][:, 3],
                                   probe.inputs[2][:, :3])
    theta = np.arccos(np.clip(np.sum(d * up, axis=1), -1, 1))
    offset = theta - horizon
    across = np.cross(up, towards_sun)
    phi = np.arctan2(np.sum(d * across, axis=1), np.sum(d * towards_sun, axis=1))
    kinds = {f"{side} the horizon by 1e-4 to 0.1 rad": bool(((sign * offset > 5e-5) & (sign * offset < 0.15)).any())
             for side, sign in (("above", -1), ("below", 1))}
    kinds["near the zenith"] = bool((theta < 0.03).any())
    kinds["near the nadir"] = bool((theta > np.pi - 0.03).any())
    for name, angle in (("towards the sun", 0.0), ("away from it", np.pi), ("across, one side", np.pi / 2),
                        ("across, the other", -np.pi / 2)):
        kinds[name] = bool((np.abs(np.angle(np.exp(1j * (phi - angle)))) < 1e-3).any())
    return kinds


def beyond_the_terminator(probe):
    scene = probe.scene
    eye, t_start, d, t_end, sun = (probe.inputs[0][:, :3], probe.inputs[0][:, 3], probe.inputs[1][:, :3],
                                   probe.inputs[1][:, 3], probe.inputs[2][:, :3])
    r = np.linalg.norm(eye, axis=1)
    lit = [np.subtract(*reference.shadow_interval(scene.with_sun(s), e, v, t)[::-1]) <= 0
           for e, v, t, s in zip(eye, d, t_end, sun)]
    nodes = (np.arange(64) + 0.5) / 64
    points = eye[:, None, :] + (t_end[:, None] * nodes)[..., None] * d[:, None, :]
    behind = np.mean(np.sum(points * sun[:, None, :], axis=2) < 0, axis=1)
    return {"cameras in the air": bool(((r > scene.planet.radius) & (r < scene.atmosphere.radius)
                                        & (t_start == 0)).all()),
            "in sunlight all along": all(lit), "half of each behind the terminator": bool((behind >= 0.5).all())}


def level_segments(probe):
    scene = probe.scene
    eye, length, d, sun = probe.inputs[0][:, :3], probe.inputs[1][:, 3], probe.inputs[1][:, :3], probe.inputs[2][:, :3]
    up = eye / np.linalg.norm(eye, axis=1, keepdims=True)
    altitude = (np.linalg.norm(eye, axis=1) - scene.planet.radius) / scene.thickness
    elevation = np.degrees(np.arcsin(np.sum(sun * up, axis=1)))
    lit = [np.subtract(*reference.shadow_interval(scene.with_sun(s), e, v, t)[::-1]) <= 0
           for e, v, t, s in zip(eye, d, length, sun)]
    return {"level": bool((np.abs(np.sum(d * up, axis=1)) < 1e-9).all()),
            "short (2% to 10% of T)": bool(((length >= 0.02 * scene.thickness) & (length <= 0.1 * scene.thickness)).all()),
            "just above the ground": bool(((altitude >= 0.02) & (altitude <= 0.1)).all()),
            "under a low sun": bool(((elevation >= 2) & (elevation <= 10)).all()),
            "in sunlight all along": all(lit)}


def towards_and_away(probe):
    d, sun = probe.inputs[1][:, :3], probe.inputs[2][:, :3]
    along = np.sum(d * sun, axis=1)
    return {"towards the sun": bool((along > 0.99).any()), "away from it": bool((along < -0.99).any()),
            "all within a few degrees": bool((np.abs(along) > 0.99).all())}


def chapman_downwards(probe):
    scene = probe.scene
    p, u = probe.inputs[0][:, :3], probe.inputs[1][:, :3]
    r = np.linalg.norm(p, axis=1)
    mu = np.sum(p * u, axis=1) / r
    c = closest(p, u)
    return {"horizontal": bool((np.abs(mu) < 1e-12).any()), "below the horizon": bool((mu < -1e-6).any()),
            "missing the planet": bool((c >= scene.planet.radius * (1 - 1e-12)).all()),
            "within 1% of T above the ground": bool(((mu < 0) & (c - scene.planet.radius < 0.01 * scene.thickness)).any())}


def chapman_upwards(probe):
    p, u = probe.inputs[0][:, :3], probe.inputs[1][:, :3]
    vertical = probe.inputs[1][:, 3] > 0.5
    mu = np.sum(p * u, axis=1) / np.linalg.norm(p, axis=1)
    return {"straight up (three in ten)": bool(abs(vertical.mean() - 0.3) < 0.02),
            "above the horizon": bool((mu >= -1e-12).all()), "between": bool(((mu > 0.01) & (mu < 0.99)).any())}


def lut_paths(probe):
    p, u = probe.inputs[0][:, :3], probe.inputs[1][:, :3]
    r = np.linalg.norm(p, axis=1)
    h, mu = (r - NOON.planet.radius) / NOON.thickness, np.sum(p * u, axis=1) / r
    near_the_top = (h >= 0.9) & (h <= 0.95) & (mu >= 0.015) & (mu <= 0.06)
    return {"in the air": bool((h > 0).all()), "two level paths near the table's top, last": bool(near_the_top[-2:].all())}


def shadow_random(probe):
    s_in, s_out = probe.expected.T
    return {"three in four cross the shadow": bool(abs((s_out > s_in).mean() - 0.75) < 0.01)}


KINDS = {
    "in_scattering_slow_towards_and_away_from_the_sun": towards_and_away,
    "optical_depth_chapman_downwards": chapman_downwards,
    "optical_depth_chapman_upwards": chapman_upwards,
    "shadow_interval_random": shadow_random,
    "optical_depth_lut_paths": lut_paths,
    "in_scattering_slow_more_light_than_view_samples": level_segments,
    "in_scattering_slow_split_more_light_than_view_samples": level_segments,
    "in_scattering_slow_more_view_than_light_samples": lambda p: view_ray_kinds(p, False),
    "ray_sphere_outside": outside,
    "ray_sphere_inside": inside,
    "ray_sphere_tangent_and_surface": tangent_and_surface,
    "ray_sphere_far_camera": far_camera,
    "camera_ray_hand_picked": camera_hand_picked,
    "phase_function": phase_function,
    "phase_near_g_minus_one": phase_near_minus_one,
    "density_profile": density,
    "scale_function": scale,
    "surface_radiance_lambert": lambert,
    "in_scattering_slow_sunlit": lambda p: view_ray_kinds(p, False),
    "in_scattering_slow_shadowed": lambda p: view_ray_kinds(p, True),
    "in_scattering_lut_shadowed": lambda p: view_ray_kinds(p, True),
    "in_scattering_closed_form_twilight": lambda p: view_ray_kinds(p, True),
    "in_scattering_chapman_thick_atmosphere": lambda p: view_ray_kinds(p, True),
    "in_scattering_slow_limb": limb,
    "in_scattering_slow_beyond_the_terminator": beyond_the_terminator,
    "in_scattering_lut_limb": limb,
    "optical_depth_between_lut_upwards": towards_ground(False),
    "optical_depth_between_lut_towards_ground": towards_ground(True),
    "optical_depth_between_closed_form_towards_ground": towards_ground(True),
    "shadow_interval_special_lines": shadow_lines,
    "skyview_coordinates_horizon_and_sun_plane": skyview_horizon,
}


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", sorted(KINDS))
def test_every_kind_a_probe_names_is_drawn_under_every_seed(name, seed, probe_sets):
    kinds = KINDS[name](probe_sets(name, seed))
    assert kinds and all(kinds.values()), {kind: present for kind, present in kinds.items() if not present}


def test_the_kinds_are_told_apart_by_hand_made_cases():
    """The checks above can fail: on hand-made cases without a kind they name, they say so."""
    from framework.grading.probes.ray_sphere import ray_sphere_probe
    origin = np.array([[0.0, 0.0, 5.0], [0.0, 3.0, 5.0]])
    direction = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, -1.0]])
    kinds = outside(ray_sphere_probe(origin, direction, np.array([1.0, 1.0])))
    assert kinds["hits"] and kinds["misses"] and not kinds["spheres behind (both roots negative)"]
    kinds = outside(ray_sphere_probe(origin, -direction, np.array([1.0, 1.0])))
    assert kinds["spheres behind (both roots negative)"] and not kinds["hits"]


def view_ray_probes():
    """The probes whose cases are view rays (eye and t_start, dir and t_end, as cases.view_rays
    draws them for the in-scattering functions)."""
    from framework.grading.probes import PROBES
    return sorted(name for name in PROBES if "in_scattering" in name)


@pytest.mark.parametrize("seed", (0, 7))
@pytest.mark.parametrize("name", view_ray_probes())
def test_no_view_ray_runs_within_float32_rounding_of_a_tangent(name, seed, probe_sets):
    """Every ray's line, ahead of its eye, passes the planet's surface by at least
    cases.TANGENT_MARGIN (less 10%) in the float32 values the GLSL reads: no drawn ray is one that
    float32 and float64 see on different sides of the ground (seeds 0 and 7, the sets the
    suite draws anyway)."""
    from framework.grading.probes.cases import TANGENT_MARGIN
    probe = probe_sets(name, seed)
    assert "in0.w, in1.w" in probe.body, f"{name}'s cases are not view rays"
    eye, direction = f32(probe.inputs[0][:, :3]), f32(probe.inputs[1][:, :3])
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    ahead = np.sum(eye * direction, axis=1) < 0
    gap = np.abs(closest(eye, direction) - probe.scene.planet.radius) / probe.scene.thickness
    assert np.all(gap[ahead] > 0.9 * TANGENT_MARGIN), (name, gap[ahead].min())
