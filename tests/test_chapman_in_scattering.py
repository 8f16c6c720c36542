"""Bonus B's in-scattering on a thick atmosphere (probe in_scattering_chapman_thick_atmosphere):
its expected values, the float64 in-scattering built from the Chapman function's depths
(grading/chapman_model.py), converge; and under every course seed they are far enough from the
exact integral's that depths summed along the rays, finely or within llvmpipe's loop budget,
do not pass for the closed form (the GLSL cheats themselves: tests/corpus/cheats.toml)."""
import tomllib

import numpy as np
import pytest

from framework import reference
from framework.grading import chapman_model
from framework.grading.probes.closed_form_all import THICK_IN_SCATTERING_SAMPLES
from framework.grading.spec import load_spec
from framework.scene import scene_from_dict, scene_to_toml

PROBE = "in_scattering_chapman_thick_atmosphere"
SEEDS = (0, 3, 7, 8, 21)          # the seeds the other probe tests draw too
# The most samples each of a node's two summed depths can take at the probe's N within
# llvmpipe's 65535 loop iterations a ray: N (1 + 2 M) <= 65535.
AFFORDABLE = (65535 // THICK_IN_SCATTERING_SAMPLES - 1) // 2


def tolerance():
    test = next(t for t in load_spec("closed_form_all").tests if t.probe == PROBE)
    return test.rtol, test.atol


def view_rays(probe_set):
    """The probe's cases as (scene with the case's sun, eye, dir, t_start, t_end)."""
    first, second, sun = probe_set.inputs
    return [(probe_set.scene.with_sun(s[:3]), a[:3], b[:3], a[3], b[3]) for a, b, s in zip(first, second, sun)]


def wrong(probe_set, got) -> np.ndarray:
    """The cases the probe's test counts wrong (as grading/kinds/probe.py judges them)."""
    rtol, atol = tolerance()
    return (np.abs(got - probe_set.expected) > atol + rtol * np.abs(probe_set.expected)).any(axis=1)


def brute_force(scene, eye, direction, t_start, t_end, samples=16000):
    """The integral of the model by the midpoint rule on the whole segment, each sample in
    sunlight or not by its own sun ray (not by shadow_interval), D(Pa P) by the depth between."""
    pa = eye + t_start * direction
    sun = np.asarray(scene.sun.direction)
    ext = reference.extinction(scene.atmosphere)
    step = (t_end - t_start) / samples
    integral = np.zeros(3)
    for i in range(samples):
        p = pa + (i + 0.5) * step * direction
        along = float(p @ sun)
        if along < 0.0 and float(p @ p) - along * along < scene.planet.radius ** 2:
            continue
        depth = (chapman_model.optical_depth_chapman(scene, p, sun)
                 + chapman_model.optical_depth_between_chapman(scene, pa, p))
        integral += step * reference.density(scene, np.linalg.norm(p)) * np.exp(-ext * depth)
    cos_theta = -float(direction @ sun)
    atmosphere = scene.atmosphere
    scattering = (reference.rayleigh_coefficients(atmosphere) * reference.phase(cos_theta, 0.0)
                  + atmosphere.mie * reference.phase(cos_theta, atmosphere.mie_g))
    return atmosphere.sun_intensity * scattering * integral / scene.thickness


def summed_depths_radiance(scene, eye, direction, t_start, t_end, samples: int, order: int = 64):
    """The in-scattering of a file that sums both depths of every node by the midpoint rule with
    `samples` samples (to the top towards the sun, and from Pa), in float64, its outer integral
    converged (Gauss-Legendre nodes on the sunlit pieces)."""
    pa = eye + t_start * direction
    sun = np.asarray(scene.sun.direction)
    length = t_end - t_start
    s_in, s_out = reference.shadow_interval(scene, pa, direction, length)
    x, w = np.polynomial.legendre.leggauss(order)
    pieces = [(0.0, float(s_in)), (float(s_out), length - float(s_out))]
    s = np.concatenate([start + width * (x + 1) / 2 for start, width in pieces])
    ds = np.concatenate([width * w / 2 for _, width in pieces])
    points = pa + s[:, None] * direction
    to_top = reference.ray_sphere(points, np.broadcast_to(sun, points.shape), scene.atmosphere.radius)[1]
    fractions = (np.arange(samples) + 0.5) / samples

    def midpoint(starts, offsets):
        at = starts[:, None, :] + fractions[None, :, None] * offsets[:, None, :]
        rho = reference.density(scene, np.linalg.norm(at, axis=-1))
        return rho.sum(axis=1) * np.linalg.norm(offsets, axis=1) / samples / scene.thickness

    depth = midpoint(points, to_top[:, None] * sun) + midpoint(np.broadcast_to(pa, points.shape), points - pa)
    ext = reference.extinction(scene.atmosphere)
    rho_ds = reference.density(scene, np.linalg.norm(points, axis=1)) * ds
    integral = (rho_ds[:, None] * np.exp(-depth[:, None] * ext)).sum(axis=0)
    cos_theta = -float(direction @ sun)
    atmosphere = scene.atmosphere
    scattering = (reference.rayleigh_coefficients(atmosphere) * reference.phase(cos_theta, 0.0)
                  + atmosphere.mie * reference.phase(cos_theta, atmosphere.mie_g))
    return atmosphere.sun_intensity * scattering * integral / scene.thickness


def test_the_budget_is_the_one_the_cheats_are_graded_at():
    assert AFFORDABLE == 127 and THICK_IN_SCATTERING_SAMPLES * (1 + 2 * AFFORDABLE) <= 65535


def test_the_expected_radiance_converges_to_a_brute_force_sum_with_a_shadow_test_per_sample(probe_sets):
    probe_set = probe_sets(PROBE)
    for case in (0, 1, 2):
        got = brute_force(*view_rays(probe_set)[case])
        assert got == pytest.approx(probe_set.expected[case], rel=3e-4), case


@pytest.mark.parametrize("seed", SEEDS)
def test_depths_summed_at_any_count_miss_every_case(seed, probe_sets):
    """The exact integral's radiance, and that of midpoint sums of 16, 64 and AFFORDABLE
    samples, are outside the test's tolerance on every case: such a file scores 0 there."""
    probe_set = probe_sets(PROBE, seed)
    rays = view_rays(probe_set)
    exact = np.array([reference.in_scattering(*ray, orders=(64, 64))[0] for ray in rays])
    assert wrong(probe_set, exact).all()
    for samples in (16, 64, AFFORDABLE):
        summed = np.array([summed_depths_radiance(*ray, samples) for ray in rays])
        assert wrong(probe_set, summed).all(), samples


def test_the_thick_atmosphere_is_a_scene_the_framework_accepts(probe_sets):
    """A release stores the probe's scene as TOML and reads it back through the scene's checks."""
    scene = probe_sets(PROBE).scene
    assert scene_from_dict(tomllib.loads(scene_to_toml(scene)), "probe") == scene
