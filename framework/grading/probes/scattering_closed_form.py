"""Probes of assignment 6, O'Neil's closed form (solutions/scattering_closed_form.glsl),
against the float64 model of the approximation (grading/closed_form.py), which the staff's
repository has and a student release does not: there these probes come stored (expected.py)."""
from __future__ import annotations

import dataclasses

import numpy as np

from ...scene import preset
from .base import ProbeSet, fmt, probe, rows
from .cases import between_probe, in_scattering_probe, points_in_air, unit_vectors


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


@probe
def in_scattering_closed_form_sunlit(rng):
    return with_unclamped_view_depth(in_scattering_probe(rng, "in_scattering_closed_form", False, "radiance", CLOSED,
                                                         512, model=closed_form().in_scattering))


@probe
def in_scattering_closed_form_twilight(rng):
    return with_unclamped_view_depth(in_scattering_probe(rng, "in_scattering_closed_form", True, "radiance", CLOSED,
                                                         512, model=closed_form().in_scattering))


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
    probe_set = in_scattering_probe(rng, "in_scattering_closed_form", False, "radiance", CLOSED, 512, model=model)
    return dataclasses.replace(with_unclamped_view_depth(probe_set, PERTURBED_SCALE_FIT), scale_fit=PERTURBED_SCALE_FIT)


@probe
def in_scattering_closed_form_limb(rng):
    return with_unclamped_view_depth(in_scattering_probe(rng, "in_scattering_closed_form", False, "radiance", CLOSED,
                                                         512, model=closed_form().in_scattering, limb=True))


@probe
def in_scattering_closed_form_transmittance(rng):
    return in_scattering_probe(rng, "in_scattering_closed_form", False, "transmittance", CLOSED, 512,
                               model=closed_form().in_scattering)



