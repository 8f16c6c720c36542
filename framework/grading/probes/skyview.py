"""Probes of bonus assignment C, the sky-view table (solutions/skyview.glsl): the mapping from a
view direction to the table's texture coordinates and back against its formulas in float64,
on random frames, horizons and table sizes; the lookup on a table of known values
(skyview_known_table.glsl) and the optical-depth table of another atmosphere.

The mapping (skyview.glsl's header): u = sin(phi / 2) for the azimuth phi from the sun's
vertical plane; the zenith angle theta split at the horizon's Z, x = sqrt(1 - theta / Z) in the
upper half (v > 0.5) and x = sqrt((theta - Z) / (pi - Z)) in the lower one, each half on its
own texel centres."""
from __future__ import annotations

import numpy as np

from ... import reference
from ...scene import preset
from .base import ProbeSet, fmt, probe, rows
from .cases import grazes_the_planet, hits_planet, jittered, points_in_air, unit_vectors
from .scattering_lut import other_table_depths, other_table_field, other_table_to_top, with_other_table

SKYVIEW = ["skyview.glsl", "skyview_known_table.glsl"]
TABLE = "SkyViewTable table = SkyViewTable(mat3(in1.xyz, in2.xyz, cross(in1.xyz, in2.xyz)), in1.w, in3.xy);"
COORDINATES_BODY = TABLE + "\nresult.xy = skyview_coordinates(in0.xyz, in0.w > 0.5, table);"
DIRECTION_BODY = TABLE + "\nresult.xyz = skyview_direction(in0.xy, table);"
ROUND_TRIP_BODY = TABLE + "\nresult.xyz = skyview_direction(skyview_coordinates(in0.xyz, in0.w > 0.5, table), table);"
SIZE = (192.0, 108.0)      # the framework's table, for the lookup


def unit_to_texel(x, n):
    return 0.5 / n + x * (1.0 - 1.0 / n)


def texel_to_unit(u, n):
    return (u - 0.5 / n) / (1.0 - 1.0 / n)


def coordinates(theta, phi, horizon, size):
    """(u, v) of zenith angle theta and azimuth phi (any sign) in a table with horizon zenith
    angle `horizon` and `size` (n, 2) texels; theta > horizon is the lower half."""
    theta, phi, horizon = (np.asarray(a, dtype=np.float64) for a in (theta, phi, horizon))
    ground = theta > horizon
    x = np.where(ground, np.sqrt(np.clip((theta - horizon) / (np.pi - horizon), 0, 1)),
                 np.sqrt(np.clip(1.0 - theta / horizon, 0, 1)))
    half_rows = 0.5 * size[:, 1]
    v = np.where(ground, 0.5 - 0.5 * unit_to_texel(x, half_rows), 0.5 + 0.5 * unit_to_texel(x, half_rows))
    return np.stack([unit_to_texel(np.sin(0.5 * np.abs(phi)), size[:, 0]), v], axis=1)


def angles(u, v, horizon, size):
    """(theta, phi in [0, pi]) of texture coordinates (u, v), the inverse of coordinates()."""
    half_rows = 0.5 * size[:, 1]
    phi = 2.0 * np.arcsin(np.clip(texel_to_unit(u, size[:, 0]), 0, 1))
    ground = v < 0.5
    x = np.clip(texel_to_unit(np.where(ground, 1.0 - 2.0 * v, 2.0 * v - 1.0), half_rows), 0, 1)
    theta = np.where(ground, horizon + (np.pi - horizon) * x ** 2, horizon * (1.0 - x ** 2))
    return theta, phi


def direction(up, towards_sun, theta, phi):
    across = np.cross(up, towards_sun)
    return (np.cos(theta)[:, None] * up + np.sin(theta)[:, None]
            * (np.cos(phi)[:, None] * towards_sun + np.sin(phi)[:, None] * across))


def random_tables(rng, n):
    """Frames (a random up, a horizontal direction towards the sun), horizons of cameras
    1e-4 to 3% of the planet's radius above the ground, and sizes of 16-256 x 16-256 texels
    (latitude even)."""
    up = unit_vectors(rng, n)
    towards_sun = np.cross(up, unit_vectors(rng, n))
    towards_sun /= np.linalg.norm(towards_sun, axis=1, keepdims=True)
    horizon = np.pi - np.arcsin(1.0 / (1.0 + rng.uniform(1e-4, 0.03, n)))
    size = np.stack([rng.integers(16, 257, n), 2 * rng.integers(8, 129, n)], axis=1).astype(np.float64)
    return up, towards_sun, horizon, size


def table_text(up, towards_sun, horizon, size) -> str:
    return f"table (up={fmt(up)}, towards the sun={fmt(towards_sun)}, Z={horizon:.7g}, size={size[0]:g}x{size[1]:g})"


def coordinates_probe(up, towards_sun, horizon, size, theta, phi) -> ProbeSet:
    dirs = direction(up, towards_sun, theta, phi)
    ground = theta > horizon
    calls = [f"skyview_coordinates(dir={fmt(d)}, meets_ground={str(g).lower()}, {table_text(*t)})"
             for d, g, *t in zip(dirs, ground, up, towards_sun, horizon, size)]
    # The azimuth measured from frame[2] (across) in place of frame[1]: its cosine is sin(phi).
    from_across = np.arccos(np.clip(np.sin(phi), -1.0, 1.0))
    return ProbeSet(SKYVIEW, COORDINATES_BODY, [rows(dirs, ground), rows(up, horizon), rows(towards_sun), rows(size)],
                    coordinates(theta, phi, horizon, size), calls, scale=coordinates_per_radian(theta, phi, horizon, size),
                    mistake_expected={"azimuth_from_across": coordinates(theta, from_across, horizon, size)})


def coordinates_per_radian(theta, phi, horizon, size):
    """How fast the coordinates change with the view direction: the larger of dv/dtheta and
    du/dphi. The tolerance is an angle: near the horizon, where the square root is steep, a
    float32 acos (1e-4 rad off on some GPUs) moves v by more than a texel's width elsewhere."""
    ground = theta > horizon
    x = np.sqrt(np.clip(np.where(ground, (theta - horizon) / (np.pi - horizon), 1.0 - theta / horizon), 0, 1))
    dx = 1.0 / (2.0 * np.maximum(x, 1e-9) * np.where(ground, np.pi - horizon, horizon))
    dv = 0.5 * (1.0 - 2.0 / size[:, 1]) * dx
    du = 0.5 * (1.0 - 1.0 / size[:, 0]) * np.cos(0.5 * np.abs(phi))
    return np.maximum(dv, du)


def random_angles(rng, horizon, ground: bool):
    """Zenith angles on one side of the horizon (clear of it by 1e-3 rad) and any azimuth."""
    n = len(horizon)
    side = rng.uniform(0, 1, n)
    theta = np.where(ground, horizon + 1e-3 + side * (np.pi - horizon - 2e-3), 1e-3 + side * (horizon - 2e-3))
    return theta, rng.uniform(-np.pi, np.pi, n)


@probe(unit="rad of view angle")
def skyview_coordinates_sky(rng):
    """Directions that leave the atmosphere, on random tables."""
    tables = random_tables(rng, 120)
    return coordinates_probe(*tables, *random_angles(rng, tables[2], ground=False))


@probe(unit="rad of view angle")
def skyview_coordinates_ground(rng):
    """Directions that meet the ground, on random tables."""
    tables = random_tables(rng, 120)
    return coordinates_probe(*tables, *random_angles(rng, tables[2], ground=True))


@probe(unit="rad of view angle")
def skyview_coordinates_horizon_and_sun_plane(rng):
    """Directions 1e-4 to 0.1 rad above and below the horizon, near the zenith and the nadir,
    in the sun's vertical plane (towards and away from the sun) and across it, on either side;
    the offsets and the other azimuths moved by the course seed within their kind."""
    offsets = jittered(rng, [-0.1, -1e-2, -1e-3, -1e-4, 1e-4, 1e-3, 1e-2, 0.1], 0.2)
    azimuths = np.array([0.0, np.pi, 0.5 * np.pi, -0.5 * np.pi, *rng.uniform([-1.3, 1.8, 0.05, -3.1], [-0.8, 2.4, 0.3, -2.8])])
    up, towards_sun, horizon, size = random_tables(rng, 8)
    k = len(offsets) + 2
    pick = np.repeat(np.arange(8), k)
    poles = rng.uniform(0.005, 0.02, 2)
    theta = np.concatenate([np.concatenate([z + offsets, [poles[0], np.pi - poles[1]]]) for z in horizon])
    phi = np.concatenate([np.roll(np.concatenate([azimuths, azimuths[:2]]), i) for i in range(8)])
    return coordinates_probe(up[pick], towards_sun[pick], horizon[pick], size[pick], theta, phi)


@probe(unit="in each component of the unit vector")
def skyview_direction_texel_centres(rng):
    """The direction of texel centres, the edges' included (the sun's plane on both sides,
    the two rows beside the horizon, the zenith's and the nadir's rows), on random tables."""
    n = 160
    up, towards_sun, horizon, size = random_tables(rng, n)
    column = np.floor(rng.uniform(0, 1, n) * size[:, 0])
    row = np.floor(rng.uniform(0, 1, n) * size[:, 1])
    edges = np.arange(n) % 4 == 0
    column[edges] = np.where(rng.uniform(0, 1, n) < 0.5, 0, size[:, 0] - 1)[edges]
    row[edges] = np.choose(rng.integers(0, 4, n), [np.zeros(n), size[:, 1] / 2 - 1, size[:, 1] / 2,
                                                   size[:, 1] - 1])[edges]
    u, v = (column + 0.5) / size[:, 0], (row + 0.5) / size[:, 1]
    calls = [f"skyview_direction(coordinates={fmt((a, b))}, {table_text(*t)}) (column {c:g}, row {r:g})"
             for a, b, c, r, *t in zip(u, v, column, row, up, towards_sun, horizon, size)]
    theta, phi = angles(u, v, horizon, size)
    return ProbeSet(SKYVIEW, DIRECTION_BODY, [rows(u, v), rows(up, horizon), rows(towards_sun), rows(size)],
                    direction(up, towards_sun, theta, phi), calls,
                    mistake_expected={"mirrored_in_the_sun_plane": direction(up, towards_sun, theta, -phi)})


@probe(unit="in each component of the unit vector")
def skyview_direction_round_trip(rng):
    """skyview_direction(skyview_coordinates(dir)) on random directions: dir itself, mirrored
    across the sun's vertical plane where it lies on the side away from frame[2]."""
    n = 160
    up, towards_sun, horizon, size = random_tables(rng, n)
    ground = rng.uniform(0, 1, n) < 0.5
    theta, phi = random_angles(rng, horizon, ground)
    dirs = direction(up, towards_sun, theta, phi)
    calls = [f"skyview_direction(skyview_coordinates(dir={fmt(d)}, meets_ground={str(g).lower()}, table), table) "
             f"with {table_text(*t)}" for d, g, *t in zip(dirs, ground, up, towards_sun, horizon, size)]
    return ProbeSet(SKYVIEW, ROUND_TRIP_BODY, [rows(dirs, ground), rows(up, horizon), rows(towards_sun), rows(size)],
                    direction(up, towards_sun, theta, np.abs(phi)), calls)


# --- the lookup -------------------------------------------------------------------------------

def known_table(uv):
    """J of skyview_known_table.glsl at texture coordinates uv (n, 2)."""
    u, v = uv[:, 0], uv[:, 1]
    ground = (v < 0.5).astype(np.float64)
    return np.stack([1.0 + 2.0 * u + 6.0 * v, 3.0 - 2.0 * v + u * v, 1.0 + 4.0 * ground + 3.0 * u * u], axis=1)


KNOWN_TABLE_NOTE = ("The sky-view table in this test holds known values (skyview_known_table.glsl), not the sky's: "
                    "the answer must come from skyview_table_value() at the ray's coordinates.")

LOOKUP_BODY = f"""vec3 up = normalize(in0.xyz);
SkyViewTable table = SkyViewTable(mat3(up, in3.xyz, cross(up, in3.xyz)), in2.w, vec2({SIZE[0]:.1f}, {SIZE[1]:.1f}));
vec3 view_transmittance;
vec3 value = in_scattering_skyview_table(table, in0.xyz, in1.xyz, in0.w, in1.w, in2.xyz, view_transmittance);
result.xyz = OUTPUT;"""


def lookup_probe(rng, output: str) -> ProbeSet:
    """in_scattering_skyview_table from cameras 0.001-0.9 T up, and at sea level looking down
    (one case in six): the radiance (output "value")
    on the known table, or the view transmittance ("view_transmittance") on the optical-depth
    table of another atmosphere (with_other_table). The rays are clear of the horizon (1e-3
    rad) and of grazing the planet, and long enough for the air to dim them by 5% in blue."""
    field = other_table_field(rng)
    scene = preset("noon_horizon")
    a = scene.atmosphere
    extinction = reference.extinction(a)
    cases = []
    while len(cases) < 60:
        eye = points_in_air(rng, scene, 1, top=0.9)[0]
        d = unit_vectors(rng, 1)[0]
        sun = unit_vectors(rng, 1)[0]
        r = np.linalg.norm(eye)
        up = eye / r
        horizon = np.pi - np.arcsin(scene.planet.radius / r)
        theta = np.arccos(np.clip(d @ up, -1, 1))
        towards_sun = sun - (sun @ up) * up
        if abs(theta - horizon) < 1e-3 or np.linalg.norm(towards_sun) < 0.05 or grazes_the_planet(
                scene, eye[None], d[None])[0]:
            continue
        towards_sun /= np.linalg.norm(towards_sun)
        ground = bool(hits_planet(scene, eye[None], d[None])[0])
        far = (reference.ray_sphere(eye, d, scene.planet.radius)[0] if ground
               else reference.ray_sphere(eye, d, a.radius)[1])
        depth = (other_table_depths(scene, eye, eye + far * d, field)[0] if ground
                 else other_table_to_top(scene, eye, d, field)[0])
        transmittance = np.exp(-extinction * depth)
        if transmittance[2] > 0.95:
            continue
        across = np.cross(up, towards_sun)
        phi = np.arctan2(d @ across, d @ towards_sun)
        cos_theta = float(-(sun @ d))
        scattering = (reference.rayleigh_coefficients(a) * reference.phase(cos_theta, 0.0)
                      + a.mie * reference.phase(cos_theta, a.mie_g))
        uv = coordinates(np.array([theta]), np.array([phi]), np.array([horizon]), np.array([SIZE]))
        radiance = a.sun_intensity * scattering * known_table(uv)[0]
        cases.append((eye, d, sun, towards_sun, horizon, far, radiance, transmittance))
    while len(cases) < 72:
        # A camera at sea level looking down: ground_distance is 0, the segment empty, so no
        # in-scattering and a transmittance of 1 (not the table's depth through the planet).
        up = unit_vectors(rng, 1)[0]
        d = unit_vectors(rng, 1)[0]
        sun = unit_vectors(rng, 1)[0]
        towards_sun = sun - (sun @ up) * up
        if d @ up > -0.05 or np.linalg.norm(towards_sun) < 0.05:
            continue
        cases.append((up * scene.planet.radius, d, sun, towards_sun / np.linalg.norm(towards_sun),
                      0.5 * np.pi, 0.0, np.zeros(3), np.ones(3)))
    eye, d, sun, towards_sun, horizon, far, radiance, transmittance = (np.array([c[i] for c in cases])
                                                                       for i in range(8))
    t_start = np.zeros(len(cases))
    body = LOOKUP_BODY.replace("OUTPUT", output)
    calls = [f"in_scattering_skyview_table(table, eye={fmt(e)}, dir={fmt(v)}, t_start=0, t_end={t:.6g}, "
             f"sun_dir={fmt(s)}, view_transmittance) on the known table (skyview_known_table.glsl), "
             f"towards the sun={fmt(w)}, Z={z:.7g}" for e, v, t, s, w, z in zip(eye, d, far, sun, towards_sun, horizon)]
    if output == "value":
        return ProbeSet(SKYVIEW, body, [rows(eye, t_start), rows(d, far), rows(sun, horizon), rows(towards_sun)],
                        radiance, calls, scene, needs_table=True, note=KNOWN_TABLE_NOTE)
    return with_other_table(ProbeSet(SKYVIEW, body, [rows(eye, t_start), rows(d, far), rows(sun, horizon),
                                                     rows(towards_sun)], transmittance, calls, scene, needs_table=True),
                            field)


@probe
def in_scattering_skyview_table_radiance(rng):
    return lookup_probe(rng, "value")


@probe
def in_scattering_skyview_table_transmittance(rng):
    return lookup_probe(rng, "view_transmittance")
