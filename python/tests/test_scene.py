"""Scenes from files, text, dicts and pieces: one schema, one loader."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import gloss
from conftest import SHARED_ASSETS, assert_same_image

TOML = """
[render]
width = 120
height = 90

[camera]
eye = [0, 1.5, 4]

[[lights]]
type = "ambient"
intensity = 0.2

[[lights]]
type = "directional"
direction = [-1, -1, -1]

[[objects]]
mesh = { shape = "torus", major = 1.2 }
shading = "gouraud"
material = { kd = [0.8, 0.3, 0.2], shininess = 16 }
texture = { procedural = "checker", size = 32, filter = "ewa" }
"""


def pieces() -> gloss.Scene:
    return gloss.Scene(
        camera=gloss.Camera(eye=[0, 1.5, 4]),
        lights=[gloss.Light.ambient(0.2), gloss.Light.directional([-1, -1, -1])],
        objects=[
            gloss.Object(
                gloss.shapes.torus(major=1.2),
                shading="gouraud",
                material=gloss.Material(kd=[0.8, 0.3, 0.2], shininess=16),
                texture=gloss.Texture(procedural="checker", size=32, filter="ewa"),
            )
        ],
        width=120,
        height=90,
    )


def test_toml_dict_and_pieces_are_one_scene(tmp_path: Path) -> None:
    from_toml = gloss.render(gloss.Scene.from_toml(TOML)).rgb
    as_dict = {
        "render": {"width": 120, "height": 90},
        "camera": {"eye": [0, 1.5, 4]},
        "lights": [
            {"type": "ambient", "intensity": 0.2},
            {"type": "directional", "direction": np.array([-1.0, -1.0, -1.0])},
        ],
        "objects": [
            {
                "mesh": {"shape": "torus", "major": 1.2},
                "shading": "gouraud",
                "material": {"kd": [0.8, 0.3, 0.2], "shininess": 16},
                "texture": {"procedural": "checker", "size": 32, "filter": "ewa"},
            }
        ],
    }
    assert_same_image(gloss.render(gloss.Scene.from_dict(as_dict)).rgb, from_toml, "dict", tmp_path)
    assert_same_image(gloss.render(pieces()).rgb, from_toml, "pieces", tmp_path)
    path = tmp_path / "scene.toml"
    path.write_text(TOML)
    assert_same_image(gloss.render(gloss.Scene.load(path)).rgb, from_toml, "file", tmp_path)


def test_scene_properties() -> None:
    s = pieces()
    assert (s.width, s.height, s.encoding) == (120, 90, "srgb")
    assert s.objects == [gloss.ObjectInfo("torus", 48 * 24 * 2, s.objects[0].vertices)]
    assert s.camera[0] == (0.0, 1.5, 4.0)
    assert s.warnings == []
    assert s.mesh(0).normals is not None
    with pytest.raises(IndexError):
        s.mesh(1)


def test_replace_shares_meshes_and_changes_the_view(tmp_path: Path) -> None:
    s = pieces()
    moved = s.replace(camera=gloss.Camera(eye=[0, 4, 0.1]), width=60, height=40)
    assert (moved.width, moved.height) == (60, 40)
    assert (s.width, s.height) == (120, 90)
    direct = gloss.Scene.from_toml(TOML.replace("eye = [0, 1.5, 4]", "eye = [0, 4, 0.1]"))
    assert_same_image(
        gloss.render(moved).rgb, gloss.render(direct, width=60, height=40).rgb, "replace", tmp_path
    )
    # No light and no emission: the torus is black where it covers the frame.
    # (One sample: an anti-aliased edge pixel mixes in the background.)
    dark = gloss.render(s.replace(lights=[gloss.Light.ambient(0.0)]), samples=1)
    covered = dark.depth < 1
    assert covered.any() and (dark.linear[covered][:, :3] == 0).all()
    assert (s.render().linear[covered][:, :3] > 0).any()


def test_framed_sees_everything() -> None:
    s = gloss.Scene(
        lights=[gloss.Light.ambient(1.0)],
        objects=[gloss.Object(gloss.shapes.cube(), transform=gloss.Transform(translate=[40, 0, 0]))],
        width=64,
        height=64,
    )
    with pytest.warns(gloss.RenderWarning, match="nothing was drawn"):
        assert (gloss.render(s).depth < 1).sum() == 0  # off screen
    framed = gloss.render(s.framed()).depth
    covered = framed < 1
    assert covered.sum() > 200
    assert not covered[0].any() and not covered[-1].any()  # inside the frame


def test_model_files_load_alone(tmp_path: Path) -> None:
    obj = tmp_path / "tri.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    s = gloss.Scene.load(obj)
    assert (s.width, s.height) == (800, 600)
    assert s.objects[0].name == "tri"
    assert (gloss.render(s, width=80, height=60).depth < 1).any()


def test_gltf_and_glb_from_the_shared_assets() -> None:
    if not SHARED_ASSETS.is_dir():
        pytest.skip(f"skipped: {SHARED_ASSETS} is missing (the shared test assets)")
    models = sorted(SHARED_ASSETS.rglob("*.glb"))[:1] + sorted(SHARED_ASSETS.rglob("*.gltf"))[:1]
    assert models, f"no glTF files under {SHARED_ASSETS}"
    for m in models:
        s = gloss.Scene.load(m)
        assert s.objects, m
        assert (gloss.render(s, width=64, height=48).depth < 1).any(), m


def test_base_dir_resolves_relative_paths(tmp_path: Path) -> None:
    from PIL import Image

    Image.fromarray(np.full((4, 4, 3), 200, np.uint8)).save(tmp_path / "grey.png")
    text = TOML.replace('texture = { procedural = "checker", size = 32, filter = "ewa" }', 'texture = { image = "grey.png" }')
    with pytest.raises(gloss.SceneError) as e:
        gloss.Scene.from_toml(text)
    assert e.value.key == "objects[0].texture.image"
    assert gloss.Scene.from_toml(text, base_dir=tmp_path).objects


def test_a_scene_with_base_dir_is_sandboxed_in_it(tmp_path: Path) -> None:
    from PIL import Image

    inside, outside = tmp_path / "scene", tmp_path / "outside"
    inside.mkdir()
    outside.mkdir()
    Image.fromarray(np.full((4, 4, 3), 200, np.uint8)).save(outside / "grey.png")
    Image.fromarray(np.full((4, 4, 3), 100, np.uint8)).save(inside / "ok.png")
    (inside / "link.png").symlink_to(outside / "grey.png")
    for ref, why in [
        ("../outside/grey.png", "climbs out"),
        (str(outside / "grey.png"), "absolute path"),
        ("link.png", "symbolic link"),
    ]:
        text = TOML.replace(
            'texture = { procedural = "checker", size = 32, filter = "ewa" }',
            f"texture = {{ image = {ref!r} }}".replace("'", '"'),
        )
        with pytest.raises(gloss.SceneError) as e:
            gloss.Scene.from_toml(text, base_dir=inside)
        assert e.value.key == "objects[0].texture.image", e.value
        assert why in str(e.value) and "sandbox" in str(e.value), e.value
        # The dict form is sandboxed the same way.
        with pytest.raises(gloss.SceneError):
            gloss.Scene.from_dict({"objects": [{"mesh": {"shape": "cube"}, "texture": {"image": ref}}]}, base_dir=inside)
        # Opted out: one's own scene reads the file.
        assert gloss.Scene.from_toml(text, base_dir=inside, sandbox=False).objects
    ok = {"objects": [{"mesh": {"shape": "cube"}, "texture": {"image": "ok.png"}}]}
    assert gloss.Scene.from_dict(ok, base_dir=inside).objects
    assert gloss.Scene(objects=[ok["objects"][0]], base_dir=inside).objects
    with pytest.raises(gloss.SceneError):
        gloss.Scene(objects=[{"mesh": {"shape": "cube"}, "texture": {"image": "../outside/grey.png"}}], base_dir=inside)
    # Scene.load of a file from others: sandboxed in the file's folder on request.
    escape = inside / "escape.toml"
    escape.write_text('[[objects]]\nmesh = { shape = "cube" }\ntexture = { image = "../outside/grey.png" }\n')
    with pytest.raises(gloss.SceneError) as e:
        gloss.Scene.load(escape, sandbox=True)
    assert e.value.key == "objects[0].texture.image" and "sandbox" in str(e.value), e.value
    assert gloss.Scene.load(escape).objects  # one's own file, as gloss render reads it
    obj = inside / "model.obj"
    obj.write_text("mtllib ../outside/evil.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (outside / "evil.mtl").write_text("newmtl m\nKd 1 0 0\n")
    with pytest.raises(gloss.GlossError, match="sandbox"):
        gloss.Scene.load(obj, sandbox=True)


def test_pieces_compare_and_show_their_tables() -> None:
    assert gloss.Camera(fov=30) == gloss.Camera(fov=30)
    assert gloss.Camera(fov=30) != gloss.Camera(fov=31)
    assert gloss.Material(kd=0.5).to_dict() == {"kd": 0.5}
    assert "fov=30" in repr(gloss.Camera(fov=30))
    bump = gloss.Bump(gloss.Texture(procedural="lecture_bump", scale=[2, 2]), strength=0.5)
    assert bump.to_dict() == {"procedural": "lecture_bump", "scale": [2, 2], "strength": 0.5}
    nm = gloss.NormalMap(gloss.Texture(procedural="checker", scale=[3, 3]), scale=0.5)
    assert nm.to_dict() == {"procedural": "checker", "uv_scale": [3, 3], "scale": 0.5}
