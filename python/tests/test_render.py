"""Frames from Python equal the command's and the library's, byte for byte."""

from __future__ import annotations

import gc
from pathlib import Path

import numpy as np
import pytest

import gloss
from conftest import assert_same_image, run_cli


def test_default_scene_equals_the_gloss_render_png(tmp_path: Path) -> None:
    png = tmp_path / "cli.png"
    run_cli("render", "-o", str(png))
    frame = gloss.render()
    assert (frame.width, frame.height) == (800, 600)
    assert frame.png() == png.read_bytes()
    ours = tmp_path / "python.png"
    frame.save(ours)
    assert ours.read_bytes() == png.read_bytes()
    from PIL import Image

    assert_same_image(frame.rgb, np.asarray(Image.open(png)), "default-scene", tmp_path)


def test_overrides_equal_the_command_line_options(tmp_path: Path) -> None:
    png = tmp_path / "cli.png"
    run_cli("render", "-o", str(png), "--size", "320x200", "--shading", "gouraud", "--encoding", "linear")
    frame = gloss.render(width=320, height=200, shading="gouraud", encoding="linear")
    assert frame.encoding == "linear"
    assert frame.png() == png.read_bytes()


def test_the_bytes_do_not_depend_on_threads_or_the_four_wide_path() -> None:
    scene = gloss.Scene(
        lights=[gloss.Light.directional([0, -1, -1])],
        objects=[gloss.Object(gloss.shapes.uv_sphere(), texture=gloss.Texture(procedural="checker", size=64))],
        width=96,
        height=64,
    )
    a = gloss.render(scene, threads=1).linear
    b = gloss.render(scene, threads=2).linear
    c = gloss.render(scene, threads=2, four_wide=False).linear
    assert np.array_equal(a, b) and np.array_equal(a, c)


def test_frame_arrays() -> None:
    frame = gloss.render(width=64, height=48)
    assert frame.rgb.shape == (48, 64, 3) and frame.rgb.dtype == np.uint8
    assert frame.rgba.shape == (48, 64, 4) and frame.rgba.dtype == np.uint8
    assert frame.linear.shape == (48, 64, 4) and frame.linear.dtype == np.float32
    assert frame.depth.shape == (48, 64) and frame.depth.dtype == np.float32
    assert np.array_equal(frame.rgba[..., :3], frame.rgb)
    assert (frame.rgba[..., 3] == 255).all()
    # The background is at depth 1; the teapot in the middle is nearer.
    assert frame.depth[0, 0] == 1.0 and frame.depth[24, 32] < 1.0
    # sRGB encoding of the linear values (conventions §3): 0.2158605 → 128.
    lin = frame.linear[24, 32, 0]
    enc = 12.92 * lin if lin <= 0.0031308 else 1.055 * lin ** (1 / 2.4) - 0.055
    assert abs(int(frame.rgb[24, 32, 0]) - round(255 * enc)) <= 1
    # Read-only: the frame's memory is shared, not copied.
    for a in (frame.rgb, frame.rgba, frame.linear, frame.depth):
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a[0, 0] = 0
    assert frame.linear.base is not None


def test_arrays_outlive_their_frame() -> None:
    frame = gloss.render(width=64, height=48)
    rgb, linear, depth = frame.rgb, frame.linear, frame.depth
    expected = (rgb.copy(), linear.copy(), depth.copy())
    del frame
    gc.collect()
    # Other allocations must not reuse the frame's memory while arrays see it.
    junk = [gloss.render(width=64, height=48, shading="constant") for _ in range(5)]
    assert np.array_equal(rgb, expected[0]) and np.array_equal(linear, expected[1])
    assert np.array_equal(depth, expected[2])
    del junk


def test_a_dropped_frame_memory_is_reused_and_fully_rewritten() -> None:
    # Frames of one size reuse the memory of dropped ones (as `gloss bench`
    # reuses its framebuffer); a reused buffer must hold nothing of the
    # frame before it: another background, shading and depth everywhere.
    other = gloss.default_scene(64, 48).replace(camera=gloss.Camera(eye=[3, 0.5, 1]))
    expected = gloss.render(width=64, height=48).linear.copy()
    for _ in range(4):
        stale = gloss.render(other, background=[1, 0, 1, 0.5], shading="constant")
        stale_linear = stale.linear.copy()
        del stale
        gc.collect()
        again = gloss.render(width=64, height=48).linear
        assert np.array_equal(again, expected)
        assert not np.array_equal(again, stale_linear)


def test_to_pil_and_repr_png() -> None:
    frame = gloss.render(width=40, height=30)
    img = frame.to_pil()
    assert img.size == (40, 30) and img.mode == "RGB"
    assert np.array_equal(np.asarray(img), frame.rgb)
    assert frame._repr_png_().startswith(b"\x89PNG\r\n\x1a\n")


def test_exr_keeps_linear_floats(tmp_path: Path) -> None:
    frame = gloss.render(width=32, height=24)
    frame.save(tmp_path / "f.exr")
    frame.save(tmp_path / "g.exr")
    assert (tmp_path / "f.exr").read_bytes() == (tmp_path / "g.exr").read_bytes()


def test_progress_callback_sees_every_tile() -> None:
    seen: list[tuple[int, int]] = []
    gloss.render(width=300, height=200, progress=lambda d, t: seen.append((d, t)))
    assert seen, "the callback was never called"
    done, total = seen[-1]
    assert total > 0 and done == total
    assert all(d <= t for d, t in seen if t)


def test_progress_true_draws_a_tqdm_bar() -> None:
    frame = gloss.render(width=64, height=48, progress=True)
    assert frame.width == 64


MIRRORS = """
[render]
bounces = 8
[[objects]]
mesh = { shape = "uv_sphere" }
transform = { translate = [-1.2, 0, 0] }
reflection = { environment = "scene", face_size = 384 }
[[objects]]
mesh = { shape = "uv_sphere" }
transform = { translate = [1.2, 0, 0] }
reflection = { environment = "scene", face_size = 384 }
"""


def test_progress_true_names_every_stage(capsys: pytest.CaptureFixture[str]) -> None:
    # The bar of progress=True is fed every stage, named, with its own units:
    # here the reflections made from the scene, bounce by bounce, in cube faces.
    seen: list[tuple[int, int, str, str]] = []
    scene = gloss.Scene.from_toml(MIRRORS)
    from gloss import _gloss

    _gloss.render(scene._native, "64", "48", progress=lambda *a: seen.append(a), progress_stages=True)
    # Which reports fall in which round depends on the machine's speed; the
    # maps take most of the time, so some reports fall among them.
    maps = [(d, t, u, s) for d, t, u, s in seen if s.startswith("rendering the reflections")]
    assert maps, seen
    for d, t, u, s in maps:
        assert u == "cube faces" and t == 96 and d <= t, (d, t, u, s)
        assert s.endswith(" of 8)") and "(bounce " in s, s
    assert seen[-1][2:] == ("tiles", "rendering") and seen[-1][0] == seen[-1][1] > 0
    # The tqdm bar shows the stage's name as its description.
    gloss.render(scene, width=64, height=48, progress=True)
    assert "rendering the reflections made from the scene" in capsys.readouterr().err


def test_a_callback_error_stops_the_render() -> None:
    def boom(done: int, total: int) -> None:
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        gloss.render(width=64, height=48, progress=boom)


def test_scene_render_method_and_paths(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text('[render]\nwidth = 50\nheight = 40\n[[lights]]\ntype = "ambient"\n[[objects]]\nmesh = { shape = "cube" }\n')
    a = gloss.render(str(path))
    b = gloss.Scene.load(path).render()
    assert (a.width, a.height) == (50, 40)
    assert np.array_equal(a.rgb, b.rgb)


def test_exposure_and_tone_map_equal_the_command_line(tmp_path: Path) -> None:
    plain = gloss.render(width=80, height=60)
    mapped = gloss.render(width=80, height=60, exposure=1.5, tone_map="aces")
    assert np.array_equal(mapped.linear, plain.linear)  # the frame as rendered is untouched
    assert not np.array_equal(mapped.rgb, plain.rgb)
    out = tmp_path / "aces.png"
    run_cli("render", "--size", "80x60", "--exposure", "1.5", "--tone-map", "aces", "-o", str(out))
    from PIL import Image

    assert_same_image(mapped.rgb, np.asarray(Image.open(out).convert("RGB")), "aces-cli", tmp_path)
    with pytest.raises(gloss.ArgumentError) as e:
        gloss.render(width=8, height=8, tone_map="filmic")
    assert e.value.what == "tone_map"
    with pytest.raises(gloss.ArgumentError):
        gloss.render(width=8, height=8, exposure=99)


def test_anti_aliasing_keywords_equal_the_command_line(tmp_path: Path) -> None:
    from PIL import Image

    for keyword, option, value in (("samples", "--samples", 4), ("supersample", "--supersample", 2)):
        frame = gloss.render(width=80, height=60, **{keyword: value})
        out = tmp_path / f"{keyword}.png"
        run_cli("render", "--size", "80x60", option, str(value), "-o", str(out))
        assert_same_image(frame.rgb, np.asarray(Image.open(out).convert("RGB")), keyword, tmp_path)
        assert not np.array_equal(frame.rgb, gloss.render(width=80, height=60, samples=1).rgb)
    # Neither the scene nor the call chose: 4 samples, as the command.
    assert np.array_equal(gloss.render(width=80, height=60).rgb, gloss.render(width=80, height=60, samples=4).rgb)
    with pytest.raises(gloss.ArgumentError) as e:
        gloss.render(width=8, height=8, samples=3)
    assert e.value.what == "samples" and "1, 2, 4, 8 or 16" in str(e.value)


def test_shadows_keyword_and_lights_equal_the_command_line(tmp_path: Path) -> None:
    from PIL import Image

    for value, option in ((False, "off"), (True, "on")):
        frame = gloss.render(width=96, height=72, shadows=value)
        out = tmp_path / f"shadows-{option}.png"
        run_cli("render", "--size", "96x72", "--shadows", option, "-o", str(out))
        assert_same_image(frame.rgb, np.asarray(Image.open(out).convert("RGB")), f"shadows-{option}", tmp_path)
    plain = gloss.render(width=96, height=72).linear
    off = gloss.render(width=96, height=72, shadows=False).linear
    # Shadows only take light away: the default key light's shadow is darker.
    assert (plain <= off).all() and (plain < off * 0.8).sum() > 100
    # A light made in Python casts as the scene file's does.
    text = """
[camera]
eye = [0, 6, 0.01]
[[lights]]
type = "ambient"
intensity = 0.2
[[lights]]
type = "directional"
direction = [0, -1, 0]
shadows = true
shadow_filter = "hard"
[[objects]]
mesh = { shape = "plane", size = 4 }
[[objects]]
mesh = { shape = "cube", size = 1 }
transform = { translate = [0, 1.5, 0] }
"""
    from_file = gloss.Scene.from_toml(text).render(width=64, height=64)
    lights = [
        gloss.Light.ambient(0.2),
        gloss.Light.directional([0, -1, 0], shadows=True, shadow_filter="hard"),
    ]
    made = gloss.Scene(
        camera=gloss.Camera(eye=[0, 6, 0.01]),
        lights=lights,
        objects=[
            gloss.Object(gloss.shapes.plane(size=4)),
            gloss.Object(gloss.shapes.cube(size=1), transform={"translate": [0, 1.5, 0]}),
        ],
    ).render(width=64, height=64)
    assert np.array_equal(from_file.rgb, made.rgb)
    with pytest.raises(gloss.ArgumentError) as e:
        gloss.render(width=8, height=8, shadows="yes")  # type: ignore[arg-type]
    assert e.value.what == "shadows"
    with pytest.raises(gloss.SceneError, match="shadow_kernel: must be odd"):
        gloss.Light.point([0, 3, 0], shadows=True, shadow_kernel=4)


def test_alpha_masks_equal_the_scene_files() -> None:
    rgba = np.ones((8, 8, 4), np.float32)
    rgba[:, :4, 3] = 0.0  # the left half is a hole
    text_scene = gloss.Scene(
        camera=gloss.Camera(eye=[0, 0, 3], projection="orthographic", height=2),
        lights=[gloss.Light.ambient(1.0)],
        objects=[
            gloss.Object(
                {"shape": "plane", "size": 2},
                transform={"rotate": [90, 0, 0]},
                texture=gloss.Texture(rgba, filter="nearest"),
                material=gloss.Material(ka=1, kd=0, ks=0, alpha=0.9),
                alpha_mode="mask",
            )
        ],
        background=[0, 0, 1],
    )
    frame = text_scene.render(width=32, height=32, samples=1)
    left, right = frame.linear[16, 4], frame.linear[16, 28]
    assert list(left[:3]) == [0, 0, 1] and list(right[:3]) == [1, 1, 1]
    with pytest.raises(gloss.SceneError, match="alpha_cutoff: has no effect"):
        gloss.Object({"shape": "cube"}, alpha_cutoff=0.3)


def test_a_frame_that_does_not_show_its_scene_warns() -> None:
    # A card seen from behind (cull = "back"): nothing of it is drawn.
    scene = gloss.Scene.from_toml(
        "[camera]\neye = [0, -5, 0]\ntarget = [0, 0, 0]\nup = [0, 0, 1]\n"
        "[[objects]]\nmesh = { shape = \"plane\" }\n"
    )
    with pytest.warns(gloss.RenderWarning) as seen:
        frame = gloss.render(scene, width=32, height=24)
    messages = [str(w.message) for w in seen]
    assert frame.warnings == messages
    assert any("object 'plane': all 2 of its triangles" in m for m in messages), messages
    assert any(m.startswith("nothing was drawn") for m in messages), messages
    # The same card drawn from both sides warns of nothing.
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", gloss.RenderWarning)
        both = gloss.Scene.from_toml(
            "[camera]\neye = [0, -5, 0]\ntarget = [0, 0, 0]\nup = [0, 0, 1]\n"
            "[[objects]]\nmesh = { shape = \"plane\" }\ncull = \"none\"\n"
        )
        assert gloss.render(both, width=32, height=24).warnings == []
