"""The record the first three assignments' scene tests draw on adds no error of its own."""
import numpy as np
import pytest

from framework import reference as float64
from framework.gl_context import create_context
from framework.grading.spec import load_spec, load_specs
from framework.grading.standins import render_record, render_standin
from framework.metrics import RADIANCE_FLOOR
from framework.renderer import Renderer
from framework.scene import Method, preset


@pytest.fixture(scope="module")
def reference():
    ctx = create_context()
    yield Renderer(ctx)
    ctx.release()


@pytest.mark.parametrize("assignment", sorted(n for n, s in load_specs().items() if s.standin))
@pytest.mark.parametrize("name, size", [("from_space", (64, 48)), ("grazing", (64, 48)),
                                        ("top_of_atmosphere", (48, 64)), ("noon_horizon", (40, 30))])
def test_the_stand_in_with_the_reference_is_the_reference_render(reference, assignment, name, size):
    scene, method = preset(name), Method("slow", 8, 8)
    records = render_record(reference, scene, method, *size)
    through_record = render_standin(reference, load_spec(assignment).standin, records, scene, method, *size)
    rendered = reference.render(scene, method, *size).hdr
    relative = np.abs(through_record - rendered) / np.maximum(np.abs(rendered), RADIANCE_FLOOR)
    # A ray tangent to a sphere (a camera exactly at the top looking level) enters the air or
    # not by its last bit, whoever computes it: those pixels are left out, and are few.
    tangent = tangent_rays(scene, *size)
    assert tangent.sum() <= size[0]       # at most a row of them
    assert relative[~tangent].max() < 1e-3          # measured: 4e-4 at worst (float32 rays of two cameras)


def tangent_rays(scene, width, height, within=1e-5):
    """Pixels whose primary ray passes a sphere's surface within `within` of its radius."""
    eye = np.asarray(scene.camera.position, float)
    along = float64.camera_rays(scene.camera, width, height) @ eye
    closest = np.sqrt(np.maximum(eye @ eye - along ** 2, 0.0))
    return np.any([np.abs(closest - r) < within * r for r in (scene.planet.radius, scene.atmosphere.radius)], axis=0)


def test_a_wrong_ray_sphere_is_marked_where_its_segment_differs(reference, tmp_path):
    folder = tmp_path / "assignments"
    folder.mkdir()
    source = (reference.programs.loader.resolve("ray_sphere.glsl", "test")[0]).read_text()
    (folder / "ray_sphere.glsl").write_text(source.replace("float b = dot(origin, dir);",
                                                           "float b = dot(origin, dir) * 1.01;"))
    student = Renderer(reference.ctx, folder)
    scene, method = preset("from_space"), Method("slow", 8, 8)
    records = render_record(reference, scene, method, 64, 48)
    image = render_standin(student, load_spec("ray_sphere").standin, records, scene, method, 64, 48)
    assert (image < 0).all(axis=-1).sum() > 100
