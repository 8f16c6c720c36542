"""framework/bench/space_frame.py: its variants of precomputed's program from space compile,
draw the same picture as the program the renderer draws, and its table prints a row each."""
from framework.bench import space_frame
from framework.bench.profile import Profiler
from framework.metrics import compare
from framework.scene import preset


def test_every_variant_draws_the_renderers_picture(solution_renderer):
    profiler = Profiler(solution_renderer, (48, 36))
    for name in ("far_away", "from_space"):
        scene = preset(name)
        variants = space_frame.variants_for(profiler, scene)
        assert set(variants) == {"current", "entry decides the ground", "table constants as uniforms",
                                 "K_R as a uniform", "entry and table constants", "all three"}
        current = space_frame.image_of(profiler, variants["current"]).copy()
        assert current.max() > 0.0
        rendered = solution_renderer.render(scene, space_frame.METHOD, 48, 36).hdr
        assert compare(current, rendered, scene.exposure).mean_relative == 0.0
        for label, variant in variants.items():
            error = compare(space_frame.image_of(profiler, variant), current, scene.exposure)
            assert error.mean_relative < 1e-4 and error.non_finite == 0, (name, label, error)


def test_the_run_prints_a_row_per_variant_and_the_floor(capsys):
    assert space_frame.main(["--presets", "far_away", "--size", "32x32", "--error-size", "16x12",
                             "--frames", "1"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith("| far_away |")]
    assert [row.split(" | ")[1] for row in rows] == [
        "current", "entry decides the ground", "table constants as uniforms", "K_R as a uniform",
        "entry and table constants", "all three", "floor"]
