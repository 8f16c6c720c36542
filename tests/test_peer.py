"""The bench's peer (framework/shaders/peer_16x8.glsl through framework/bench/peer.py): the 16 x 8
ray march on the framework's model renders a picture the float64 reference agrees with to a
16-step march's accuracy, with the ground and the planet's shadow handled (its geometry fixed)."""
import numpy as np
import pytest

from framework.bench.peer import PEERS, SPEED_TARGETS, PeerRenderer, Row, regime
from framework.metrics import compare
from framework.scene import Method, preset

SIZE = (64, 48)
# A 16-step march whose view depth runs to each step's far end is first order in the step:
# a few tenths of a percent to a few percent; a model mismatch (units, phase, a missing
# ground or shadow) is tens of percent or more.
PEER_BOUND = 0.03
# With the view depth to the sample the march is second order: within 0.5% where the sky is
# smooth (noon_horizon), and at least five times closer than the first-order march there.
AT_SAMPLE_BOUND = 0.005


@pytest.fixture(scope="module")
def peers(ctx):
    return {variant: PeerRenderer(ctx, variant) for variant in PEERS}


@pytest.fixture(scope="module")
def truths(float64_renders):
    return float64_renders


def _truth(truths, scene_name):
    return truths(preset(scene_name), *SIZE)


@pytest.mark.parametrize("scene_name", ["noon_horizon", "twilight", "from_space"])
def test_peer_is_finite_non_negative_and_near_the_reference(peers, truths, scene_name):
    scene = preset(scene_name)
    image = peers["peer"].render_peer(scene, *SIZE).hdr
    assert np.isfinite(image).all()
    assert (image >= 0.0).all()
    error = compare(image, _truth(truths, scene_name), scene.exposure)
    assert error.mean_relative <= PEER_BOUND, f"{scene_name}: {error}"


def test_view_depth_at_the_sample_is_the_closer_march(peers, truths):
    scene = preset("noon_horizon")
    truth = _truth(truths, "noon_horizon")
    far_end = compare(peers["peer"].render_peer(scene, *SIZE).hdr, truth, scene.exposure).mean_relative
    at_sample = compare(peers["peer, view depth at the sample"].render_peer(scene, *SIZE).hdr, truth,
                        scene.exposure).mean_relative
    assert at_sample <= AT_SAMPLE_BOUND
    assert 5.0 * at_sample <= far_end


def test_the_peer_program_is_its_own(peers, solution_renderer):
    """The peer's program is render.frag with the peer's file, not the slow integral it borrows
    the uniforms of."""
    scene = preset("noon_horizon")
    source = peers["peer"].programs.scene_source(scene, Method("slow", 16, 8), 1.0).text
    assert "in_scattering_peer" in source
    assert "#define METHOD_SLOW" not in source
    assert source != solution_renderer.programs.scene_source(scene, Method("slow", 16, 8), 1.0).text


def test_a_camera_at_the_top_or_above_is_judged_from_space():
    assert regime(preset("top_of_atmosphere")) == "space"
    assert regime(preset("far_away")) == "space"
    assert regime(preset("noon_horizon")) == "ground"
    assert regime(preset("grazing")) == "ground"


def test_a_row_holds_at_its_regimes_speed_up_only():
    method = Method("precomputed")
    ground = Row("peer", "noon_horizon", "ground", 0.01, 50.0, method, 0.001, 50.0 / 4.9, {})
    space = Row("peer", "from_space", "space", 0.01, 50.0, method, 0.001, 50.0 / 4.9, {})
    none = Row("peer", "twilight", "ground", 0.01, 50.0, None, float("nan"), float("nan"), {})
    assert SPEED_TARGETS == {"ground": 5.0, "space": 3.5}
    assert not ground.holds
    assert space.holds
    assert not none.holds
