"""Probes of assignment 6, O'Neil's closed form (solutions/scattering_closed_form.glsl),
against the float64 model of the approximation (grading/closed_form.py), which the staff's
repository has and a student release does not: there these probes come stored (expected.py)."""
from __future__ import annotations

import dataclasses

import numpy as np

from ...scene import preset
from .base import ProbeSet, fmt, probe, rows
from .cases import (between_probe, in_scattering_on_rays, in_scattering_probe, rays_past_the_planet,
                    points_in_air, unit_vectors, view_rays)


def closed_form():
    """O'Neil's closed form in float64 (grading/closed_form.py), imported where a probe needs it."""
    from .. import closed_form as model
    return model


CLOSED = ["scattering_closed_form.glsl"]

def with_unclamped_view_depth(probe_set: ProbeSet, coefficients=None) -> ProbeSet:
    """An in-scattering probe (radiance) that knows the answers of a file whose depth back to
    Pa is not clamped at 0, on its own cases (rows eye and t_start, dir and t_end, sun)."""
    fit = {} if coefficients is None else {"coefficients": coefficients}
    eye, t_start = probe_set.inputs[0][:, :3], probe_set.inputs[0][:, 3]
    direction, t_end, sun = probe_set.inputs[1][:, :3], probe_set.inputs[1][:, 3], probe_set.inputs[2][:, :3]
    unclamped = np.array([closed_form().in_scattering(probe_set.scene.with_sun(s), e, d, a, b, view_depth_clamped=False,
                                                      **fit)[0]
                          for e, d, a, b, s in zip(eye, direction, t_start, t_end, sun)])
    return dataclasses.replace(probe_set, mistake_expected={"unclamped_view_depth": unclamped})


@probe
def scale_function(rng):
    """scale(cos) over O'Neil's fitted range (0..90 degrees) and beyond it: straight up (cos = 1),
    horizontal (0) and straight down (-1) among the cases."""
    scene = preset("noon_horizon")
    cos_angle = np.concatenate([[1.0, 0.0, -1.0, rng.uniform(0.3, 0.7)], rng.uniform(-1, 1, 60)])
    calls = [f"scale(cos_angle={c:.6g})" for c in cos_angle]
    return ProbeSet(CLOSED, "result.x = scale(in0.x);", [rows(cos_angle)],
                    closed_form().scale(scene, cos_angle)[:, None], calls, scene)


@probe
def optical_depth_closed_form_paths(rng):
    """rho(h) scale(mu) at random points and directions (above the local horizon)."""
    scene = preset("noon_horizon")
    p = points_in_air(rng, scene, 80)
    u = unit_vectors(rng, 80)
    mu = np.sum(p * u, axis=1) / np.linalg.norm(p, axis=1)
    u = np.where((mu < 0)[:, None], u - 2 * (mu[:, None] * p / np.linalg.norm(p, axis=1, keepdims=True)), u)
    calls = [f"optical_depth_closed_form(p={fmt(a)}, dir={fmt(b)})" for a, b in zip(p, u)]
    return ProbeSet(CLOSED, "result.x = optical_depth_closed_form(in0.xyz, in1.xyz);", [rows(p), rows(u)],
                    closed_form().optical_depth(scene, p, u)[:, None], calls, scene)


@probe
def optical_depth_between_closed_form_upwards(rng):
    return between_probe(rng, "optical_depth_between_closed_form", CLOSED, False, closed_form().optical_depth_between)


@probe
def optical_depth_between_closed_form_towards_ground(rng):
    return between_probe(rng, "optical_depth_between_closed_form", CLOSED, True, closed_form().optical_depth_between)


# Rays on which a depth back to Pa left unclamped (a difference of two fitted depths below 0) is
# at least this many tolerances (1e-5 + 1e-3 |expected|) off the closed form's radiance.
TELLS_THE_CLAMP = 10.0


def rays_that_tell_the_clamp(rng, scene, n: int, shadowed: bool, coefficients=None):
    """n rays past the planet (cases.rays_past_the_planet) on which the closed form with scale()'s
    `coefficients` (O'Neil's by default) and its depth back to Pa unclamped is TELLS_THE_CLAMP
    tolerances off: where the clamp matters. Random rays rarely are: of the twilight probe's 40,
    0 or 1 under seeds 0-7 (none under 2 and 4); of those of the sunlit probe that follows
    another scale(), none under 1, 2, 5, 6 and 7. About 3 in 4 candidates here are."""
    fit = {} if coefficients is None else {"coefficients": coefficients}

    def tells(lit, eye, d, t_end):
        clamped = closed_form().in_scattering(lit, eye, d, 0.0, t_end, **fit)[0]
        unclamped = closed_form().in_scattering(lit, eye, d, 0.0, t_end, view_depth_clamped=False, **fit)[0]
        return np.any(np.abs(unclamped - clamped) > TELLS_THE_CLAMP * (1e-5 + 1e-3 * np.abs(clamped)))
    return rays_past_the_planet(rng, scene, n, shadowed, tells)


def rays_with_two_that_tell_the_clamp(rng, scene, shadowed: bool, coefficients=None):
    """40 rays: 38 of view_rays, then two of rays_that_tell_the_clamp."""
    return [np.concatenate(parts) for parts in zip(view_rays(rng, scene, 38, shadowed),
                                                  rays_that_tell_the_clamp(rng, scene, 2, shadowed, coefficients))]


def in_scattering_closed_form_probe(rng, shadowed: bool) -> ProbeSet:
    """Rays in sunlight or through the planet's shadow, the last two of them rays that tell the
    clamp of the depth back to Pa."""
    scene = preset("noon_horizon")
    rays = rays_with_two_that_tell_the_clamp(rng, scene, shadowed)
    return with_unclamped_view_depth(in_scattering_on_rays(scene, rays, "in_scattering_closed_form", "radiance",
                                                           CLOSED, 512, model=closed_form().in_scattering))


@probe
def in_scattering_closed_form_sunlit(rng):
    return in_scattering_closed_form_probe(rng, shadowed=False)


@probe
def in_scattering_closed_form_twilight(rng):
    return in_scattering_closed_form_probe(rng, shadowed=True)


# scale() coefficients other than O'Neil's (his c0 raised by 0.3, c2 lowered by 10%): a
# closed form built on scale() follows them, one that integrates the depths does not.
PERTURBED_SCALE_FIT = (0.3 - 0.00287, 0.459, 0.9 * 3.83, -6.80, 5.25)


@probe
def optical_depth_closed_form_follows_scale(rng):
    probe_set = optical_depth_closed_form_paths(rng)
    p, u = probe_set.inputs[0][:, :3], probe_set.inputs[1][:, :3]
    expected = closed_form().optical_depth(probe_set.scene, p, u, PERTURBED_SCALE_FIT)[:, None]
    return dataclasses.replace(probe_set, expected=expected, scale_fit=PERTURBED_SCALE_FIT)


@probe
def in_scattering_closed_form_follows_scale(rng):
    def model(scene, *ray):
        return closed_form().in_scattering(scene, *ray, coefficients=PERTURBED_SCALE_FIT)
    scene = preset("noon_horizon")
    rays = rays_with_two_that_tell_the_clamp(rng, scene, False, PERTURBED_SCALE_FIT)
    probe_set = in_scattering_on_rays(scene, rays, "in_scattering_closed_form", "radiance", CLOSED, 512, model=model)
    return dataclasses.replace(with_unclamped_view_depth(probe_set, PERTURBED_SCALE_FIT), scale_fit=PERTURBED_SCALE_FIT)


@probe
def in_scattering_closed_form_limb(rng):
    return with_unclamped_view_depth(in_scattering_probe(rng, "in_scattering_closed_form", False, "radiance", CLOSED,
                                                         512, model=closed_form().in_scattering, limb=True))


@probe
def in_scattering_closed_form_transmittance(rng):
    return in_scattering_probe(rng, "in_scattering_closed_form", False, "transmittance", CLOSED, 512,
                               model=closed_form().in_scattering)



