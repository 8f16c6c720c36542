"""The frame profile (atmos bench --profile) and the per-frame programs it measures: every
variant is the program with one change, the work it calls untaken is taken by no pixel, and
the parts of the table the frame draws are the parts its pixels read."""
import math

import numpy as np
import pytest

from framework.bench import profile
from framework.bench.profile import (OPTICAL_DEPTH_TABLES, PHASE_PER_PIXEL, SCATTERING_TABLES,
                                     Profiler, ProfileError, both_paths, method_sources,
                                     partial_segments, replaced, results_name, without_reads)
from framework.programs import ProgramCache, reads_camera_table, scene_defines
from framework.scene import Method, preset
from framework.skyview import EXTENT_MARGIN, MAPPED_SIZE, SPACE_SIZE, TABLE_PATH, path, view_extent

SIZE = (40, 30)


def _image(profiler: Profiler, variant) -> np.ndarray:
    """The variant's frame, drawn over a target filled with NaN first: a pixel the frame leaves
    unwritten shows as NaN, not as what the texture held before."""
    variant.bind()
    profiler.target.use()
    profiler.target.clear(math.nan, math.nan, math.nan, math.nan)
    variant.draw()
    data = profiler.target.read(components=4, dtype="f4")
    width, height = profiler.size
    return np.frombuffer(data, np.float32).reshape(height, width, 4)


@pytest.fixture(scope="module")
def profiler(solution_renderer):
    return Profiler(solution_renderer, SIZE)


CASES = [("noon_horizon", "precomputed"), ("from_space", "precomputed"),
         ("sunset", "skyview"), ("from_space", "skyview")]


@pytest.mark.parametrize("name,method", CASES)
def test_work_no_pixel_takes_changes_no_pixel(profiler, name, method):
    """Compiling in the work for segments ending in the air (as a branch or a loop), or the
    other path behind a uniform, gives the frame's image bit for bit: none of it is taken."""
    scene = preset(name)
    variants = profiler.method_variants(scene, Method(method))
    frame = _image(profiler, variants["frame"])
    assert np.isfinite(frame).all() and frame[..., :3].max() > 0.0
    for kind in ("partial segments as a branch", "partial segments as a loop", "both paths"):
        if kind in variants:
            np.testing.assert_array_equal(_image(profiler, variants[kind]), frame, err_msg=kind)
    # The reads the stand-ins replace are the picture's: without them it changes.
    assert not np.array_equal(_image(profiler, variants["no reads"]), frame)


@pytest.mark.parametrize("size", [(40, 30), (37, 45), (50, 17)])
def test_every_variant_writes_every_pixel_when_the_last_band_is_partial(solution_renderer, size):
    """From space the frame is shaded in bands of BAND_ROWS rows and the rest cleared: with a
    last band shorter than the others (30, 45, 17 rows), no variant leaves a pixel unwritten."""
    from framework.renderer import BAND_ROWS
    assert size[1] % BAND_ROWS
    profiler = Profiler(solution_renderer, size)
    for name in ("noon_horizon", "from_space", "far_away"):
        for method in ("precomputed", "skyview"):
            for kind, variant in profiler.method_variants(preset(name), Method(method)).items():
                if not kind.endswith("pass"):
                    assert np.isfinite(_image(profiler, variant)).all(), (size, name, method, kind)


def test_each_path_has_a_loop_the_profile_can_find(solution_renderer):
    for name, method in CASES:
        scene, m = preset(name), Method(method)
        text = solution_renderer.programs.scene_source(scene, m, 1.0).text
        sources = method_sources(text, m, reads_camera_table(scene, m))
        assert "#define WHOLE_SEGMENTS" not in sources["partial segments as a branch"]
        assert "once_ < ((" in sources["partial segments as a loop"]
        assert sources["no scattering-table reads"].count("profile_stand_in(") >= 1
        assert sources["no reads"].count("profile_stand_in(") > sources["no scattering-table reads"].count(
            "profile_stand_in(")
        assert "u_profile_other_path" in sources["both paths"]


def test_variant_edits_by_hand():
    block = "#define WHOLE_SEGMENTS 1\nx;\n#ifndef WHOLE_SEGMENTS\n    if (a > b) {\n        y();\n    }\n#endif\n"
    assert partial_segments(block, "branch") == block.replace("#define WHOLE_SEGMENTS 1", "")
    assert partial_segments(block, "loop") == block.replace("#define WHOLE_SEGMENTS 1", "").replace(
        "if (a > b) {", "for (int once_ = 0; once_ < ((a > b) ? int(u_resolution.x) : 0); once_ = int(u_resolution.x)) {")
    with pytest.raises(ProfileError, match="segments ending in the air"):
        partial_segments("x;\n", "branch")
    text = "#version 330 core\nvec4 v = texture(u_top_table, c) + texture(u_optical_depth_table, d);\n"
    edited = without_reads(text, SCATTERING_TABLES)
    assert edited.startswith("#version 330 core\n") and "profile_stand_in( c)" in edited
    assert "texture(u_optical_depth_table, d)" in edited
    both = without_reads(edited, OPTICAL_DEPTH_TABLES)
    assert both.count("vec4 profile_stand_in(vec2 c)") == 1 and "texture(" not in both.split("\n", 4)[-1]
    with pytest.raises(ProfileError, match="no read of u_skyview_table"):
        without_reads("#version 330 core\nfloat x;\n", ("u_skyview_table",))
    with pytest.raises(ProfileError, match="u_viewport_origin"):
        both_paths("void main() {}", "f()")
    assert replaced("a = f(x);\n", ("f(x)", "g(x)")) == "a = g(x);\n"
    for text in ("a = 1;\n", "f(x) + f(x)"):                      # absent, or not once
        with pytest.raises(ProfileError, match="not once"):
            replaced(text, ("f(x)", "g(x)"))


def test_results_are_named_by_the_device():
    assert results_name("llvmpipe (LLVM 15.0.6, 256 bits)") == "profile.md"
    assert results_name("llvmpipe (LLVM 15.0.6, 256 bits)", one_thread=True) == "profile-one-thread.md"
    assert results_name("NVIDIA H100 80GB HBM3/PCIe/SSE2") == "profile-nvidia-h100-80gb-hbm3-pcie-sse2.md"
    assert results_name("???") == "profile-unknown.md"


def test_profile_writes_a_row_per_method_and_preset(ctx, tmp_path):
    lines = []
    written = profile.run_profile(("sunset", "from_space"), (24, 16), 1, tmp_path, log=lines.append, ctx=ctx)
    assert written == tmp_path / "profile.md"
    text = written.read_text()
    for row in ("| sunset | precomputed (camera's slice) |", "| sunset | skyview (sky-view table) |",
                "| from_space | precomputed (top slice) |", "| from_space | skyview (table from space) |"):
        assert row in text
    floors = text.split("## The floor: what every method pays")[1].split("## The table methods' frames")[0]
    floor_rows = [l for l in floors.splitlines() if l.startswith("| sunset | ")]
    assert len(floor_rows) == 1
    values = [float(v) for v in floor_rows[0].strip("|").split("|")[1:]]
    assert all(math.isfinite(v) for v in values) and values[4] > 0.0       # the floor's time
    lookup = text.split("## The lookup")[1].split("## ")[0].splitlines()
    rows = {l.split("|")[2].strip(): l.strip("|").split("|")[2:] for l in lookup
            if l.startswith("| sunset | ") or l.startswith("| from_space | ")}
    assert set(rows) == {"precomputed (camera's slice)", "skyview (sky-view table)", "precomputed (top slice)",
                         "skyview (table from space)"}
    for row in rows.values():                 # the frame, the phase factor, what phase() would add
        assert all(math.isfinite(float(v)) for v in row[:3]) and len(row) == 7
    sky = rows["skyview (sky-view table)"]    # the coordinates, the half, the bonus form's column
    assert all(math.isfinite(float(v)) for v in sky[3:])
    # Coordinates, their half and a bonus form only for the sky-view table of a camera in the air.
    assert [v.strip() for v in rows["skyview (table from space)"][3:6]] == ["-", "-", "-"]
    passes = text.split("## The sky-view table's pass")[1].splitlines()
    rows = {l.split("|")[1].strip(): l.strip("|").split("|") for l in passes if l.startswith("| sunset |")
            or l.startswith("| from_space |")}
    assert set(rows) == {"sunset", "from_space"}
    assert int(rows["from_space"][2]) == SPACE_SIZE[0] * SPACE_SIZE[1]         # drawn whole from space
    assert 0 < int(rows["sunset"][2]) <= MAPPED_SIZE[0] * MAPPED_SIZE[1]       # the view's extent
    assert all(math.isfinite(float(v)) for row in rows.values() for v in row[3:])


def test_cli_profile_refuses_an_unknown_preset_in_one_line(capsys):
    from framework.cli import main
    assert main(["bench", "--profile", "--scenes", "nowhere"]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nowhere" in err[0]


def test_camera_table_is_a_program_of_its_own_per_path():
    """CAMERA_TABLE by the camera's altitude: the precomputed slice inside the atmosphere, the
    sky-view table up to 0.9 T; in space neither (the other path's program)."""
    low = preset("noon_horizon")
    assert scene_defines(low, Method("precomputed")).get("CAMERA_TABLE") == 1
    assert scene_defines(low, Method("skyview")).get("CAMERA_TABLE") == 1
    assert "CAMERA_TABLE" not in scene_defines(low, Method("lut"))
    high = low.with_camera(position=(0.0, low.planet.radius + 0.95 * low.thickness, 0.0))
    assert scene_defines(high, Method("precomputed")).get("CAMERA_TABLE") == 1
    assert "CAMERA_TABLE" not in scene_defines(high, Method("skyview"))
    space = preset("from_space")
    assert "CAMERA_TABLE" not in scene_defines(space, Method("precomputed"))
    # Chosen with or without specialising: it is a path, not a feature.
    assert scene_defines(low, Method("precomputed"), specialise=False).get("CAMERA_TABLE") == 1


def test_programs_are_cached_by_their_defines_until_a_file_changes(ctx, tmp_path):
    from framework.programs import source_roots
    from framework.shader_source import ShaderLoader
    source = tmp_path / "student"
    source.mkdir()
    cache = ProgramCache(ctx, ShaderLoader(source_roots(source)))
    scene, method = preset("noon_horizon"), Method("slow", 2, 2)
    first = cache.scene_source(scene, method, 1.0)
    assert cache.scene_source(scene, method, 1.0) is first               # not assembled again
    # A file added to the submission's folder shadows the solution's: assembled again.
    camera = "vec3 camera_ray(vec2 p, vec2 r, vec3 f, vec3 u, float fov) { return f; }\n"
    (source / "camera.glsl").write_text(camera)
    second = cache.scene_source(scene, method, 1.0)
    assert second is not first and "return f;" in second.text
    (source / "camera.glsl").write_text(camera.replace("return f;", "return -f;"))
    assert "return -f;" in cache.scene_source(scene, method, 1.0).text


@pytest.mark.parametrize("bonus_form", [False, True])
@pytest.mark.parametrize("name", ["noon_horizon", "sunset", "into_the_sun", "grazing"])
def test_skyview_table_is_drawn_only_where_the_view_reads_it(solution_renderer, name, bonus_form):
    """The sky-view pass draws the texels view_extent names, in the framework's mapping and in
    bonus C's; the rest of the table is left as it was (here: 1e30 everywhere), and the image
    is the whole table's, bit for bit."""
    scene, method = preset(name), Method("skyview", bonus_form=bonus_form)
    assert path(scene) == TABLE_PATH
    sky = solution_renderer.pre_passes["skyview"]
    size = sky.table_size(scene, method)
    assert size == (sky.size if bonus_form else sky.mapped_size)
    for width, height in ((40, 30), (30, 40)):
        sky.whole_table = True
        whole = solution_renderer.render(scene, method, width, height).hdr
        sky.whole_table = False
        sky.framebuffer(size).clear(1e30, 1e30, 1e30, 1e30)
        part = solution_renderer.render(scene, method, width, height).hdr
        np.testing.assert_array_equal(part, whole)
        x, y, w, h = sky.last_extent
        assert sky.last_extent == view_extent(scene, width / height, size, bonus_form)
        assert 0 < w * h < 0.8 * size[0] * size[1] or name == "grazing"


def test_view_extent_of_a_view_with_the_zenith():
    """Bonus C's mapping reads every azimuth's column there; the framework's reads the columns
    of s = dot(dir, frame[1]) within sin(the frustum's half-diagonal) of 0, and the top rows."""
    scene = preset("noon_horizon").with_camera(position=(0.0, 10.002, 0.0), forward=(0.0, 1.0, 0.0),
                                               up=(0.0, 0.0, -1.0), fov_y=40.0)
    x, y, w, h = view_extent(scene, 1.0, bonus_form=True)
    assert (x, w) == (0, 192) and y + h == 108            # the top rows (the zenith) and all columns
    columns, rows = MAPPED_SIZE
    x, y, w, h = view_extent(scene, 1.0, MAPPED_SIZE)
    reach = math.sin(math.atan(math.sqrt(2.0) * math.tan(math.radians(20.0))))
    first, last = (columns * (0.5 / columns + (0.5 - 0.5 * s) * (1 - 1 / columns)) for s in (reach, -reach))
    assert x <= math.floor(first) and x + w >= math.ceil(last) and w <= last - first + 2 * EXTENT_MARGIN + 2
    assert y + h == rows


def _phase(cos_theta, g):
    """F(theta, g) from its definition (assignments/README.md), float64."""
    return (1.5 * (1 - g * g) / (2 + g * g) * (1 + cos_theta ** 2)
            / (1 + g * g - 2 * g * cos_theta) ** 1.5)


@pytest.mark.parametrize("g", [-0.999, -0.99, -0.5, 0.0, 0.7])
def test_the_frames_sunlight_constants_give_the_phase_factor(g):
    """sunlight_factors' constants in scattered_sunlight.glsl's formula (evaluated here in
    float64) equal ESun (K_R F(theta, 0) + K_M F(theta, g)) from F's definition."""
    from framework.uniforms import sunlight_factors
    scene = preset("sunset").with_atmosphere(mie_g=g)
    a = scene.atmosphere
    c = np.linspace(-1.0, 1.0, 2001)
    f = sunlight_factors(scene)
    near, slope, side = f["u_mie_denominator"]
    mie = f["u_sunlight_mie"] * (near + slope * (1 + side * c)) ** -1.5
    got = (1 + c * c)[:, None] * (np.array(f["u_sunlight_rayleigh"])[None, :] + mie[:, None])
    k_r = a.rayleigh / np.array(a.wavelengths) ** 4
    expected = a.sun_intensity * (k_r[None, :] * _phase(c, 0.0)[:, None] + a.mie * _phase(c, g)[:, None])
    np.testing.assert_allclose(got, expected, rtol=1e-9)


@pytest.mark.parametrize("name,method", [("noon_horizon", "skyview"), ("twilight", "skyview"),
                                         ("far_away", "skyview"), ("twilight", "precomputed"),
                                         ("from_space", "precomputed")])
def test_the_atmospheres_constants_draw_what_assignment_4s_phase_draws(profiler, name, method):
    """The table methods' programs with scattered_sunlight.glsl's constants and the same
    programs with the factor computed per pixel by assignment 4's phase() (the textbook
    formula, the profile's variant) give the same picture to float32; the tables are built
    with the constants (their builds divide by the factor) in both."""
    scene, method = preset(name), Method(method)
    text = profiler.renderer.programs.scene_source(scene, method, profiler.aspect).text
    frame = _image(profiler, profiler.scene_variant("frame", scene, method, text))
    per_pixel = replaced(text, PHASE_PER_PIXEL)
    assert per_pixel.count("phase(cos_theta, u_mie_g)") == text.count("phase(cos_theta, u_mie_g)") + 1
    assert np.isfinite(frame).all() and frame[..., :3].max() > 0.0
    np.testing.assert_allclose(_image(profiler, profiler.scene_variant("phase", scene, method, per_pixel)),
                               frame, rtol=2e-6, atol=1e-7)
    variants = profiler.method_variants(scene, method)
    np.testing.assert_allclose(_image(profiler, variants["phase per pixel"]), frame, rtol=2e-6, atol=1e-7)
    changing = ["no phase factor"]
    if reads_camera_table(scene, method) and method.name == "skyview":
        changing.append("no table coordinates")
    else:                                      # only the sky-view table in the air has coordinates
        assert "no table coordinates" not in variants
    for kind in changing:                                              # each changes the picture
        assert not np.allclose(_image(profiler, variants[kind]), frame, rtol=1e-3), kind
