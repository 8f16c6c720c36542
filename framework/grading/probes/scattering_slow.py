"""Probes of assignment 4, the slow integral (solutions/scattering_slow.glsl): the phase
function, the density, the optical depths by the midpoint sum and the nested sums of the
in-scattering, against the float64 reference; the nested sums also at unequal counts in both
orders (view_samples != light_samples), so that swapped counts lose points."""
from __future__ import annotations

import dataclasses

import numpy as np

from ... import reference
from ...scene import preset
from .base import ProbeSet, fmt, probe, rows
from .cases import (LEVEL_ALTITUDES, LOW_SUN_DEG, hits_planet, in_scattering_on_rays, in_scattering_probe,
                    level_rays_under_a_low_sun, near_a_tangent, paths_to_top, segments_in_air, unit_vectors,
                    with_counts_raised)

SLOW = ["scattering_slow.glsl"]


def phase_probe(cos_theta, g) -> ProbeSet:
    calls = [f"phase(cos_theta={c:.6g}, g={gg:g})" for c, gg in zip(cos_theta, g)]
    return ProbeSet(SLOW, "result.x = phase(in0.x, in0.y);",
                    [rows(cos_theta, g)], reference.phase(cos_theta, g)[:, None], calls)


@probe
def phase_function(rng):
    """F(theta, g) for Rayleigh (g = 0, with straight back, straight ahead and across among
    its cosines) and Mie (g near -0.5, -0.75, -0.9 and -0.99, and positive g near 0.5 and 0.75)."""
    g = np.repeat([0.0, *rng.uniform([-0.55, -0.8, -0.92, -0.99, 0.45, 0.7], [-0.5, -0.7, -0.88, -0.985, 0.55, 0.8])], 16)
    cos_theta = np.concatenate([[-1.0, 1.0, 0.0], rng.uniform(-1, 1, len(g) - 3)])
    return phase_probe(cos_theta, g)


@probe
def phase_near_g_minus_one(rng):
    """F near its peak for g within 1e-3 and 1e-4 of -1, where 1 + g^2 - 2 g cos cancels in
    float32: at cos = -1, at cosines 1e-5 to 0.1 from it, and at 0 and 1."""
    cases = []
    for digits in (3.0, 4.0):
        g = -1.0 + 10.0 ** -rng.uniform(digits, digits + 0.15)
        near = -1.0 + 10.0 ** -rng.uniform([5.0, 4.0, 3.0, 2.0, 1.0], [5.1, 4.1, 3.1, 2.1, 1.1])
        cases += [(g, c) for c in (-1.0, *near, 0.0, 1.0)]
    g, cos_theta = (np.array([c[i] for c in cases]) for i in range(2))
    return phase_probe(cos_theta, g)


@probe
def density_profile(rng):
    """rho(h) = exp(-h / H0) over altitudes below, inside and above the atmosphere, the ground
    (h = 0), the top (h = 1) and one below the ground among them (random ones were all above it
    in 1 seed of 11)."""
    h = np.concatenate([[0.0, 1.0, rng.uniform(0.2, 0.3), rng.uniform(-0.1, -0.01)], rng.uniform(-0.1, 1.5, 36)])
    calls = [f"density(h={v:.6g})" for v in h]
    scene = preset("noon_horizon")
    return ProbeSet(SLOW, "result.x = density(in0.x);", [rows(h)],
                    np.exp(-h / scene.atmosphere.scale_height)[:, None], calls, scene, exponent="-h / H0")


@probe
def optical_depth_slow_segments(rng):
    """D(a b) by the student's sum with 512 samples, against Gauss-Legendre in float64."""
    scene = preset("noon_horizon")
    a, u, length = segments_in_air(rng, scene, 60)
    b = a + u * length[:, None]
    samples = np.full(len(a), 512.0)
    calls = [f"optical_depth_slow(a={fmt(p)}, b={fmt(q)}, samples=512)" for p, q in zip(a, b)]
    expected = reference.optical_depth(scene, a, u, length, order=96)[:, None]
    return ProbeSet(SLOW, "result.x = optical_depth_slow(in0.xyz, in1.xyz, int(in1.w));",
                    [rows(a), rows(b, samples)], expected, calls, scene)



@probe
def optical_depth_to_sun_slow_paths(rng):
    """D(P Pc) from points in the air towards suns that the planet does not hide."""
    return paths_to_top(rng, "optical_depth_to_sun_slow", SLOW, 60, ", 512")



@probe
def in_scattering_slow_sunlit(rng):
    return in_scattering_probe(rng, "in_scattering_slow", False, "radiance", SLOW, 128, 128)


@probe
def in_scattering_slow_shadowed(rng):
    return in_scattering_probe(rng, "in_scattering_slow", True, "radiance", SLOW, 128, 128)


# How far (fraction of T) the rays beyond the terminator keep from the shadow's cylinder, so
# that float32 and float64 agree on every sample's sunlight; and the least share of each
# segment that lies in the night half-space.
CYLINDER_MARGIN = 0.02
NIGHT_SHARE = 0.5


def sunlit_rays_beyond_the_terminator(rng, scene, n: int):
    """View segments in sunlight all along, at least NIGHT_SHARE of each behind the terminator
    (P.sun < 0): the air beside the shadow's cylinder, which the planet hides from nothing.
    The cameras are in the air (Pa is the eye: no mistake about Pa shows here), in that air
    and behind it along the ray by turns (rows as cases.view_rays gives them)."""
    inner, outer, thickness = scene.planet.radius, scene.atmosphere.radius, scene.thickness
    cameras, dirs, suns, starts, ends = [], [], [], [], []
    while len(cameras) < n:
        sun = unit_vectors(rng, 1)[0]
        across = unit_vectors(rng, 1)[0]
        across -= np.dot(across, sun) * sun
        across /= np.linalg.norm(across)
        off_axis = rng.uniform(inner + 2 * CYLINDER_MARGIN * thickness, outer - 0.05 * thickness)
        behind = rng.uniform(0.05, 0.95) * np.sqrt(outer ** 2 - off_axis ** 2)
        point = off_axis * across - behind * sun
        d = unit_vectors(rng, 1)[0]
        behind_the_eye = reference.ray_sphere(point, -d, outer)[1]
        if hits_planet(scene, point, -d):
            behind_the_eye = min(behind_the_eye, reference.ray_sphere(point, -d, inner)[0])
        eye = point - (len(cameras) % 2) * rng.uniform(0.0, 0.9) * behind_the_eye * d
        if near_a_tangent(scene, eye, d):
            continue
        t_start, t_end = 0.0, reference.ray_sphere(eye, d, outer)[1]
        if hits_planet(scene, eye, d):
            t_end = max(reference.ray_sphere(eye, d, inner)[0], 0.0)
        length = t_end - t_start
        s_in, s_out = reference.shadow_interval(scene.with_sun(sun), eye + t_start * d, d, length)
        samples = eye + (t_start + (np.arange(512) + 0.5) / 512 * length)[:, None] * d
        along = samples @ sun
        off_axis = np.linalg.norm(samples - along[:, None] * sun, axis=1)
        near_the_cylinder = (along < 0.0) & (off_axis < inner + CYLINDER_MARGIN * thickness)
        if (s_out > s_in or near_the_cylinder.any() or length < 0.05 * thickness
                or np.mean(along < 0.0) < NIGHT_SHARE):
            continue
        cameras.append(eye), dirs.append(d), suns.append(sun), starts.append(t_start), ends.append(t_end)
    return np.array(cameras), np.array(dirs), np.array(suns), np.array(starts), np.array(ends)


@probe
def in_scattering_slow_beyond_the_terminator(rng):
    """Sunlit rays from cameras in the air through the air behind the terminator, beside the
    shadow's cylinder (sunlit_rays_beyond_the_terminator)."""
    scene = preset("noon_horizon")
    rays = sunlit_rays_beyond_the_terminator(rng, scene, 40)
    return in_scattering_on_rays(scene, rays, "in_scattering_slow", "radiance", SLOW, 128, 128)


@probe
def in_scattering_slow_towards_and_away_from_the_sun(rng):
    return in_scattering_probe(rng, "in_scattering_slow", False, "radiance", SLOW, 128, 128,
                               aligned=True)


@probe
def in_scattering_slow_limb(rng):
    return in_scattering_probe(rng, "in_scattering_slow", False, "radiance", SLOW, 128, 128,
                               limb=True)


@probe(ladder=(2, 8))
def in_scattering_slow_follows_its_samples(rng):
    """Sunlit rays at N = M = 2 and N = M = 8 against the converged float64 integral."""
    probe_set = in_scattering_probe(rng, "in_scattering_slow", False, "radiance", SLOW, 0)
    body = probe_set.body.replace("in2.xyz, 0, view_transmittance", "in2.xyz, {samples}, {samples}, view_transmittance")
    return dataclasses.replace(probe_set, body=body)


@probe
def in_scattering_slow_transmittance(rng):
    return in_scattering_probe(rng, "in_scattering_slow", False, "transmittance", SLOW, 128, 128)



# The nested sums at unequal counts, in both orders: a file that swaps view_samples and
# light_samples (or uses one count for both) runs the weak sum with the few samples the other
# was given, and misses. Each probe's rays make the sum with the many samples the one whose
# error would show: with N = 64 and M = 8, sunlit rays of every kind, where the outer sum along
# the view needs its samples; with N = 2 and M = 64, short level segments under a low sun
# (level_rays_under_a_low_sun), where two outer samples are exact and the inner sums are not.
MORE_VIEW_SAMPLES = (64, 8)
MORE_LIGHT_SAMPLES = (2, 64)


@probe
def in_scattering_slow_more_view_than_light_samples(rng):
    """Sunlit rays from the ground, the air and space at N = 64, M = 8."""
    return with_counts_raised(in_scattering_probe(rng, "in_scattering_slow", False, "radiance", SLOW,
                                                  *MORE_VIEW_SAMPLES), *MORE_VIEW_SAMPLES)


@probe
def in_scattering_slow_more_light_than_view_samples(rng):
    """Short level segments 0.02 to 0.1 T up under a sun 2 to 10 degrees high at N = 2, M = 64."""
    scene = preset("noon_horizon")
    rays = level_rays_under_a_low_sun(rng, scene, 40, LEVEL_ALTITUDES, LOW_SUN_DEG)
    return with_counts_raised(in_scattering_on_rays(scene, rays, "in_scattering_slow", "radiance", SLOW,
                                                    *MORE_LIGHT_SAMPLES), *MORE_LIGHT_SAMPLES)
