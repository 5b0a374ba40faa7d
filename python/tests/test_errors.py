"""Every broken input raises the documented class with its attributes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import gloss

TRI = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)


def test_scene_text_errors_name_file_line_column_key(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('[render]\nwidth = 64\n\n[camera]\nfov = "wide"\n')
    with pytest.raises(gloss.SceneError) as e:
        gloss.Scene.load(path)
    err = e.value
    assert isinstance(err, ValueError) and isinstance(err, gloss.GlossError)
    assert (err.path, err.line, err.column, err.key) == (str(path), 5, 7, "camera.fov")
    assert str(err).startswith(f"{path}:5:7: camera.fov:")

    with pytest.raises(gloss.SceneError) as e:
        gloss.Scene.from_toml("[render]\nwidht = 3\n")
    assert e.value.key == "render.widht"
    assert "width" in str(e.value)  # did you mean

    with pytest.raises(gloss.SceneError) as e:
        gloss.Scene.from_toml("[render\n")
    assert e.value.line == 1 and e.value.key is None


def test_dict_errors_name_the_key() -> None:
    with pytest.raises(gloss.SceneError) as e:
        gloss.Scene.from_dict({"objects": [{"mesh": {"shape": "cube"}, "shading": "shiny"}]})
    assert e.value.key == "objects[0].shading"
    assert e.value.path == "<dict>"


def test_pieces_are_checked_when_made() -> None:
    cases = [
        (lambda: gloss.Camera(near=-1), "near"),
        (lambda: gloss.Light("torch"), "type"),
        (lambda: gloss.Light("point"), "position"),  # a missing key is named too
        (lambda: gloss.Light.point([0, 0, 0], attenuation=[0, 0, 0]), "attenuation"),
        (lambda: gloss.Material(shininess=-2), "shininess"),
        (lambda: gloss.Texture(procedural="checker", filter="blurry"), "filter"),
        (lambda: gloss.Texture(procedural="checker", params={"squares": 3}), "params.squares"),
        (lambda: gloss.Object({"shape": "donut"}), "mesh.shape"),
        (lambda: gloss.Transform(scale=0), "scale"),
        (lambda: gloss.Bump(gloss.Texture(procedural="checker"), space="world"), "space"),
    ]
    for make, key in cases:
        with pytest.raises(gloss.SceneError) as e:
            make()
        assert e.value.key == key, (key, str(e.value))
        assert e.value.path is None and e.value.line is None
        assert key.split(".")[-1] in str(e.value), str(e.value)
        assert "objects[0]" not in str(e.value) and "lights[0]" not in str(e.value), str(e.value)


@pytest.mark.parametrize(
    "positions, faces, array, text",
    [
        (TRI[:, :2], [[0, 1, 2]], "positions", "shape (3, 2) is not (n, 3)"),
        (TRI, [[0, 1]], "faces", "shape (1, 2) is not (m, 3)"),
        (np.where(TRI == 1, np.nan, TRI), [[0, 1, 2]], "positions", "[1, 0] is NaN"),
        (np.where(TRI == 1, np.float32(np.inf), TRI), [[0, 1, 2]], "positions", "[1, 0] is inf"),
        (TRI.astype(np.float64) * 1e300, [[0, 1, 2]], "positions", "[1, 0] is inf"),
        (TRI, [[0, 1, 3]], "faces", "[0, 2] = 3 is not a vertex index (0 to 2; 3 vertices)"),
        (TRI, [[0, -1, 2]], "faces", "[0, 1] = -1 is not a vertex index"),
        (TRI, np.array([[0, 1, 2**64 - 1]], np.uint64), "faces", "[0, 2] = 18446744073709551615"),
        (TRI, [[0.0, 1.0, 2.0]], "faces", "dtype float64 is not an integer type"),
        (TRI.astype(str), [[0, 1, 2]], "positions", "is not a number type"),
    ],
)
def test_mesh_array_errors(positions: object, faces: object, array: str, text: str) -> None:
    with pytest.raises(gloss.MeshError) as e:
        gloss.Mesh(positions, faces)  # type: ignore[arg-type]
    assert e.value.array == array
    assert str(e.value).startswith(f"{array}: ") and text in str(e.value), str(e.value)


def test_optional_mesh_arrays_are_checked() -> None:
    with pytest.raises(gloss.MeshError, match=r"normals: \[1\] is zero"):
        gloss.Mesh(TRI, [[0, 1, 2]], normals=[[0, 0, 1], [0, 0, 0], [0, 0, 1]])
    with pytest.raises(gloss.MeshError, match="uvs: 2 rows for 3 vertices"):
        gloss.Mesh(TRI, [[0, 1, 2]], uvs=[[0, 0], [1, 0]])
    with pytest.raises(gloss.MeshError, match=r"tangents: \[2, 3\] is NaN"):
        gloss.Mesh(TRI, [[0, 1, 2]], tangents=[[1, 0, 0, 1], [1, 0, 0, 1], [1, 0, 0, np.nan]])


def test_texture_array_errors() -> None:
    with pytest.raises(gloss.TextureError) as e:
        gloss.Texture(np.zeros((4, 4, 2), np.uint8))
    assert e.value.array == "array" and "(height, width, 3)" in str(e.value)
    with pytest.raises(gloss.TextureError, match=r"\[1, 2, 0\] is NaN"):
        bad = np.zeros((2, 3, 3), np.float32)
        bad[1, 2, 0] = np.nan
        gloss.Texture(bad)
    with pytest.raises(gloss.TextureError, match="dtype int32"):
        gloss.Texture(np.zeros((2, 2, 3), np.int32))
    with pytest.raises(gloss.TextureError, match="both sides"):
        gloss.Texture(np.zeros((0, 4, 3), np.uint8))
    with pytest.raises(gloss.TextureError, match="exactly one"):
        gloss.Texture(np.zeros((2, 2, 3), np.uint8), image="x.png")


def test_missing_files_are_file_not_found(tmp_path: Path) -> None:
    for path in (tmp_path / "none.toml", tmp_path / "none.obj", tmp_path / "none.glb"):
        with pytest.raises(FileNotFoundError) as e:
            gloss.Scene.load(path)
        assert isinstance(e.value, gloss.GlossError)
        assert isinstance(e.value, gloss.GlossFileNotFoundError)
        assert e.value.filename == str(path) and e.value.path == str(path)
        assert e.value.errno == 2
    with pytest.raises(gloss.GlossOSError):
        gloss.Scene.load(tmp_path)  # a folder
    with pytest.raises(gloss.GlossOSError):
        gloss.render(width=8, height=8).save(tmp_path / "no" / "such" / "dir.png")


def test_broken_files_name_the_file(tmp_path: Path) -> None:
    obj = tmp_path / "bad.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nf 1 2 9\n")
    with pytest.raises(gloss.MeshError) as e:
        gloss.Mesh.load_obj(str(obj))
    assert e.value.path == str(obj) and e.value.line == 3
    with pytest.raises(gloss.MeshError) as e2:
        gloss.Scene.load(obj)
    assert (e2.value.path, e2.value.line) == (str(obj), 3)
    png = tmp_path / "bad.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\nthis is not a png")
    with pytest.raises(gloss.TextureError) as e3:
        gloss.Texture(str(png)).native()
    assert str(png) in str(e3.value)
    with pytest.raises(gloss.TextureError, match="unknown output format"):
        gloss.render(width=8, height=8).save(tmp_path / "f.gif")


def test_limits_and_arguments() -> None:
    with pytest.raises(gloss.LimitError) as e:
        gloss.render(width=16384, height=16384)
    assert isinstance(e.value, ValueError)
    with pytest.raises(gloss.ArgumentError):
        gloss.shapes.teapot(level=0)
    with pytest.raises(TypeError):
        gloss.render(42)  # type: ignore[arg-type]


# Every keyword of gloss.render is checked as the scene file checks its key,
# and every complaint is an ArgumentError whose `what` is the keyword.
@pytest.mark.parametrize(
    "keywords, what, text",
    [
        ({"width": 0}, "width", "render: width: must be between 1 and 16384, found 0"),
        ({"width": -1}, "width", "found -1"),
        ({"height": 10**30}, "height", "render: height: expected an integer, found 1" + "0" * 30),
        ({"width": 2.5}, "width", "expected an integer"),
        ({"width": True}, "width", "expected an integer"),
        ({"threads": -1}, "threads", "render: threads: must be between 0 and 4096, found -1"),
        ({"threads": 5000}, "threads", "found 5000"),
        ({"shading": "smooth"}, "shading", 'render: shading: unknown value "smooth"'),
        ({"filter": "blurry"}, "filter", 'render: filter: unknown filter "blurry"'),
        ({"max_anisotropy": 0.5}, "max_anisotropy", "must be between 1 and 64"),
        ({"encoding": "gamma"}, "encoding", 'unknown value "gamma"'),
        ({"background": [2, 0, 0, 5]}, "background", "render: background:"),
        ({"background": "red"}, "background", "found a string"),
    ],
)
def test_render_keyword_errors(keywords: dict, what: str, text: str) -> None:
    with pytest.raises(gloss.ArgumentError) as e:
        gloss.render(**{"width": 8, "height": 8, **keywords})
    assert isinstance(e.value, ValueError)
    assert e.value.what == what
    assert text in str(e.value), str(e.value)


def test_replace_checks_its_size() -> None:
    scene = gloss.default_scene(32, 24)
    with pytest.raises(gloss.ArgumentError) as e:
        scene.replace(width=0)
    assert e.value.what == "width" and str(e.value).startswith("replace: width:")
    with pytest.raises(gloss.ArgumentError):
        scene.replace(height=-3)
    assert scene.replace(width=40).width == 40


def test_a_model_alone_names_its_own_file_and_line(tmp_path: Path) -> None:
    obj = tmp_path / "bad.obj"
    obj.write_text("v 0 0 0\nv 1 0 x\nf 1 2 3\n")
    with pytest.raises(gloss.MeshError) as e:
        gloss.Scene.load(obj)
    assert (e.value.path, e.value.line) == (str(obj), 2)
    assert str(e.value) == f"{obj}:2: 'x' is not a number"
