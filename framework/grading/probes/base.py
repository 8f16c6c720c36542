"""The probe set, the registry of probes and how a release stores a probe set.

A probe is a function of a random generator that returns a ProbeSet: the GLSL that calls the
function under test, its cases and their expected float64 values. make_probe seeds the
generator with the probe's name and the course seed, which the caller passes in: 0 in the
staff's repository and the student release (whose students see the cases), a number of its own
in each Gradescope archive (course/gradescope.py), so that the cases graded there cannot be read
out of the release and answered from a table.
"""
from __future__ import annotations

import dataclasses
import json
import tomllib
import zlib
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ...scene import Scene, preset, scene_from_dict, scene_to_toml


@dataclass
class ProbeSet:
    includes: list[str]            # GLSL files the probe needs (the assignment's, at least)
    body: str                      # GLSL reading in0..in3 and writing `result`
    inputs: list[np.ndarray]       # (n, 4) arrays
    expected: np.ndarray           # (n, k) float64: the first k components of `result`
    calls: list[str]               # each case as a call a student can read
    scene: Scene = field(default_factory=lambda: preset("noon_horizon"))   # uniforms
    needs_table: bool = False      # bind the optical-depth table (LUT probes)
    light_samples: int = 0         # M for in-scattering probes (u_light_samples)
    scale: np.ndarray | None = None   # (n,) per-case unit of error (e.g. the sphere's radius)
    scale_name: str = ""              # the unit of the absolute tolerance in words (the probe's declared unit)
    # Metamorphic probes change what the method reads and expect its answer to follow:
    table_scene: Scene | None = None  # whose optical-depth table is bound (None: `scene`'s)
    note: str = ""                    # said when the probe fails, before the hint
    scale_fit: tuple[float, ...] | None = None   # u_scale_fit other than the scene's
    # Sample counts to run the body with ("{samples}" in it): the answers must converge
    # towards `expected` as a quadrature does, not be the same at every count (the probe's
    # declared ladder, LADDERS, filled in by make_probe).
    sample_ladder: tuple[int, ...] = ()
    # The bound table's depths times table_factor(table_field, h, mu) at each texel: a table
    # that no exponential atmosphere has (with_other_table); () leaves the table as it is.
    table_field: tuple[float, ...] = ()
    # The answers are the near and far roots of a ray and a sphere (t0 <= t1): a pair that is
    # right the other way round is told as swapped roots.
    roots: bool = False
    # Cases on another world than the course's (cases.another_world): the expected values with
    # one of its constants set back to the course's, keyed by that constant as a message names
    # it (cases.course_expectations). Answers that match one wrote the course's number in.
    course_expected: dict[str, np.ndarray] = field(default_factory=dict)
    # Where the probe fails, the same cases asked another way, keyed by the PROBE_EVIDENCE name
    # they show where most wrong cases come out right there (body, inputs): the camera moved to
    # Pa (eye_at_pa), the sample counts raised (follows_counts).
    rechecks: dict[str, tuple[str, list[np.ndarray]]] = field(default_factory=dict)
    # The expected values with one known mistake made (its float64 model), keyed by the
    # PROBE_EVIDENCE name shown where MOST of the wrong answers match them (feedback.MISTAKES
    # words the mistake and its fix).
    mistake_expected: dict[str, np.ndarray] = field(default_factory=dict)
    # The exponent the answers are the exp of, in the handout's words ("-h / H0": a density):
    # where its logarithms share a constant factor the message names it (diagnosis.exponent_causes).
    exponent: str = ""


PROBES: dict[str, Callable[[np.random.Generator], ProbeSet]] = {}
# The sample counts of a convergence probe (its body's "{samples}"), declared with the probe,
# @probe(ladder=(2, 8)): make_probe gives its set this ladder, which the grader runs
# (kinds/convergence.py), and the handout's table of tests says what its test allows from the
# same declaration (course/handout_tests.py).
LADDERS: dict[str, tuple[int, ...]] = {}
# The unit of a probe's absolute tolerance where its answers are measured in one (with a per-case
# scale, the scale's: "radii"), declared with the probe, @probe(unit="radii"): make_probe gives
# its set this scale_name, which its messages say, and the handout's table of tests says it too.
UNITS: dict[str, str] = {}


def probe(function: Callable[[np.random.Generator], ProbeSet] | None = None, *, ladder: tuple[int, ...] = (),
          unit: str = ""):
    """Register a probe, `@probe`, or a convergence probe with its sample counts, `@probe(ladder=(2, 8))`,
    or a probe whose tolerance has a unit, `@probe(unit="radii")`."""
    def register(function):
        PROBES[function.__name__] = function
        if ladder:
            LADDERS[function.__name__] = tuple(ladder)
        if unit:
            UNITS[function.__name__] = unit
        return function
    return register if function is None else register(function)


def make_probe(name: str, seed: int = 0) -> ProbeSet:
    """The probe `name`'s cases drawn under the course seed `seed`, with their expected values
    (and its declared ladder and unit)."""
    name_seed = zlib.crc32(name.encode())
    probe_set = PROBES[name](np.random.default_rng([name_seed, seed] if seed else name_seed))
    declared = {"sample_ladder": LADDERS.get(name), "scale_name": UNITS.get(name)}
    return dataclasses.replace(probe_set, **{key: value for key, value in declared.items() if value})


def probe_arrays(probe_set: ProbeSet) -> dict[str, np.ndarray]:
    """A probe set as arrays and one JSON string, as a student release stores it."""
    meta = {"includes": probe_set.includes, "body": probe_set.body, "calls": probe_set.calls,
            "scene": scene_to_toml(probe_set.scene), "needs_table": probe_set.needs_table,
            "light_samples": probe_set.light_samples, "scale_name": probe_set.scale_name,
            "table_scene": None if probe_set.table_scene is None else scene_to_toml(probe_set.table_scene),
            "note": probe_set.note, "scale_fit": probe_set.scale_fit, "sample_ladder": probe_set.sample_ladder,
            "table_field": probe_set.table_field, "roots": probe_set.roots, "inputs": len(probe_set.inputs),
            "course_constants": list(probe_set.course_expected),
            "rechecks": {name: [body, len(inputs)] for name, (body, inputs) in probe_set.rechecks.items()},
            "mistakes": list(probe_set.mistake_expected), "exponent": probe_set.exponent}
    arrays = {f"input{i}": a for i, a in enumerate(probe_set.inputs)}
    arrays.update({f"course_expected{i}": a for i, a in enumerate(probe_set.course_expected.values())})
    arrays.update({f"recheck{i}_{j}": a for i, (_, inputs) in enumerate(probe_set.rechecks.values())
                   for j, a in enumerate(inputs)})
    arrays.update({f"mistake_expected{i}": a for i, a in enumerate(probe_set.mistake_expected.values())})
    arrays.update(expected=probe_set.expected, meta=np.array(json.dumps(meta)))
    if probe_set.scale is not None:
        arrays["scale"] = probe_set.scale
    return arrays


def probe_from_arrays(data) -> ProbeSet:
    meta = json.loads(str(data["meta"]))

    def scene(text):
        return None if text is None else scene_from_dict(tomllib.loads(text), "stored probe")
    return ProbeSet(meta["includes"], meta["body"], [data[f"input{i}"] for i in range(meta["inputs"])],
                    data["expected"], meta["calls"], scene(meta["scene"]), meta["needs_table"],
                    meta["light_samples"], data["scale"] if "scale" in data else None, meta["scale_name"],
                    scene(meta["table_scene"]), meta["note"],
                    None if meta["scale_fit"] is None else tuple(meta["scale_fit"]), tuple(meta["sample_ladder"]),
                    tuple(meta.get("table_field", ())), meta.get("roots", False),
                    {name: data[f"course_expected{i}"] for i, name in enumerate(meta.get("course_constants", []))},
                    {name: (body, [data[f"recheck{i}_{j}"] for j in range(count)])
                     for i, (name, (body, count)) in enumerate(meta.get("rechecks", {}).items())},
                    {name: data[f"mistake_expected{i}"] for i, name in enumerate(meta.get("mistakes", []))},
                    meta.get("exponent", ""))



def fmt(values) -> str:
    values = np.atleast_1d(np.asarray(values, dtype=np.float64))
    text = ", ".join(f"{v:.6g}" for v in values)
    return f"({text})" if len(values) > 1 else text


def rows(*columns) -> np.ndarray:
    """Pack columns (each (n,) or (n, k)) into an (n, 4) input array, zero padded."""
    parts = [np.asarray(c, dtype=np.float64).reshape(len(c), -1) for c in columns]
    packed = np.concatenate(parts, axis=1)
    return np.pad(packed, ((0, 0), (0, 4 - packed.shape[1])))

