"""What a test kind runs with: one assignment of one submission, its programs and the data
its tests compare with (built by the worker, read by every kind's run())."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import moderngl

from ...lut import scaled_table, table_grid
from ...probe import Prober
from ...renderer import Renderer
from ..expected import ExpectedSource
from ..probes import ProbeSet, table_factor
from ..spec import AssignmentSpec, TestSpec


@dataclass
class GradingContext:
    spec: AssignmentSpec
    probe_seed: int             # the seed the probes' cases are drawn with (Course.probe_seed; 0 in a release)
    scene_seed: int             # the course seed the scene tests' views are drawn with (0 in a release)
    ctx: moderngl.Context
    student: Renderer           # the student's file over the reference (or their earlier files)
    expected: object            # expected.LiveExpected or StoredExpected
    source: ExpectedSource
    prober: Prober
    images: Path | None         # where a failing scene test's pictures go, if anywhere
    # Whether a probe test of this assignment has failed so far (the worker runs the spec's
    # tests in order): a scene test's loop-budget note needs probes that pass.
    probes_failed: bool = False
    # Whether a failing probe measured its function's loops cut short by llvmpipe's loop budget
    # (kinds/probe.COUNT_SPARE_PASSES): a scene test's loop-budget note then needs no passing probes.
    loops_cut: bool = False
    _probes: dict[str, ProbeSet] = field(default_factory=dict)
    _grown_tables: dict[tuple, moderngl.Texture] = field(default_factory=dict)

    def probe_set(self, test: TestSpec) -> ProbeSet:
        """The cases of a probe test under the probes' seed, drawn once."""
        if test.probe not in self._probes:
            self._probes[test.probe] = self.source.probe(test.probe, self.probe_seed)
        return self._probes[test.probe]

    def grown_table(self, table: moderngl.Texture, field: tuple[float, ...]) -> moderngl.Texture:
        """The optical-depth table with each texel's depth times table_factor(field, h, mu) at
        its altitude h = i / (width - 1) and cosine mu = 2 j / (height - 1) - 1
        (optical_depth_table.glsl); the table itself for an empty field."""
        if not field:
            return table
        key = (table.glo, field)
        if key not in self._grown_tables:
            self._grown_tables[key] = scaled_table(self.ctx, table, table_factor(field, *table_grid(table.size)))
        return self._grown_tables[key]
