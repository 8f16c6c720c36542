"""A bonus C file other than the solution draws its pictures on the whole sky-view table: the
table's pass is cut to the texels the solution's mapping reads (SkyView.extent), and a
student's wrong mapping that reads elsewhere got 0 there (a black sky its message then showed
as 'got (0, 0, 0)') or what an earlier picture had left in those texels."""
import numpy as np
import pytest

from framework.layout import SOLUTIONS_DIR
from framework.renderer import Renderer, solutions_skyview
from framework.scene import Method, preset
from framework.skyview import SKYVIEW_SIZE, view_extent

WIDTH, HEIGHT = 32, 24
BONUS = Method("skyview", 16, 16, bonus_form=True)
# The solution's mapping with every direction read in the table's first column (u = 0, the
# azimuth towards the sun): the noon camera, looking away from the sun, reads none of it.
SOLUTION_COLUMN = "return vec2(unit_to_texel(u, table.size.x), v);"
FIRST_COLUMN = "return vec2(unit_to_texel(0.0, table.size.x), v);"


def test_only_the_solutions_own_skyview_file_is_drawn_on_a_cut_table(tmp_path):
    assert solutions_skyview(None, release=False)
    assert solutions_skyview(SOLUTIONS_DIR, release=False)
    assert solutions_skyview(tmp_path, release=False)          # no skyview.glsl: the solution's is used
    (tmp_path / "skyview.glsl").write_text("// a student's\n")
    assert not solutions_skyview(tmp_path, release=False)
    assert not solutions_skyview(None, release=True)           # a release's assignments/ stand in


@pytest.fixture(scope="module")
def first_column_file(tmp_path_factory):
    text = (SOLUTIONS_DIR / "skyview.glsl").read_text()
    assert text.count(SOLUTION_COLUMN) == 1
    folder = tmp_path_factory.mktemp("first_column")
    (folder / "skyview.glsl").write_text(text.replace(SOLUTION_COLUMN, FIRST_COLUMN))
    return folder


def test_a_mapping_that_reads_outside_the_solutions_texels_reads_the_drawn_table(ctx, first_column_file):
    noon = preset("noon_horizon")
    first_column, _, _, _ = view_extent(noon, WIDTH / HEIGHT, SKYVIEW_SIZE, bonus_form=True)
    assert first_column > 0                      # the solution's pass would leave column 0 undrawn
    sky = Renderer(ctx, first_column_file).render(noon, BONUS, WIDTH, HEIGHT).hdr
    solution = Renderer(ctx).render(noon, BONUS, WIDTH, HEIGHT).hdr
    top = sky[0]                                 # the top row: sky in this view
    assert (top > 0.0).all()
    # At noon the sky varies little with the azimuth: the first column's sky is the solution's
    # to within a few percent, not black.
    assert np.allclose(top, solution[0], rtol=0.05)


def test_a_students_picture_does_not_depend_on_the_picture_drawn_before(ctx, first_column_file):
    noon, sunset = preset("noon_horizon"), preset("sunset")
    alone = Renderer(ctx, first_column_file).render(noon, BONUS, WIDTH, HEIGHT).hdr
    after_sunset = Renderer(ctx, first_column_file)
    after_sunset.render(sunset, BONUS, WIDTH, HEIGHT)
    assert np.array_equal(after_sunset.render(noon, BONUS, WIDTH, HEIGHT).hdr, alone)


def test_the_frameworks_own_mapping_keeps_its_cut_table_beside_a_students_file(ctx, first_column_file):
    noon = preset("noon_horizon")
    student = Renderer(ctx, first_column_file)
    sky = student.pre_passes["skyview"]
    student.render(noon, Method("skyview", 16, 16), WIDTH, HEIGHT)
    assert sky.last_extent == view_extent(noon, WIDTH / HEIGHT, sky.mapped_size)
    sky.last_extent = None
    student.render(noon, BONUS, WIDTH, HEIGHT)
    assert sky.last_extent is None               # the student's bonus mapping: the whole table
