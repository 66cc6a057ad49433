"""`compare --against legacy` names Mesa's known departures from the specification:
the case, the scene keys that trigger it and the figures against Mesa at the limit
(docs/ACCURACY.md, "Where Mesa departs")."""

from __future__ import annotations

import json
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from glsl_fixedfunc.cli import main
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.model.scene import (
    Camera,
    Light,
    LightModel,
    Material,
    Object,
    Output,
    Primitive,
    Scene,
    Texture,
)
from glsl_fixedfunc.tools.stability.edges import TILTED_PLANE, edge_cases
from glsl_fixedfunc.verify.compare import compare, figures, format_text
from glsl_fixedfunc.verify.departures import find_departures

ROOT = Path(__file__).resolve().parent.parent

SPOT_SCENE = """format = 1
[output]
size = [64, 64]
[[lights]]
position = [0.13, 0.57, 0.81, 0.0]
spot_direction = [-0.13, -0.57, -0.81]
spot_cutoff = 30.0
[materials.matte]
diffuse = [0.2, 0.2, 0.2, 1.0]
specular = [0.6, 0.6, 0.6, 1.0]
shininess = 0.0
[[objects]]
primitive = { kind = "icosphere", subdivisions = 2 }
material = "matte"
"""


@pytest.fixture(scope="module")
def spot_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("departures") / "spot_shininess0.toml"
    path.write_text(SPOT_SCENE)
    return path


def test_shininess_zero_with_a_spot_is_named_with_its_keys_and_limit(renderer, oracle, spot_file):
    cmp = compare(load_scene(spot_file), "legacy", renderer=renderer, reference=oracle)
    assert cmp.figures.max_lsb > 8  # Mesa really differs ...
    (note,) = cmp.departures
    assert note.departure.keys == (
        "objects[0].material.shininess = 0",
        "lights[0].spot_cutoff = 30",
    )
    assert note.at_limit is not None and note.at_limit.max_lsb == 0  # ... and agrees at 1e-6
    assert note.at_limit.coverage_diff == 0
    data = cmp.as_dict()
    text = data["notes"][-1]
    assert text.startswith("Mesa 22.3 departs from the specification (shininess 0 with a spot")
    assert "objects[0].material.shininess = 0, lights[0].spot_cutoff = 30" in text
    assert "(n.L)^(n.L)" in text and "shininess 1e-06 for 0: max 0 LSB" in text
    assert data["departures"][0]["at_limit"]["max_lsb"] == 0
    assert data["departures"][0]["keys"] == list(note.departure.keys)


def test_the_cli_prints_and_writes_the_notes(spot_file, tmp_path, capsys):
    assert main(["compare", str(spot_file), "--against", "legacy", "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert any("departs from the specification" in n for n in data["notes"])
    assert data["departures"][0]["departure"] == "shininess 0 with a spot or attenuated light"
    out = tmp_path / "report"
    assert main(["compare", str(spot_file), "--against", "legacy", "--out", str(out)]) == 1
    text = capsys.readouterr().out
    assert "note: Mesa 22.3 departs from the specification (shininess 0" in text
    assert "lights[0].spot_cutoff = 30" in text
    page = (out / "report.html").read_text()
    assert "shininess 0 with a spot or attenuated light" in page
    assert "lights[0].spot_cutoff = 30" in page


@pytest.mark.parametrize(
    "light", [Light(position=(0.3, 1.0, 1.2, 1.0), linear_attenuation=0.3)], ids=["attenuated"]
)
def test_attenuated_light_keys(light):
    scene = Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=1),
                material=Material(specular=(0.5, 0.5, 0.5, 1.0)),
            ),
        ),
        lights=(light,),
    )
    d, edge = find_departures(scene)
    assert d.keys == ("objects[0].material.shininess = 0", "lights[0].linear_attenuation = 0.3")
    # the light lies in the tangent plane of the vertex (0, 1, 0): n.L = 0 there exactly
    assert edge.name == "shininess 0 with the light grazing the surface"
    assert edge.keys == (
        "objects[0].material.shininess = 0 with lights[0] (n.L = 0 at 1 of 42 vertices)",
    )
    # without a specular term, shininess does not matter: nothing to note
    dull = replace(scene, objects=(replace(scene.objects[0], material=Material()),))
    assert find_departures(dull) == ()


def _tilted(light: Light, shininess: float = 0.0) -> Scene:
    m = Material(
        ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1), specular=(0.6, 0.6, 0.6, 1), shininess=shininess
    )
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("plane", subdivisions=4), material=m, matrix=TILTED_PLANE
            ),
        ),
        lights=(light,),
        output=Output(size=(48, 48)),
    )


@pytest.mark.parametrize(
    "light, model",
    [
        (Light(space="eye", position=(1.0, 0.0, 0.0, 0.0)), LightModel()),
        (Light(space="eye", position=(1.0, 0.0, 0.0, 0.0)), LightModel(local_viewer=True)),
        (Light(space="eye", position=(100.0, 0.0, -3.0, 1.0)), LightModel()),
    ],
    ids=["directional", "local viewer", "point"],
)
def test_mesa_gives_one_where_n_dot_h_is_not_positive(renderer, oracle, light, model):
    """Shininess 0 with n.h <= 0 < n.L on every pixel (the plane of
    tests/test_lighting.py): Mesa's factor is 1 there, as the specification's, for
    lights without spot or attenuation; so compare notes nothing. At shininess 1e-6
    the factor is 0 there: the case is reached."""
    scene = replace(_tilted(light), light_model=model)
    cmp = compare(scene, "legacy", renderer=renderer, reference=oracle)
    covered = cmp.ours.depth < 1.0
    assert covered.mean() > 0.3
    assert cmp.figures.max_lsb == 0 and cmp.departures == ()
    assert (cmp.reference.color[covered][:, 0] == 153).all()
    near_zero = oracle.render(replace(_tilted(light, 1e-6), light_model=model))
    assert (near_zero.color[covered][:, 0] == 0).all()


def test_light_at_a_vertex_and_singular_modelview_are_noted(renderer, oracle):
    with tempfile.TemporaryDirectory() as tmp:
        cases = {c.name: c for c in edge_cases(Path(tmp), 32)}
        at_vertex = compare(
            cases["light at a vertex, attenuated"].scene, renderer=renderer, reference=oracle
        )
        singular = compare(
            cases["singular model matrix"].scene, renderer=renderer, reference=oracle
        )
        plain = compare(cases["light at a vertex"].scene, renderer=renderer, reference=oracle)
    (d,) = at_vertex.departures
    assert d.departure.keys == ("lights[0].position at a vertex of objects[0]",)
    assert d.at_limit is None and "0 * rsq(0)" in d.text()
    assert at_vertex.figures.max_lsb > 8
    (s,) = singular.departures
    assert s.departure.keys == ("objects[0].matrix (singular)",)
    assert singular.figures.max_lsb > 8
    # the same light at the vertex without attenuation: Mesa agrees, nothing noted
    assert plain.departures == () and plain.figures.max_lsb <= 1


@pytest.mark.parametrize("name", ["gold_sphere", "spot", "attenuation", "fog_linear"])
def test_scenes_without_departures_have_no_notes(name):
    assert find_departures(load_scene(ROOT / "scenes" / f"{name}.toml")) == ()


def test_the_text_output_lists_each_note(renderer, oracle, spot_file):
    cmp = compare(load_scene(spot_file), "legacy", renderer=renderer, reference=oracle)
    text = format_text(cmp)
    assert text.count("  note: ") == len(cmp.all_notes()) == 1
    assert figures(cmp.ours, cmp.reference).max_lsb == cmp.figures.max_lsb


def test_a_grazing_light_at_shininess_0_is_noted_as_a_knife_edge(renderer, oracle):
    """A light along a symmetry of the icosphere: some faces have n.L = 0 exactly,
    where at shininess 0 the specular term jumps from 0 to its full value; float32
    rounding gives some of those faces the term in one pipeline and not in the
    other. Not a departure of Mesa's: noted as a knife edge. With shininess 10 the
    term is continuous there and the pipelines agree."""
    material = Material(diffuse=(0.6, 0.6, 0.6, 1.0), specular=(0.7, 0.7, 0.7, 1.0), shininess=0.0)
    scene = Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=2),
                material=material,
                shading="flat",
            ),
        ),
        lights=(Light(position=(0.4, 0.6, 1.0, 0.0)),),
        output=Output(size=(48, 48)),
    )
    cmp = compare(scene, "legacy", renderer=renderer, reference=oracle)
    (note,) = cmp.departures
    assert not note.departure.mesa_departs and note.at_limit is None
    assert note.departure.keys == (
        "objects[0].material.shininess = 0 with lights[0] (n.L = 0 at 6 of 960 vertices)",
    )
    assert note.text().startswith("A knife edge of the specification, not an error")
    assert cmp.figures.max_lsb > 100 and cmp.figures.share_over_1 < 0.01
    smooth = replace(
        scene, objects=(replace(scene.objects[0], material=replace(material, shininess=10.0)),)
    )
    assert compare(smooth, "legacy", renderer=renderer, reference=oracle).figures.max_lsb <= 1


@pytest.fixture(scope="module")
def levels_image(tmp_path_factory):
    """A 16 x 16 RGB noise image (its mip levels generated)."""
    from PIL import Image

    rgb = np.random.default_rng(7).integers(0, 256, (16, 16, 3), dtype=np.uint8)
    path = tmp_path_factory.mktemp("switch") / "noise.png"
    Image.fromarray(rgb, "RGB").save(path)
    return str(path)


def _minified_square(texture: Texture) -> Scene:
    """An unlit square filling the 32 x 32 frame, the 16 x 16 texture on unit 1
    rotated and scaled to 2^0.3 texels a pixel (lambda = 0.3: magnified by
    section 3.8.9's c = 0.5, minified by llvmpipe's 0)."""
    k = 2**0.3 * 32 / 16
    c, s = k * np.cos(np.radians(30)), k * np.sin(np.radians(30))
    matrix = ((c, -s, 0, 0.1), (s, c, 0, 0.2), (0, 0, 1, 0), (0, 0, 0, 1))
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("plane", size=2.0),
                textures=(None, replace(texture, matrix=matrix, env="replace")),
                lighting=False,
            ),
        ),
        camera=Camera(projection="ortho", ortho=(-1, 1, -1, 1), near=0.5, far=9.0),
        output=Output(size=(32, 32)),
    )


def test_the_switch_point_of_nearest_mipmap_filters_is_noted(renderer, oracle, levels_image):
    """GL_LINEAR magnification with GL_NEAREST_MIPMAP_NEAREST minification: section
    3.8.9 switches at c = 0.5, llvmpipe at 0. The renderer does as Mesa (within 1
    LSB) and compare names the unit's keys; other filters get no note."""
    tex = Texture(image=levels_image, min_filter="nearest_mipmap_nearest", mag_filter="linear")
    scene = _minified_square(tex)
    cmp = compare(scene, "legacy", renderer=renderer, reference=oracle)
    assert cmp.figures.max_lsb <= 1 and cmp.figures.coverage_diff == 0
    assert cmp.figures.covered == cmp.figures.pixels
    # the float64 reference, which switches at c = 0.5, magnifies there: GL_LINEAR
    assert compare(scene, "reference", renderer=renderer).figures.max_lsb > 16
    (note,) = cmp.departures
    assert note.departure.name == "the switch between magnification and minification"
    assert note.departure.keys == (
        'objects[0].textures[1].min_filter = "nearest_mipmap_nearest"',
        'objects[0].textures[1].mag_filter = "linear"',
    )
    assert note.at_limit is None and note.departure.mesa_departs
    text = cmp.all_notes()[-1]
    assert text.startswith("Mesa 22.3 departs from the specification (the switch between")
    assert "c = 0.5" in text and "llvmpipe switches at lambda = 0" in text
    # nearest_mipmap_linear with the default filter's GL_LINEAR magnification: noted
    default_mag = Texture(image=levels_image, min_filter="nearest_mipmap_linear")
    (d,) = find_departures(_minified_square(default_mag))
    assert d.keys == (
        'objects[0].textures[1].min_filter = "nearest_mipmap_linear"',
        'objects[0].textures[1].filter = "linear"',
    )
    # c = 0 for the others: GL_NEAREST magnification, GL_LINEAR_MIPMAP_NEAREST
    for other in (
        replace(tex, mag_filter="nearest"),
        replace(tex, min_filter="linear_mipmap_nearest"),
        replace(tex, min_filter=None, filter="mipmap"),
    ):
        plain = compare(_minified_square(other), "legacy", renderer=renderer, reference=oracle)
        assert plain.departures == () and plain.figures.max_lsb <= 1
