"""Float64 reference renderer: the single-scattering integral of Nishita et al. (1993) as
set out by O'Neil (GPU Gems 2, ch. 16), evaluated accurately enough to be the truth that
every GLSL method is measured against.

Units (see the README, "The model"): lengths in world units; T = Ro - Ri; altitude
h = (|P| - Ri) / T; density rho = exp(-h / H0); optical depths D = integral rho ds with ds
in units of T, so the optical depth at wavelength lambda is t = 4 pi (K_R(lambda) + K_M) D.

Every integral is a Gauss-Legendre sum. The planet's shadow is found in closed form and the
lit parts of a view segment are integrated separately, so the quadrature never straddles the
shadow's edge and converges like that of a smooth integrand. Rays are processed in chunks of
RAYS_PER_CHUNK to bound memory.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from .scene import Atmosphere, Camera, Scene

RAYS_PER_CHUNK = 512

OCEAN = np.array([0.02, 0.05, 0.12])
GROUND = np.array([0.20, 0.17, 0.09])
SNOW = np.array([0.80, 0.82, 0.86])


def _normalize(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@lru_cache(maxsize=None)
def gauss_legendre(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes on [0, 1] and their weights (summing to 1), computed once an order
    (an eigenvalue problem of the order's size) and shared read-only."""
    x, w = np.polynomial.legendre.leggauss(order)
    nodes, weights = 0.5 * (x + 1.0), 0.5 * w
    nodes.flags.writeable = weights.flags.writeable = False
    return nodes, weights


def primary_ray(pixel, resolution, forward, up, fov_y):
    """Unit primary-ray direction through `pixel`, as the GLSL camera computes it: pixel in
    gl_FragCoord convention (pixel centres at +0.5, origin at the bottom-left), shape (..., 2);
    resolution (width, height); forward and up (..., 3); fov_y in degrees (...):
    dir = normalize(forward + ndc_x aspect tan(fov_y / 2) right + ndc_y tan(fov_y / 2) up'),
    ndc = 2 pixel / resolution - 1, right = normalize(forward x up), up' = right x forward,
    aspect = width / height.
    """
    pixel = np.asarray(pixel, dtype=np.float64)
    resolution = np.asarray(resolution, dtype=np.float64)
    forward = np.asarray(forward, dtype=np.float64)
    right = _normalize(np.cross(forward, np.asarray(up, dtype=np.float64)))
    true_up = np.cross(right, forward)
    tan_half = np.tan(np.radians(np.asarray(fov_y, dtype=np.float64)) / 2.0)[..., None]
    ndc = 2.0 * pixel / resolution - 1.0
    aspect = (resolution[..., 0] / resolution[..., 1])[..., None]
    return _normalize(forward + ndc[..., :1] * aspect * tan_half * right
                      + ndc[..., 1:] * tan_half * true_up)


def camera_rays(camera: Camera, width: int, height: int) -> np.ndarray:
    """Unit primary-ray directions, shape (height, width, 3); row 0 is the top of the image
    (pixel row j from the top has gl_FragCoord.y = height - j - 0.5)."""
    x = np.arange(width) + 0.5
    y = height - (np.arange(height) + 0.5)
    pixel = np.stack(np.broadcast_arrays(x[None, :], y[:, None]), axis=-1)
    return primary_ray(pixel, (width, height), camera.forward, camera.up, camera.fov_y)


def _sphere_roots(origin, direction, radius):
    """Both roots t_near <= t_far of |o + t d| = r (unit d) and whether they are real.

    With b = o.d and q = o - b d, the discriminant is r^2 - |q|^2 (no cancellation for far
    origins); the roots are qq = -b - sign(b) sqrt(disc) and c / qq with c = |o|^2 - r^2.
    """
    origin = np.asarray(origin, dtype=np.float64)
    direction = np.asarray(direction, dtype=np.float64)
    b = np.sum(origin * direction, axis=-1)
    q = origin - b[..., None] * direction
    disc = radius * radius - np.sum(q * q, axis=-1)
    qq = -b - np.copysign(np.sqrt(np.maximum(disc, 0.0)), b)
    c = np.sum(origin * origin, axis=-1) - radius * radius
    other = np.where(qq != 0.0, c / np.where(qq != 0.0, qq, 1.0), 0.0)
    return np.minimum(qq, other), np.maximum(qq, other), disc >= 0.0


def ray_sphere(origin, direction, radius: float):
    """Distances (t_near, t_far), t_near <= t_far, where the ray o + t d (unit d) meets the
    sphere of the given radius about the origin; negative means behind o. A miss gives
    (-1, -1). Broadcasts over leading dimensions."""
    t_near, t_far, hit = _sphere_roots(origin, direction, radius)
    return np.where(hit, t_near, -1.0), np.where(hit, t_far, -1.0)


def phase(cos_theta, g: float):
    """Cornette-Shanks phase function as used by O'Neil (dimensionless, integrates to 4 pi):
    F(theta, g) = 3 (1 - g^2) / (2 (2 + g^2)) (1 + cos^2) / (1 + g^2 - 2 g cos)^(3/2).

    theta lies between the direction towards the sun and the direction from the scattering
    point towards the camera; g = 0 is Rayleigh's 0.75 (1 + cos^2), g -> -1 peaks at cos = -1
    (looking into the sun).

    Written without cancellation for g near -1 or 1 (as solutions/scattering_slow.glsl):
    1 - g^2 = (1 - g)(1 + g), and 1 + g^2 - 2 g cos = (1 + g)^2 - 2 g (1 + cos) for g <= 0,
    = (1 - g)^2 + 2 g (1 - cos) for g > 0, whose two terms are never of opposite sign."""
    c = np.asarray(cos_theta, dtype=np.float64)
    g = np.asarray(g, dtype=np.float64)      # a number, or one per cosine (the probes)
    denominator = np.where(g <= 0.0, (1 + g) * (1 + g) - 2 * g * (1 + c), (1 - g) * (1 - g) + 2 * g * (1 - c))
    return 1.5 * (1 - g) * (1 + g) / (2 + g * g) * (1 + c * c) / denominator ** 1.5


def rayleigh_coefficients(atmosphere: Atmosphere) -> np.ndarray:
    """K_R(lambda) = Kr / lambda^4 for the red, green and blue wavelengths (um), shape (3,)."""
    return atmosphere.rayleigh / np.asarray(atmosphere.wavelengths, dtype=np.float64) ** 4


def extinction(atmosphere: Atmosphere) -> np.ndarray:
    """Extinction per unit optical depth, 4 pi (K_R(lambda) + K_M), shape (3,): the optical
    depth at lambda is t = extinction * D."""
    return 4.0 * np.pi * (rayleigh_coefficients(atmosphere) + atmosphere.mie)


def density(scene: Scene, r, out: np.ndarray | None = None):
    """Relative air density rho = exp(-h / H0) at distance r from the planet's centre, with
    the altitude h = (r - Ri) / T as a fraction of the atmosphere's thickness. Points below
    the ground take the ground's density: only nodes of weight 0 lie there (an empty sunlit
    piece placed on the night side), whose sun path through the planet would overflow.
    `out`: an array of r's shape to compute it in (r itself where r is not needed after)."""
    exponent = np.minimum(np.subtract(scene.planet.radius, r, out=out), 0.0, out=out)
    return np.exp(np.divide(exponent, scene.thickness * scene.atmosphere.scale_height, out=out), out=out)


def optical_depth(scene: Scene, origin, direction, length, order: int = 64):
    """Optical depth D = integral_0^length rho(o + s d) ds / T (dimensionless) along the ray
    from o in the unit direction d, by Gauss-Legendre quadrature with `order` nodes.

    |o + s d|^2 = |o|^2 + 2 s (o.d) + s^2, so only two dot products per ray are needed.
    Broadcasts over leading dimensions of origin, direction and length."""
    nodes, weights = gauss_legendre(order)
    origin = np.asarray(origin, dtype=np.float64)
    direction = np.asarray(direction, dtype=np.float64)
    r2 = np.sum(origin * origin, axis=-1)[..., None]
    rb2 = 2.0 * np.sum(origin * direction, axis=-1)[..., None]
    length = np.asarray(length, dtype=np.float64)
    s = length[..., None] * nodes
    # r = sqrt(max(r2 + s (rb2 + s), 0)) and its density, each step in one buffer: these
    # (rays, nodes) arrays are the reference's largest, and every pass over them counts.
    r = s + rb2
    r *= s
    r += r2
    np.sqrt(np.maximum(r, 0.0, out=r), out=r)
    return (density(scene, r, out=r) @ weights) * length / scene.thickness


def optical_depth_to_top(scene: Scene, origin, direction, order: int = 64):
    """Optical depth D from o along the unit direction d to where the ray leaves the
    atmosphere (the far root of |o + t d| = Ro), as in optical_depth."""
    _, t_exit = ray_sphere(origin, direction, scene.atmosphere.radius)
    return optical_depth(scene, origin, direction, np.maximum(t_exit, 0.0), order)


def shadow_interval(scene: Scene, origin, direction, length, sun=None):
    """The planet's shadow on the segment o + s d, 0 <= s <= length, as (s_in, s_out) with
    0 <= s_in <= s_out <= length; the sunlit parts are [0, s_in] and [s_out, length]; `sun`:
    unit directions towards the sun, one a segment (default the scene's).

    P is in shadow iff its sun ray hits the planet: P.sun < 0 and |P - (P.sun) sun| < Ri,
    i.e. P lies in the half of the cylinder of radius Ri about the sun axis behind the
    planet. Both sets are convex, so their intersection with the line is one interval,
    from a quadratic (cylinder) and a linear (half-space) condition in s. An empty shadow
    is returned as (length, length)."""
    sun = np.asarray(scene.sun.direction if sun is None else sun, dtype=np.float64)
    radius = scene.planet.radius
    o_sun = np.sum(origin * sun, axis=-1)
    d_sun = np.sum(direction * sun, axis=-1)
    o_across = origin - o_sun[..., None] * sun
    d_across = direction - d_sun[..., None] * sun
    speed = np.linalg.norm(d_across, axis=-1)
    moves = speed > 0.0
    speed_or_1 = np.where(moves, speed, 1.0)
    c_near, c_far, c_hit = _sphere_roots(o_across, d_across / speed_or_1[..., None], radius)
    on_axis = np.sum(o_across * o_across, axis=-1) < radius * radius
    cyl_in = np.where(moves, np.where(c_hit, c_near / speed_or_1, np.inf),
                      np.where(on_axis, -np.inf, np.inf))
    cyl_out = np.where(moves, np.where(c_hit, c_far / speed_or_1, -np.inf),
                       np.where(on_axis, np.inf, -np.inf))
    crossing = -o_sun / np.where(d_sun != 0.0, d_sun, 1.0)
    half_in = np.where(d_sun < 0.0, crossing, -np.inf)
    half_out = np.where(d_sun > 0.0, crossing,
                        np.where((d_sun == 0.0) & (o_sun >= 0.0), -np.inf, np.inf))
    s_in = np.clip(np.maximum(cyl_in, half_in), 0.0, length)
    s_out = np.clip(np.minimum(cyl_out, half_out), 0.0, length)
    empty = s_in >= s_out
    return np.where(empty, length, s_in), np.where(empty, length, s_out)


# Gauss-Legendre nodes for each piece of the depth back to Pa between consecutive samples:
# the widest gap between the outer sum's 48 nodes is 3.3% of a lit part, and 6 nodes there give
# every preset's picture within 1e-14 of one integral of 48 nodes from Pa to each sample.
PIECE_ORDER = 6


def _depths_from_pa(scene: Scene, start, dirs, s, s_in, s_out, order: int):
    """D(Pa -> Pa + s d) at the samples s (n, 2k): the k nodes of the lit part [0, s_in], then
    the k of [s_out, length], each part's ascending. Summed piece by piece between consecutive
    samples (PIECE_ORDER nodes a piece); the shadow [s_in, s_out], as long as it may be, is
    one piece of `order` nodes."""
    k = s.shape[1] // 2
    before = np.empty_like(s)               # where each sample's piece starts
    before[:, 0], before[:, 1:k], before[:, k], before[:, k + 1:] = 0.0, s[:, :k - 1], s_out, s[:, k:-1]
    pieces = optical_depth(scene, start[:, None, :] + before[..., None] * dirs[:, None, :], dirs[:, None, :],
                           s - before, PIECE_ORDER)
    first = np.cumsum(pieces[:, :k], axis=1)
    last = s[:, k - 1]
    to_shadow = first[:, -1] + optical_depth(scene, start + last[:, None] * dirs, dirs, s_in - last, PIECE_ORDER)
    to_sunlight = to_shadow + optical_depth(scene, start + s_in[:, None] * dirs, dirs, s_out - s_in, order)
    return np.concatenate([first, to_sunlight[:, None] + np.cumsum(pieces[:, k:], axis=1)], axis=1)


def _in_scattering_chunk(scene: Scene, eye, dirs, t_a, t_b, orders, sun):
    """in_scattering for flat arrays: eye, dirs and sun (n, 3), t_a and t_b (n,)."""
    atmosphere = scene.atmosphere
    ext = extinction(atmosphere)
    start = eye + t_a[:, None] * dirs
    length = np.maximum(t_b - t_a, 0.0)
    s_in, s_out = shadow_interval(scene, start, dirs, length, sun=sun)
    nodes, weights = gauss_legendre(orders[0])
    lit_from = np.stack([np.zeros_like(length), s_out], axis=-1)[..., None]     # (n, 2, 1)
    lit_width = np.stack([s_in, length - s_out], axis=-1)[..., None]
    s = (lit_from + lit_width * nodes).reshape(len(length), -1)                  # (n, 2k)
    ds = (lit_width * weights).reshape(len(length), -1) / scene.thickness
    points = start[:, None, :] + s[..., None] * dirs[:, None, :]
    depth = (optical_depth_to_top(scene, points, sun[:, None, :], orders[1])
             + _depths_from_pa(scene, start, dirs, s, s_in, s_out, orders[1]))
    rho_ds = density(scene, np.linalg.norm(points, axis=-1)) * ds
    integral = np.einsum("nk,nkc->nc", rho_ds, np.exp(-depth[..., None] * ext))
    cos_theta = -np.sum(dirs * sun, axis=-1)
    scattering = (rayleigh_coefficients(atmosphere) * phase(cos_theta, 0.0)[:, None]
                  + atmosphere.mie * phase(cos_theta, atmosphere.mie_g)[:, None])
    radiance = atmosphere.sun_intensity * scattering * integral
    view_depth = optical_depth(scene, start, dirs, length, orders[1])
    return radiance, np.exp(-view_depth[:, None] * ext)


def in_scattering(scene: Scene, eye, dirs, t_a, t_b, orders=(48, 48), sun=None):
    """Single-scattered radiance along P(t) = eye + t d for t_a <= t <= t_b, and the view
    transmittance of that segment, both shape (..., 3) (red, green, blue):

      Iv = ESun [K_R F(theta, 0) + K_M F(theta, g)]
           * integral_{t_a}^{t_b} rho(P) lit(P) exp(-ext (D(P -> sun exit) + D(Pa -> P))) dt / T,
      view_transmittance = exp(-ext D(Pa -> Pb)),

    with Pa = P(t_a), Pb = P(t_b), cos theta = sun . (-d), ext = extinction(atmosphere);
    `sun`: unit directions towards the sun, one a ray (default the scene's).
    The outer integral takes orders[0] Gauss-Legendre nodes on each sunlit interval (see
    shadow_interval); the optical depths D take orders[1] nodes, but for D(Pa -> P), summed
    between consecutive samples (_depths_from_pa)."""
    eye = np.asarray(eye, dtype=np.float64)
    dirs = np.asarray(dirs, dtype=np.float64)
    t_a, t_b = np.asarray(t_a, dtype=np.float64), np.asarray(t_b, dtype=np.float64)
    sun = np.asarray(scene.sun.direction if sun is None else sun, dtype=np.float64)
    shape = np.broadcast_shapes(eye.shape[:-1], dirs.shape[:-1], sun.shape[:-1], t_a.shape, t_b.shape)
    eye, dirs, sun = (np.broadcast_to(v, shape + (3,)).reshape(-1, 3) for v in (eye, dirs, sun))
    t_a, t_b = (np.broadcast_to(t, shape).reshape(-1) for t in (t_a, t_b))
    radiance, transmittance = np.empty((len(t_a), 3)), np.empty((len(t_a), 3))
    for i in range(0, len(t_a), RAYS_PER_CHUNK):
        chunk = slice(i, i + RAYS_PER_CHUNK)
        radiance[chunk], transmittance[chunk] = _in_scattering_chunk(
            scene, eye[chunk], dirs[chunk], t_a[chunk], t_b[chunk], orders, sun[chunk])
    return radiance.reshape(shape + (3,)), transmittance.reshape(shape + (3,))


def _smoothstep(edge0: float, edge1: float, x):
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def terrain_albedo(normal) -> np.ndarray:
    """Surface albedo (linear RGB in [0, 1], shape (..., 3)) at the unit normal n = (x, y, z):
    a sum of sines f decides land (smoothstep(0.02, 0.10, f)) over ocean, and the latitude
    |y| + 0.08 f decides ice (smoothstep(0.72, 0.82, .)), so the poles are snow."""
    n = np.asarray(normal, dtype=np.float64)
    x, y, z = n[..., 0], n[..., 1], n[..., 2]
    f = (0.55 * np.sin(3.1 * x + 1.7) * np.sin(2.3 * y + 0.4) * np.sin(2.9 * z + 2.2)
         + 0.30 * np.sin(5.3 * x - 4.1 * z + 0.9) * np.sin(4.7 * y + 1.3)
         + 0.15 * np.sin(9.7 * y + 8.3 * z + 2.8) * np.sin(11.3 * x + 0.3))
    land = _smoothstep(0.02, 0.10, f)[..., None]
    ice = _smoothstep(0.72, 0.82, np.abs(y) + 0.08 * f)[..., None]
    surface = OCEAN + (GROUND - OCEAN) * land
    return surface + (SNOW - surface) * ice


def surface_radiance(scene: Scene, points, order: int = 48) -> np.ndarray:
    """Radiance leaving ground points Pb (on the planet, shape (..., 3)) towards any viewer,
    Lambertian: Ie = albedo(n) / pi * ESun * exp(-ext D(Pb -> sun exit)) * max(n . sun, 0)
    with n = Pb / |Pb|; D starts from Ri n (Pb projected exactly onto the surface) and takes
    `order` Gauss-Legendre nodes. Points facing away from the sun (n . sun <= 0) give 0."""
    sun = np.asarray(scene.sun.direction, dtype=np.float64)
    normal = _normalize(np.asarray(points, dtype=np.float64))
    cos_sun = normal @ sun
    day = cos_sun > 0.0
    radiance = np.zeros(normal.shape)
    sun_depth = optical_depth_to_top(scene, normal[day] * scene.planet.radius, sun, order)
    radiance[day] = (terrain_albedo(normal[day]) / np.pi * scene.atmosphere.sun_intensity
                     * np.exp(-sun_depth[:, None] * extinction(scene.atmosphere))
                     * cos_sun[day, None])
    return radiance


def render(scene: Scene, width: int, height: int, orders=(48, 48)) -> np.ndarray:
    """HDR radiance image, float64 (height, width, 3): I = Iv + Ie * view_transmittance.

    A pixel whose ray misses the atmosphere (far root t1 <= 0) is 0. Otherwise the view
    segment runs from max(t0, 0) to t1, or to the ground at max(t_near, 0) when the ray
    heads down (eye.d < 0) and meets the planet; the planet is always opaque, and Ie is
    surface_radiance there if scene.planet.terrain, else 0."""
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    dirs = camera_rays(scene.camera, width, height).reshape(-1, 3)
    t0, t1 = ray_sphere(eye, dirs, scene.atmosphere.radius)
    seen = t1 > 0.0
    dirs, t_a, t_b = dirs[seen], np.maximum(t0[seen], 0.0), t1[seen]
    ground_near, ground_far = ray_sphere(eye, dirs, scene.planet.radius)
    ground = (dirs @ eye < 0.0) & (ground_far > 0.0)
    t_b = np.where(ground, np.maximum(ground_near, 0.0), t_b)
    radiance, transmittance = in_scattering(scene, eye, dirs, t_a, t_b, orders)
    if scene.planet.terrain:
        ground_points = eye + t_b[ground, None] * dirs[ground]
        radiance[ground] += surface_radiance(scene, ground_points, orders[1]) * transmittance[ground]
    image = np.zeros((height * width, 3))
    image[seen] = radiance
    return image.reshape(height, width, 3)


def tone_map(hdr, exposure: float) -> np.ndarray:
    """Display value in [0, 1] (linear, before sRGB encoding): 1 - exp(-exposure * I)."""
    return 1.0 - np.exp(-exposure * np.asarray(hdr, dtype=np.float64))
