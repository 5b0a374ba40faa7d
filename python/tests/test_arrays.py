"""Meshes and textures from NumPy arrays equal the same from files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import gloss
from conftest import assert_same_image

# A little house: a square and a roof triangle, in the xy plane facing +z,
# each corner its own vertex so OBJ and arrays index alike.
POSITIONS = np.array(
    [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, -1, 0], [1, 1, 0], [-1, 1, 0], [-1, 1, 0], [1, 1, 0], [0, 2, 0]],
    dtype=np.float64,
)
UVS = np.array([[0, 0], [1, 0], [1, 1], [0, 0], [1, 1], [0, 1], [0, 1], [1, 1], [0.5, 1.5]], np.float32)
NORMALS = np.tile([0.0, 0.2, 1.0], (9, 1))
FACES = np.arange(9, dtype=np.uint16).reshape(3, 3)


def obj_text() -> str:
    lines = [f"v {x} {y} {z}" for x, y, z in POSITIONS]
    lines += [f"vt {u} {v}" for u, v in UVS]
    lines += [f"vn {x} {y} {z}" for x, y, z in NORMALS]
    lines += [f"f {a+1}/{a+1}/{a+1} {b+1}/{b+1}/{b+1} {c+1}/{c+1}/{c+1}" for a, b, c in FACES]
    return "\n".join(lines) + "\n"


def scene_with(mesh: object, texture: gloss.Texture) -> gloss.Scene:
    return gloss.Scene(
        camera=gloss.Camera(eye=[0.3, 0.5, 4]),
        lights=[gloss.Light.ambient(0.3), gloss.Light.point([1, 2, 3])],
        objects=[gloss.Object(mesh, texture=texture, name="house")],  # type: ignore[arg-type]
        width=96,
        height=96,
    )


def test_mesh_from_arrays_equals_the_obj(tmp_path: Path) -> None:
    obj = tmp_path / "house.obj"
    obj.write_text(obj_text())
    tex = gloss.Texture(procedural="uv_grid", size=64)
    from_file = gloss.render(scene_with(str(obj), tex)).rgb
    for order in ("C", "F"):
        mesh = gloss.Mesh(
            np.asarray(POSITIONS, order=order), np.asarray(FACES, order=order),
            normals=np.asarray(NORMALS, order=order), uvs=np.asarray(UVS, order=order), name="house",
        )
        assert_same_image(gloss.render(scene_with(mesh, tex)).rgb, from_file, f"mesh-{order}", tmp_path)
    loaded = gloss.Mesh.load_obj(str(obj))
    assert np.array_equal(loaded.positions, POSITIONS.astype(np.float32))
    assert np.array_equal(loaded.faces, FACES)


def test_mesh_round_trips_its_arrays() -> None:
    m = gloss.Mesh(POSITIONS, FACES, normals=NORMALS, uvs=UVS, tangents=np.tile([1, 0, 0, 1], (9, 1)))
    assert m.positions.dtype == np.float32 and m.faces.dtype == np.uint32
    assert np.array_equal(m.faces, FACES)
    assert np.allclose(np.linalg.norm(m.normals, axis=1), 1.0)  # normalised
    assert m.tangents is not None and m.tangents.shape == (9, 4)
    bare = gloss.Mesh(POSITIONS, FACES)
    assert bare.normals is None and bare.uvs is None and bare.tangents is None
    assert repr(bare) == "gloss.Mesh('mesh', 9 vertices, 3 triangles)"


def test_shape_meshes_through_arrays_render_as_the_shape(tmp_path: Path) -> None:
    t = gloss.shapes.teapot(level=4)
    copy = gloss.Mesh(t.positions, t.faces, normals=t.normals, uvs=t.uvs, name="teapot")
    tex = gloss.Texture(procedural="checker", size=32)
    assert_same_image(
        gloss.render(scene_with(copy, tex)).rgb, gloss.render(scene_with(t, tex)).rgb, "teapot", tmp_path
    )


def test_texture_from_an_array_equals_the_png(tmp_path: Path) -> None:
    from PIL import Image

    rng = np.random.default_rng(7)
    pixels = rng.integers(0, 256, (32, 48, 3), dtype=np.uint8)
    Image.fromarray(pixels).save(tmp_path / "t.png")
    mesh = gloss.Mesh(POSITIONS, FACES, uvs=UVS)
    a = gloss.render(scene_with(mesh, gloss.Texture(str(tmp_path / "t.png"), filter="trilinear"))).rgb
    b = gloss.render(scene_with(mesh, gloss.Texture(pixels, filter="trilinear"))).rgb
    assert_same_image(b, a, "texture-array", tmp_path)
    native_file = gloss.Texture(str(tmp_path / "t.png")).native()
    native_array = gloss.Texture(pixels).native()
    assert native_file.levels == native_array.levels == 6
    for k in range(native_file.levels):
        assert np.array_equal(native_file.level(k), native_array.level(k))
    assert native_array.level(5).shape == (1, 1, 4)
    # RGBA and linear uint8, float arrays and a grey (H, W) array.
    rgba = np.dstack([pixels, np.full((32, 48), 128, np.uint8)])
    assert gloss.Texture(rgba).native().level(0)[0, 0, 3] == pytest.approx(128 / 255)
    lin = gloss.Texture(pixels, color_space="linear").native().level(0)
    assert lin[0, 0, 0] == pytest.approx(pixels[0, 0, 0] / 255)
    f = gloss.Texture(pixels.astype(np.float64) / 255).native().level(0)
    assert np.allclose(f[..., :3], pixels / 255) and (f[..., 3] == 1).all()
    assert gloss.Texture(pixels[..., 0]).native().width == 48


def test_array_textures_in_bump_and_normal_maps() -> None:
    # A diffuse plane facing the light head-on is one flat colour;
    # a height ramp across it (bump) or a tilted normal map changes that.
    def plane(**maps: object) -> np.ndarray:
        s = gloss.Scene(
            camera=gloss.Camera(eye=[0, 0, 3]),
            lights=[gloss.Light.directional([0, 0, -1])],
            objects=[
                gloss.Object(
                    gloss.shapes.plane(),
                    transform=gloss.Transform(rotate=[90, 0, 0]),
                    material=gloss.Material(ks=0),
                    **maps,  # type: ignore[arg-type]
                )
            ],
            width=64,
            height=64,
        )
        return gloss.render(s).linear[24:40, 24:40, :3]

    flat = plane()
    assert np.ptp(flat) == 0.0
    ramp = np.sin(np.linspace(0, 6 * np.pi, 64, dtype=np.float32))[None, :].repeat(64, 0) * 0.5 + 0.5
    bumped = plane(bump=gloss.Bump(gloss.Texture(ramp), strength=0.2))
    assert np.ptp(bumped) > 0.01
    tilted = np.zeros((8, 8, 3), np.uint8)
    tilted[...] = [200, 128, 255]  # a normal leaning towards +u
    mapped = plane(normal_map=gloss.NormalMap(gloss.Texture(tilted)))
    assert not np.array_equal(mapped, flat)


def test_trimesh_round_trip() -> None:
    import trimesh

    box = trimesh.creation.box()
    m = gloss.Mesh.from_trimesh(box)
    assert (m.vertex_count, m.triangle_count) == (len(box.vertices), len(box.faces))
    back = m.to_trimesh()
    assert np.allclose(back.vertices, box.vertices) and np.array_equal(back.faces, box.faces)
    frame = gloss.render(
        gloss.Scene(lights=[gloss.Light.ambient(1.0)], objects=[gloss.Object(m)], width=32, height=32).framed()
    )
    assert (frame.depth < 1).sum() > 100


def test_height_and_normal_maps_from_uint8_arrays_are_read_linear() -> None:
    grey = np.full((4, 4), 128, np.uint8)
    assert gloss.Texture(grey).native().level(0)[0, 0, 0] == pytest.approx(0.2158605)  # colour: sRGB
    assert gloss.Bump(gloss.Texture(grey))._texture.native().level(0)[0, 0, 0] == pytest.approx(128 / 255)
    assert gloss.NormalMap(gloss.Texture(grey))._texture.native().level(0)[0, 0, 0] == pytest.approx(128 / 255)
    given = gloss.Bump(gloss.Texture(grey, color_space="srgb"))
    assert given._texture.native().level(0)[0, 0, 0] == pytest.approx(0.2158605)


# Environments from arrays: the same pixels as from image files, every layout.
def env_scene(environment: gloss.Environment) -> gloss.Scene:
    ball = gloss.Object(
        gloss.shapes.uv_sphere(),
        material=gloss.Material(kd=0.1, ks=0),
        reflection=gloss.Reflection(environment, reflectivity=0.9),
    )
    return gloss.Scene(
        camera=gloss.Camera(eye=[0.4, 0.3, 2.6], fov=70),
        lights=[gloss.Light.ambient(0.2)],
        objects=[ball],
        environment=environment,
        width=96,
        height=72,
    )


def sky(h: int, w: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.integers(0, 256, (h, w, 3), dtype=np.uint8)


def save_png(path: Path, pixels: np.ndarray) -> str:
    PIL = pytest.importorskip("PIL.Image")
    PIL.fromarray(pixels).save(path)
    return str(path)


def test_environment_from_arrays_equals_the_images(tmp_path: Path) -> None:
    pano = sky(32, 64, 1)
    for kind in ("sphere", "cylinder"):
        from_file = gloss.render(env_scene(gloss.Environment(**{kind: save_png(tmp_path / f"{kind}.png", pano)}))).rgb
        from_array = gloss.render(env_scene(gloss.Environment(**{kind: pano}))).rgb
        assert_same_image(from_array, from_file, f"env-{kind}", tmp_path)
        assert len(np.unique(from_array.reshape(-1, 3), axis=0)) > 100  # the sky is seen, not a blank
    faces = [sky(16, 16, 10 + k) for k in range(6)]
    folder = tmp_path / "cube"
    folder.mkdir()
    for name, face in zip(("px", "nx", "py", "ny", "pz", "nz"), faces):
        save_png(folder / f"{name}.png", face)
    from_files = gloss.render(env_scene(gloss.Environment(cube=str(folder) + "/"))).rgb
    for given in (faces, np.stack(faces)):
        assert_same_image(gloss.render(env_scene(gloss.Environment(cube=given))).rgb, from_files, "env-cube", tmp_path)
    cross = np.zeros((48, 64, 3), np.uint8)  # a horizontal cross of 16-texel faces
    for (col, row), face in zip([(2, 1), (0, 1), (1, 0), (1, 2), (1, 1), (3, 1)], faces):
        cross[row * 16 : row * 16 + 16, col * 16 : col * 16 + 16] = face
    from_cross_file = gloss.render(env_scene(gloss.Environment(cross=save_png(tmp_path / "cross.png", cross)))).rgb
    assert_same_image(gloss.render(env_scene(gloss.Environment(cross=cross))).rgb, from_cross_file, "env-cross", tmp_path)
    assert_same_image(from_cross_file, from_files, "env-cross-is-the-cube", tmp_path)


def test_environment_arrays_in_float_are_linear(tmp_path: Path) -> None:
    pano = sky(32, 64, 2)
    as_u8 = gloss.render(env_scene(gloss.Environment(sphere=pano, color_space="linear"))).rgb
    as_f32 = gloss.render(env_scene(gloss.Environment(sphere=pano.astype(np.float64) / 255))).rgb
    assert_same_image(as_f32, as_u8, "env-float", tmp_path)
    srgb = gloss.render(env_scene(gloss.Environment(sphere=pano))).rgb
    assert not np.array_equal(srgb, as_u8)  # the colour space is not ignored
    # HDR values above 1 reach the frame's linear values (nothing clipped on the way in).
    bright = np.full((8, 16, 3), 4.0, np.float32)
    f = gloss.render(env_scene(gloss.Environment(sphere=bright)))
    assert np.allclose(f.linear[0, 0, :3], 4.0)


def test_environment_array_errors() -> None:
    faces = [np.zeros((8, 8, 3), np.uint8)] * 5
    with pytest.raises(gloss.TextureError, match="5 arrays given, 6 needed"):
        gloss.Environment(cube=faces)
    with pytest.raises(gloss.TextureError, match="must be square"):
        gloss.Environment(cube=faces + [np.zeros((8, 4, 3), np.uint8)])
    with pytest.raises(gloss.TextureError, match="cross"):
        gloss.Environment(cross=np.zeros((10, 10, 3), np.uint8))
    with pytest.raises(gloss.TextureError, match="exactly one"):
        gloss.Environment(sphere=np.zeros((4, 8, 3), np.uint8), cube="sky/")
    with pytest.raises(gloss.TextureError, match="NaN"):
        gloss.Environment(sphere=np.full((4, 8, 3), np.nan, np.float32))
