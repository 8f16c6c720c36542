"""The float64 reference renderer against exact formulas and hand-made cases."""
import math
import time

import numpy as np
import pytest

from framework import reference as ref
from framework.scene import (SCALE_HEIGHT_RANGE, Atmosphere, Camera, Planet, Scene, Sun, preset,
                             sun_direction, validated)

EARTH = dict(planet=Planet(radius=6360.0), atmosphere=Atmosphere(radius=6420.0, scale_height=8 / 60))


def course_scene(**atmosphere):
    return validated(Scene(atmosphere=Atmosphere(**atmosphere)))


# --- optical depth ------------------------------------------------------------------------

@pytest.mark.parametrize("planet, atmosphere", [
    (Planet(), Atmosphere(scale_height=0.25)),
    (Planet(), Atmosphere(scale_height=0.1)),
    (EARTH["planet"], EARTH["atmosphere"]),
])
def test_vertical_optical_depth_is_h0_times_one_minus_exp(planet, atmosphere):
    scene = validated(Scene(planet=planet, atmosphere=atmosphere,
                            camera=Camera(position=(0.0, planet.radius, 0.0))))
    h0 = atmosphere.scale_height
    exact = h0 * (1 - math.exp(-1 / h0))
    ground = np.array([0.0, planet.radius, 0.0])
    up = np.array([0.0, 1.0, 0.0])
    assert ref.optical_depth(scene, ground, up, scene.thickness) == pytest.approx(exact, rel=1e-10)
    assert ref.optical_depth_to_top(scene, ground, up) == pytest.approx(exact, rel=1e-10)
    # the same column seen from a tilted frame: only |P| matters
    tilted = np.array([3.0, -4.0, 12.0]) / 13.0
    assert ref.optical_depth_to_top(scene, tilted * planet.radius, tilted) == pytest.approx(exact, rel=1e-10)


def test_uniform_atmosphere_optical_depth_is_chord_over_thickness():
    scene = course_scene(scale_height=1e9)          # rho = 1 to within 1e-9
    start = np.array([0.0, 10.1, 0.0])
    chord = math.sqrt(10.25 ** 2 - 10.1 ** 2)
    d = ref.optical_depth_to_top(scene, start, np.array([1.0, 0.0, 0.0]))
    assert d == pytest.approx(chord / 0.25, rel=1e-8)
    # a ray from space along z at offset 10.2: the chord through the shell
    half = math.sqrt(10.25 ** 2 - 10.2 ** 2)
    entry = np.array([10.2, 0.0, half])
    d = ref.optical_depth(scene, entry, np.array([0.0, 0.0, -1.0]), 2 * half)
    assert d == pytest.approx(2 * half / 0.25, rel=1e-8)


def test_coefficients():
    a = Atmosphere()
    lam = np.array(a.wavelengths)
    np.testing.assert_allclose(ref.rayleigh_coefficients(a), 0.0025 / lam ** 4, rtol=1e-15)
    np.testing.assert_allclose(ref.extinction(a), 4 * np.pi * (0.0025 / lam ** 4 + 0.001), rtol=1e-15)


# --- ray_sphere ---------------------------------------------------------------------------

def test_ray_sphere_tangent():
    near, far = ref.ray_sphere(np.array([0.0, 10.0, -50.0]), np.array([0.0, 0.0, 1.0]), 10.0)
    assert near == 50.0 and far == 50.0
    # starting on the sphere, tangent to it: the double root is t = 0
    near, far = ref.ray_sphere(np.array([10.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), 10.0)
    assert near == 0.0 and far == 0.0


def test_ray_sphere_origin_inside():
    dirs = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.6, 0.0, 0.8]])
    near, far = ref.ray_sphere(np.zeros(3), dirs, 7.0)
    np.testing.assert_allclose(near, -7.0, rtol=1e-15)
    np.testing.assert_allclose(far, 7.0, rtol=1e-15)


def test_ray_sphere_behind_and_miss():
    near, far = ref.ray_sphere(np.array([0.0, 0.0, 30.0]), np.array([0.0, 0.0, 1.0]), 10.0)
    assert (near, far) == (-40.0, -20.0)
    near, far = ref.ray_sphere(np.array([0.0, 10.5, -50.0]), np.array([0.0, 0.0, 1.0]), 10.0)
    assert (near, far) == (-1.0, -1.0)


def test_ray_sphere_far_camera_is_exact():
    near, far = ref.ray_sphere(np.array([0.0, 0.0, 1e5]), np.array([0.0, 0.0, -1.0]), 10.0)
    assert near == pytest.approx(1e5 - 10, rel=1e-12)
    assert far == pytest.approx(1e5 + 10, rel=1e-12)
    # grazing at offset 9.99 from 1e4 radii away: t = 1e5 -+ sqrt(100 - 9.99^2)
    near, far = ref.ray_sphere(np.array([9.99, 0.0, 1e5]), np.array([0.0, 0.0, -1.0]), 10.0)
    half = math.sqrt(10.0 ** 2 - 9.99 ** 2)
    assert near == pytest.approx(1e5 - half, rel=1e-12)
    assert far == pytest.approx(1e5 + half, rel=1e-12)
    assert far - near == pytest.approx(2 * half, rel=1e-9)


def test_ray_sphere_offset_chord():
    d = np.array([0.0, 0.6, 0.8])
    origin = np.array([3.0, 0.0, 0.0]) - 20.0 * d       # closest approach 3 at t = 20
    near, far = ref.ray_sphere(origin, d, 5.0)
    assert near == pytest.approx(16.0, rel=1e-14)
    assert far == pytest.approx(24.0, rel=1e-14)


# --- phase --------------------------------------------------------------------------------

@pytest.mark.parametrize("g", [0.0, -0.5, -0.9, -0.99, 0.6])
def test_phase_integrates_to_four_pi(g):
    """integral F dOmega = 2 pi integral_0^pi F(cos theta) sin theta dtheta = 4 pi for every g."""
    x, w = np.polynomial.legendre.leggauss(400)
    theta, w = 0.5 * np.pi * (x + 1), 0.5 * np.pi * w
    total = 2 * np.pi * (ref.phase(np.cos(theta), g) * np.sin(theta)) @ w
    assert total == pytest.approx(4 * np.pi, rel=1e-11)


def test_phase_values_and_symmetry():
    c = np.linspace(-1, 1, 41)
    np.testing.assert_allclose(ref.phase(c, 0.0), 0.75 * (1 + c * c), rtol=1e-15)
    np.testing.assert_allclose(ref.phase(c, -0.7), ref.phase(-c, 0.7), rtol=1e-14)
    g = -0.99                                           # looking into the sun: cos = -1
    peak = 1.5 * (1 - g * g) / (2 + g * g) * 2 / (1 + g) ** 3
    assert ref.phase(-1.0, g) == pytest.approx(peak, rel=1e-9)
    assert ref.phase(-1.0, g) > 1e3 * ref.phase(1.0, g)


def test_mie_peak_faces_the_sun():
    scene = validated(Scene(atmosphere=Atmosphere(rayleigh=0.0), sun=Sun(sun_direction(30, 0))))
    eye = np.array(scene.camera.position)
    dirs = np.array([scene.sun.direction, [0.0, 0.6, 0.8]])
    _, top = ref.ray_sphere(eye, dirs, scene.atmosphere.radius)
    radiance, _ = ref.in_scattering(scene, eye, dirs, np.zeros(2), top)
    assert np.all(radiance[0] > 100 * radiance[1])


# --- camera -------------------------------------------------------------------------------

def test_camera_rays_geometry():
    camera = validated(Scene(camera=Camera(forward=(0.0, 0.0, -1.0), up=(0.0, 1.0, 0.3), fov_y=60.0))).camera
    rays = ref.camera_rays(camera, 5, 3)
    assert rays.shape == (3, 5, 3)
    np.testing.assert_allclose(np.linalg.norm(rays, axis=-1), 1.0, rtol=1e-15)
    np.testing.assert_allclose(rays[1, 2], [0.0, 0.0, -1.0], atol=1e-15)
    tan_half = math.tan(math.radians(30.0))
    corner = rays[0, 0]                                  # top-left: ndc (-0.8, 2/3)
    assert corner[0] / -corner[2] == pytest.approx(-0.8 * (5 / 3) * tan_half, rel=1e-14)
    assert corner[1] / -corner[2] == pytest.approx((2 / 3) * tan_half, rel=1e-14)
    assert np.all(rays[0, :, 1] > rays[-1, :, 1])        # row 0 is the top
    assert np.all(rays[:, 0, 0] < rays[:, -1, 0])        # column 0 is the left


# --- shadow -------------------------------------------------------------------------------

def shadowed(points, sun, radius):
    """The sun ray from P hits the planet (written independently of the module)."""
    along = points @ sun
    across = points - along[..., None] * sun
    return (along < 0) & (np.sum(across * across, axis=-1) < radius * radius)


def test_shadow_interval_hand_cases():
    scene = validated(Scene(sun=Sun((1.0, 0.0, 0.0))))
    # crossing the shadow sideways: shadowed for 10 < s < 30
    s_in, s_out = ref.shadow_interval(scene, np.array([-5.0, -20.0, 0.0]), np.array([0.0, 1.0, 0.0]), 40.0)
    assert (s_in, s_out) == pytest.approx((10.0, 30.0), rel=1e-14)
    # along the sun axis, entering the shadow behind the planet at s = 20
    s_in, s_out = ref.shadow_interval(scene, np.array([20.0, 3.0, 0.0]), np.array([-1.0, 0.0, 0.0]), 50.0)
    assert (s_in, s_out) == pytest.approx((20.0, 50.0), rel=1e-14)
    # on the day side: no shadow
    s_in, s_out = ref.shadow_interval(scene, np.array([12.0, -20.0, 0.0]), np.array([0.0, 1.0, 0.0]), 40.0)
    assert (s_in, s_out) == (40.0, 40.0)


def test_lit_fraction_matches_dense_sampling():
    rng = np.random.default_rng(7)
    sun = np.array([0.3, -0.2, 0.9]) / np.linalg.norm([0.3, -0.2, 0.9])
    scene = validated(Scene(sun=Sun(tuple(sun))))
    origins = rng.normal(size=(200, 3)) * 12.0
    dirs = rng.normal(size=(200, 3))
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    length = rng.uniform(5.0, 40.0, size=200)
    s_in, s_out = ref.shadow_interval(scene, origins, dirs, length)
    assert np.all((0 <= s_in) & (s_in <= s_out) & (s_out <= length))
    samples = 20000
    u = (np.arange(samples) + 0.5) / samples
    points = origins[:, None, :] + (length[:, None] * u)[..., None] * dirs[:, None, :]
    brute = 1.0 - shadowed(points, sun, 10.0).mean(axis=1)
    closed = 1.0 - (s_out - s_in) / length
    assert np.max(np.abs(brute - closed)) < 2.0 / samples
    assert 0.1 < np.mean(brute < 1.0) < 0.9             # the cases do cross the shadow


# --- in-scattering and surface, exact cases -------------------------------------------------

def test_uniform_vertical_column_in_scattering():
    """Sun at the zenith, looking straight up from the ground, rho = 1: every sample sees
    D(P -> sun) + D(ground -> P) = 1, so Iv = ESun K_R F(-1, 0) exp(-ext) * T / T."""
    scene = validated(Scene(atmosphere=Atmosphere(scale_height=1e9, mie=0.0), sun=Sun((0.0, 1.0, 0.0))))
    a = scene.atmosphere
    radiance, transmittance = ref.in_scattering(
        scene, np.array([0.0, 10.0, 0.0]), np.array([0.0, 1.0, 0.0]), 0.0, 0.25)
    k_r = 0.0025 / np.array(a.wavelengths) ** 4
    ext = 4 * np.pi * k_r
    np.testing.assert_allclose(radiance, 20.0 * k_r * 1.5 * np.exp(-ext), rtol=1e-8)
    np.testing.assert_allclose(transmittance, np.exp(-ext), rtol=1e-8)


def test_transparent_air_shows_lambert_ground():
    sun = np.array([0.48, 0.6, 0.64])
    target = np.array([0.0, 0.6, 0.8]) * 10.0
    scene = validated(Scene(atmosphere=Atmosphere(rayleigh=0.0, mie=0.0), sun=Sun(tuple(sun)),
                            camera=Camera(position=tuple(target * 3.0), forward=tuple(-target))))
    pixel = ref.render(scene, 1, 1)[0, 0]
    n = target / 10.0
    expected = ref.terrain_albedo(n) / np.pi * 20.0 * (n @ sun)
    np.testing.assert_allclose(pixel, expected, rtol=1e-12)
    black = ref.render(validated(Scene(planet=Planet(terrain=False), atmosphere=scene.atmosphere,
                                       sun=scene.sun, camera=scene.camera)), 1, 1)
    assert np.all(black == 0.0)


# --- convergence, extremes, timing ----------------------------------------------------------

CONVERGENCE_SCENES = {
    "ground at sunset": validated(Scene(sun=Sun(sun_direction(2.0, 10.0)),
                                        camera=Camera(forward=(0.0, 0.15, -1.0)))),
    "ground, sun 1 deg below horizon": validated(Scene(sun=Sun(sun_direction(-1.0, 10.0)),
                                                       camera=Camera(forward=(0.0, 0.15, -1.0)))),
    "space, terminator": validated(Scene(sun=Sun((1.0, 0.3, 0.5)),
                                         camera=Camera(position=(0.0, 0.0, 40.0), forward=(0.0, 0.0, -1.0),
                                                       fov_y=40.0))),
    "real Earth, sun below horizon": validated(Scene(**EARTH, sun=Sun(sun_direction(-2.0, 10.0)),
                                                     camera=Camera(position=(0.0, 6360.5, 0.0),
                                                                   forward=(0.0, 0.1, -1.0)))),
}


@pytest.mark.parametrize("name", list(CONVERGENCE_SCENES))
def test_quadrature_converges(name):
    scene = CONVERGENCE_SCENES[name]
    images = {n: ref.render(scene, 32, 24, (n, n)) for n in (24, 48, 96)}
    bright = images[96] > 1e-3
    assert bright.mean() > 0.2

    def error(n):
        return np.max(np.abs(images[n] - images[96])[bright] / images[96][bright])

    print(f"\n{name}: max relative difference to (96, 96): "
          f"(24, 24) {error(24):.2e}, (48, 48) {error(48):.2e}")
    assert error(48) < 1e-4


def extreme_cameras(ri, ro):
    """Camera settings at the edges of the model for a planet of radius ri, atmosphere ro."""
    return {
        "sea level": dict(position=(0.0, ri, 0.0), forward=(0.0, 0.05, -1.0), fov_y=90.0),
        "sea level, looking down": dict(position=(0.0, ri, 0.0), forward=(0.0, -1.0, -0.2), fov_y=120.0),
        "top of the atmosphere": dict(position=(0.0, ro, 0.0), forward=(0.0, -0.3, -1.0), fov_y=120.0),
        "100 radii away": dict(position=(0.0, 0.0, 100.0 * ri), forward=(0.0, 0.0, -1.0), fov_y=1.5),
    }


@pytest.mark.parametrize("earth", [False, True], ids=["course", "real Earth"])
@pytest.mark.parametrize("camera", list(extreme_cameras(10.0, 10.25)))
@pytest.mark.parametrize("elevation", [-20.0, 10.0])
def test_extremes_are_finite_and_non_negative(camera, earth, elevation):
    sizes = EARTH if earth else {}
    planet = sizes.get("planet", Planet())
    atmosphere = sizes.get("atmosphere", Atmosphere())
    settings = extreme_cameras(planet.radius, atmosphere.radius)[camera]
    scene = validated(Scene(planet=planet, atmosphere=atmosphere, sun=Sun(sun_direction(elevation, 30.0)),
                            camera=Camera(**settings)))
    image = ref.render(scene, 16, 12, (16, 16))
    assert np.all(np.isfinite(image)) and np.all(image >= 0.0)
    assert image.max() > 0.0 or elevation < 0.0
    assert np.all(ref.tone_map(image, 2.0) <= 1.0)


def test_render_timing():
    scene = CONVERGENCE_SCENES["ground at sunset"]
    start = time.perf_counter()
    image = ref.render(scene, 128, 96)
    seconds = time.perf_counter() - start
    print(f"\n128x96 reference render at orders (48, 48): {seconds:.2f} s")
    assert image.shape == (96, 128, 3) and np.all(np.isfinite(image))
    assert seconds < 30.0


# --- terrain and display --------------------------------------------------------------------

def test_terrain_albedo():
    rng = np.random.default_rng(3)
    n = rng.normal(size=(5000, 3))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    albedo = ref.terrain_albedo(n)
    assert albedo.shape == (5000, 3) and np.all((albedo >= 0) & (albedo <= 1))
    np.testing.assert_array_equal(albedo, ref.terrain_albedo(n.copy()))
    np.testing.assert_allclose(ref.terrain_albedo(np.array([[0, 1.0, 0], [0, -1.0, 0]])),
                               [[0.80, 0.82, 0.86]] * 2, atol=1e-15)
    angle = np.linspace(0.0, 2.0 * np.pi, 400)
    equator = ref.terrain_albedo(np.stack([np.cos(angle), np.zeros_like(angle), np.sin(angle)], axis=-1))
    for colour in ((0.02, 0.05, 0.12), (0.20, 0.17, 0.09)):       # both ocean and land occur
        assert np.any(np.all(np.isclose(equator, colour), axis=-1))


def test_terrain_albedo_formula_at_one_point():
    x, y, z = 0.6, 0.0, 0.8
    f = (0.55 * math.sin(3.1 * x + 1.7) * math.sin(2.3 * y + 0.4) * math.sin(2.9 * z + 2.2)
         + 0.30 * math.sin(5.3 * x - 4.1 * z + 0.9) * math.sin(4.7 * y + 1.3)
         + 0.15 * math.sin(9.7 * y + 8.3 * z + 2.8) * math.sin(11.3 * x + 0.3))
    t = min(max((f - 0.02) / 0.08, 0.0), 1.0)
    land = t * t * (3 - 2 * t)
    t = min(max((abs(y) + 0.08 * f - 0.72) / 0.10, 0.0), 1.0)
    ice = t * t * (3 - 2 * t)
    base = np.array([0.02, 0.05, 0.12]) + (np.array([0.20, 0.17, 0.09]) - [0.02, 0.05, 0.12]) * land
    expected = base + (np.array([0.80, 0.82, 0.86]) - base) * ice
    np.testing.assert_allclose(ref.terrain_albedo(np.array([x, y, z])), expected, rtol=1e-14)


def test_tone_map():
    np.testing.assert_allclose(ref.tone_map(np.array([0.0, 0.5, 1e3]), 2.0),
                               [0.0, 1 - math.exp(-1.0), 1.0], rtol=1e-15)


# --- Convergence at the ends of the accepted scale heights ----------------------------------

def test_vertical_optical_depth_at_the_thinnest_accepted_scale_height():
    """D(ground -> top) = H0 (1 - exp(-1 / H0)): the 48-node rule the images use resolves
    the density at scene.SCALE_HEIGHT_RANGE[0]."""
    h0 = SCALE_HEIGHT_RANGE[0]
    scene = course_scene(scale_height=h0)
    depth = ref.optical_depth_to_top(scene, np.array([0.0, 10.0, 0.0]), np.array([0.0, 1.0, 0.0]), order=48)
    assert depth == pytest.approx(h0 * (1 - math.exp(-1 / h0)), rel=1e-6)


@pytest.mark.parametrize("h0", SCALE_HEIGHT_RANGE)
@pytest.mark.parametrize("name", ["grazing", "far_away", "from_space", "twilight"])
def test_the_reference_converges_at_the_ends_of_the_scale_heights(name, h0):
    """The reference's rules (48 nodes) against a brute force of 384 nodes for every integral;
    at H0 = 4.1e-4, under the accepted range, the grazing view was 2% off on average and 11%
    at worst. Finite and non-negative everywhere, also on the night side from space."""
    scene = preset(name).with_atmosphere(scale_height=h0)
    image = ref.render(scene, 10, 8)
    brute = ref.render(scene, 10, 8, orders=(384, 384))
    assert np.isfinite(image).all() and (image >= 0).all()
    error = np.abs(image - brute) / np.maximum(brute, 1e-3)
    assert error.mean() < 1e-5 and error.max() < 1e-4, (error.mean(), error.max())
