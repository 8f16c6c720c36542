"""`atmos render`'s kept choices (framework/choice_cache.py): a view asked for again gets the
choice made before, said so, without timing; anything the choice depends on that changes, or
--retime, chooses again; a damaged file is chosen again. The chooser itself is replaced by a
counted stand-in here (its choices are test_accuracy.py's). And the float64 references the
chooser renders, kept beside the choices."""
import json

import numpy as np
import pytest

from framework import accuracy
from framework.accuracy import Choice
from framework.choice_cache import FOLDER, cached_choice
from framework.cli import main as atmos
from framework.renderer import Renderer
from framework.scene import Method, preset

SIZE = (32, 24)


class Choices:
    """Chooser.choose replaced: a fixed choice for any view, its calls counted."""

    def __init__(self):
        self.calls = 0

    def __call__(self, chooser, scene, max_error, width, height, methods=None, table_size=Method.table_size):
        self.calls += 1
        return Choice(Method("closed", 4 * self.calls, table_size=table_size), 0.004, 1.25, max_error, True,
                      (width, height), SIZE, configurations=12, escalations=1, seconds=2.5)


@pytest.fixture
def choices(monkeypatch) -> Choices:
    counted = Choices()
    monkeypatch.setattr(accuracy.Chooser, "choose", counted)
    return counted


def choose(tmp_path, renderer, scene="sunset", max_error=0.01, size=SIZE, methods=("closed", "lut"),
           table_size=(64, 256), retime=False) -> Choice:
    return cached_choice(tmp_path, renderer, preset(scene), max_error, *size, list(methods), table_size, retime)


def test_a_view_asked_for_again_gets_the_same_choice_without_timing(tmp_path, solution_renderer, choices):
    first = choose(tmp_path, solution_renderer)
    again = choose(tmp_path, solution_renderer)
    assert choices.calls == 1 and not first.cached and again.cached
    assert again == Choice(**{**first.__dict__, "cached": True})
    assert "on an earlier run; --retime to measure again)" in again.describe("sunset")
    assert "earlier run" not in first.describe("sunset")


@pytest.mark.parametrize("change", [dict(scene="twilight"), dict(size=(48, 36)), dict(max_error=0.001),
                                    dict(methods=("closed",)), dict(table_size=(32, 128))])
def test_another_view_target_method_list_or_table_is_chosen_anew(tmp_path, solution_renderer, choices, change):
    choose(tmp_path, solution_renderer)
    assert not choose(tmp_path, solution_renderer, **change).cached
    assert choices.calls == 2 and len(list((tmp_path / FOLDER).glob("*.json"))) == 2


def test_other_glsl_sources_are_chosen_anew(tmp_path, ctx, choices):
    source = tmp_path / "submission"
    source.mkdir()
    (source / "notes.glsl").write_text("// one\n")
    choose(tmp_path, Renderer(ctx, source))
    (source / "notes.glsl").write_text("// two\n")
    assert not choose(tmp_path, Renderer(ctx, source)).cached
    assert choose(tmp_path, Renderer(ctx, source)).cached and choices.calls == 2


def test_retime_chooses_again_and_keeps_the_new_choice(tmp_path, solution_renderer, choices):
    first = choose(tmp_path, solution_renderer)
    retimed = choose(tmp_path, solution_renderer, retime=True)
    assert not retimed.cached and retimed.method != first.method and choices.calls == 2
    assert choose(tmp_path, solution_renderer).method == retimed.method and choices.calls == 2


@pytest.mark.parametrize("damage", ["", "{", "[]", "not json", "another view's"])
def test_a_damaged_or_foreign_file_is_chosen_again(tmp_path, solution_renderer, choices, damage):
    choose(tmp_path / "other", solution_renderer, scene="twilight")
    [other] = (tmp_path / "other" / FOLDER).glob("*.json")
    choose(tmp_path, solution_renderer)
    [path] = (tmp_path / FOLDER).glob("*.json")
    path.write_text(other.read_text() if damage == "another view's" else damage)
    assert not choose(tmp_path, solution_renderer).cached and choices.calls == 3
    assert json.loads(path.read_text())["method"]["view_samples"] == 12        # the new choice, kept


def test_atmos_render_says_a_kept_choice_and_retime_measures_again(tmp_path, monkeypatch, capsys, choices):
    monkeypatch.setenv("ATMOS_CACHE", str(tmp_path / "cache"))
    command = ["render", "--scene", "sunset", "--size", "32x24", "--out", str(tmp_path / "s.png")]
    lines = []
    for options in ([], [], ["--retime"]):
        assert atmos(command + options) == 0
        lines.append(capsys.readouterr().out.splitlines()[0])
    assert [("on an earlier run; --retime" in line) for line in lines] == [False, True, False]
    assert [line.split(" chose ")[1].split(",")[0] for line in lines] == ["closed N=4", "closed N=4", "closed N=8"]
    assert choices.calls == 2 and len(list((tmp_path / "cache" / FOLDER).glob("*.json"))) == 1


def test_the_chooser_s_references_are_kept_to_the_bit_and_a_damaged_one_is_rendered_again(tmp_path):
    from framework import reference
    from framework.measurement import ReferenceCache
    scene = preset("sunset")
    truth = reference.render(scene, 8, 6)
    first = ReferenceCache(tmp_path)
    assert np.array_equal(first.get(scene, 8, 6), truth) and first.renders == 1
    again = ReferenceCache(tmp_path)            # another run: read from the folder
    kept = again.get(scene, 8, 6)
    assert kept.dtype == np.float64 and np.array_equal(kept, truth) and again.renders == 0
    assert again.get(preset("twilight"), 8, 6).shape == (6, 8, 3) and again.get(scene, 6, 8).shape == (8, 6, 3)
    assert again.renders == 2 and len(list(tmp_path.glob("*.npy"))) == 3
    for path in tmp_path.glob("*.npy"):
        path.write_bytes(path.read_bytes()[:100])
    damaged = ReferenceCache(tmp_path)
    assert np.array_equal(damaged.get(scene, 8, 6), truth) and damaged.renders == 1
