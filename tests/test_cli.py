"""The atmos command as a user types it: files written, one clear line for every error."""
import numpy as np
import pytest
from PIL import Image

from framework import gl_context
from framework.cli import main as atmos
from framework.scene import preset_names


def test_render_writes_png_and_hdr(tmp_path, capsys):
    png, hdr = tmp_path / "s.png", tmp_path / "s.npy"
    assert atmos(["render", "--scene", "sunset", "--method", "lut", "--samples", "8", "--size", "40x30",
                  "--out", str(png), "--hdr", str(hdr)]) == 0
    assert "sunset: lut N=8" in capsys.readouterr().out
    with Image.open(png) as image:
        assert image.size == (40, 30) and image.mode == "RGB"
    radiance = np.load(hdr)
    assert radiance.shape == (30, 40, 3) and radiance.dtype == np.float32 and np.isfinite(radiance).all()


def test_scenes_lists_every_preset(capsys):
    assert atmos(["scenes"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert listed == preset_names()


def test_gallery_prints_times_and_errors(tmp_path, capsys):
    assert atmos(["gallery", "--out", str(tmp_path), "--size", "24x18", "--samples", "4",
                  "--scenes", "sunset"]) == 0
    out = capsys.readouterr().out
    assert "llvmpipe" in out or "OpenGL" in out
    for method in ("slow N=4 M=4", "lut N=4", "closed N=4"):
        assert method in out
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "sunset_closed.png", "sunset_lut.png", "sunset_reference.png", "sunset_slow.png"]


@pytest.mark.parametrize("args, message", [
    (["render", "--scene", "nowhere"], "unknown scene 'nowhere'"),
    (["render", "--scene", "sunset", "--samples", "0"], "view samples must be an integer"),
    (["grade", "--assignment", "clouds"], "unknown assignment 'clouds'"),
])
def test_errors_are_one_line(capsys, args, message):
    assert atmos(args) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_bad_scene_file_names_the_field(tmp_path, capsys):
    scene = tmp_path / "bad.toml"
    scene.write_text("[atmosphere]\nradius = 9.0\n")
    assert atmos(["render", "--scene", str(scene), "--size", "8x8"]) == 2
    assert "bad.toml: atmosphere.radius (9.0) must exceed planet.radius" in capsys.readouterr().err


def test_missing_egl_says_which_packages_to_install(monkeypatch, capsys):
    def no_egl(**kwargs):
        raise Exception("libEGL.so: cannot open shared object file: No such file or directory")
    monkeypatch.setattr(gl_context.moderngl, "create_standalone_context", no_egl)
    monkeypatch.setattr(gl_context.sys, "platform", "linux")
    assert atmos(["render", "--scene", "sunset", "--size", "8x8"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "sudo apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri" in err and "libEGL.so" in err
