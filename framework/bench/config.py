"""What the benchmark measures: the presets, the sweep of methods and sample counts, sizes."""
from __future__ import annotations

from dataclasses import dataclass, field

from ..methods import COURSE_METHODS, method_info
from ..methods import names as method_names
from ..scene import Method, preset_names

PRESETS = ("noon_horizon", "sunset", "into_the_sun", "from_space", "grazing", "real_earth")

# Curves of the speed/accuracy picture: the course's methods (the closed form with O'Neil's
# and with the fitted scale()), then the framework's own methods of the registry.
CURVES = ("slow", "lut", "closed", "closed-fitted") + tuple(
    n for n in method_names() if n not in COURSE_METHODS)


def curve_of(method: Method) -> str:
    return "closed-fitted" if method.name == "closed" and method.scale_fit == "fitted" else method.name


@dataclass(frozen=True)
class Sweep:
    slow: tuple[tuple[int, int], ...]                       # (N, M)
    lut: tuple[tuple[int, tuple[int, int]], ...]            # (N, table size)
    closed: tuple[int, ...]                                 # N

    def methods(self, release: bool = False) -> list[Method]:
        """Every configuration, of the methods this copy has (a student `release` has no
        staff-only one)."""
        methods = [Method("slow", n, m) for n, m in self.slow]
        methods += [Method("lut", n, 16, table) for n, table in self.lut]
        methods += [Method("closed", n, 16, scale_fit=fit) for fit in ("oneil", "fitted")
                    for n in self.closed]
        for name in method_names(release):
            if name not in COURSE_METHODS:
                methods += self.own(name)
        return methods

    def own(self, name: str) -> list[Method]:
        """A framework method's configurations, on the grid of the course method it refines:
        (N, M) of the slow integral, (N, table) of the LUT, N of the closed form. The
        precomputed table's frame does not depend on N: its D(h, mu) table sizes only."""
        info = method_info(name)
        if info.light_samples:
            return [Method(name, n, m) for n, m in self.slow]
        if name == "precomputed":
            return [Method(name, 16, 16, t) for t in dict.fromkeys(t for _, t in self.lut)]
        if info.needs_table:
            return [Method(name, n, 16, t) for n, t in self.lut]
        return [Method(name, n, 16) for n in self.closed]


def _grid(views, tables):
    return tuple((n, t) for n in views for t in tables)


@dataclass(frozen=True)
class BenchPlan:
    """Everything one run measures; `full()` and `quick()` are the two standard plans."""
    name: str
    presets: tuple[str, ...]
    size: tuple[int, int]                        # the sweep's image size
    sweep: Sweep
    warmup: int
    frames: int
    headline_size: tuple[int, int]               # where "closed and LUT >= 3x faster" is checked
    headline_samples: int
    scaling_sizes: tuple[tuple[int, int], ...]   # time against image size (N = M = 16)
    scaling_views: tuple[int, ...]               # time against N (at `size`)
    validity_altitudes: tuple[float, ...]        # camera altitude, fraction of T
    validity_rows: int                           # view directions per 60-degree camera
    validity_samples: int
    scale_fit_size: tuple[int, int]
    scale_fit_scenes: tuple[str, ...]
    scale_fit_heights: tuple[float, ...]
    target_error: float = 0.01                   # "equal error": 1% mean relative error
    strict_error: float = 0.001                  # and a stricter one, for reference-quality use
    sections: tuple[str, ...] = field(default=("sweep", "headline", "scaling", "specialisation",
                                               "validity", "scale_fit", "methods"))
    # The section of every method of framework/methods.py (bench/own_methods.py).
    methods: tuple[str, ...] = field(default_factory=method_names)
    # A plan for a student release (Course.release): its renders draw the student's files, and
    # nothing it measures is a staff-only method, whose shaders the release leaves out.
    release: bool = False
    methods_presets: tuple[str, ...] = field(default_factory=lambda: tuple(preset_names()))
    methods_size: tuple[int, int] = (256, 256)
    methods_samples: int = 16

    @classmethod
    def full(cls, release: bool = False) -> "BenchPlan":
        powers = (2, 4, 8, 16, 32, 64)
        return cls(
            name="full", presets=PRESETS, size=(256, 192), release=release, methods=method_names(release),
            sweep=Sweep(slow=tuple((n, m) for n in powers for m in powers),
                        lut=_grid(powers, ((16, 64), (32, 128), (64, 256), (128, 512))),
                        closed=(1, 2, 4, 8, 16, 32, 64, 128)),
            warmup=1, frames=7, headline_size=(512, 512), headline_samples=16,
            scaling_sizes=((128, 96), (256, 192), (512, 384), (1024, 768)),
            scaling_views=(8, 16, 32, 64, 128),
            validity_altitudes=(0.0, 0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9,
                                0.99, 1.0, 1.1, 1.5, 2.0, 3.0, 5.0, 10.0, 20.0),
            validity_rows=96, validity_samples=64,
            scale_fit_size=(128, 96), scale_fit_scenes=("noon_horizon", "sunset", "from_space"),
            scale_fit_heights=(0.1, 0.25, 0.5))

    @classmethod
    def quick(cls, release: bool = False) -> "BenchPlan":
        return cls(
            name="quick", presets=PRESETS, size=(32, 24), release=release, methods=method_names(release),
            sweep=Sweep(slow=((4, 4), (16, 4), (16, 16), (64, 64)),
                        lut=_grid((4, 16, 64), ((16, 64), (64, 256))),
                        closed=(2, 16, 64)),
            warmup=1, frames=2, headline_size=(64, 64), headline_samples=16,
            scaling_sizes=((16, 16), (32, 32), (64, 64)),
            scaling_views=(4, 8, 16),
            validity_altitudes=(0.0, 0.5, 1.0, 2.0),
            validity_rows=8, validity_samples=16,
            scale_fit_size=(32, 24), scale_fit_scenes=("noon_horizon",),
            scale_fit_heights=(0.25,), methods_size=(32, 24),
            methods_presets=("twilight", "terminator", "from_space", "real_earth"))
