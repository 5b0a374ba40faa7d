"""gloss.passes: the library's diagnostic passes as NumPy arrays, the same
pixels as `gloss render --pass` writes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import gloss
from conftest import run_cli


def test_every_pass_has_the_frame_shape_and_its_known_values() -> None:
    p = gloss.passes(None, list(gloss.PASSES), width=80, height=60)
    assert sorted(p) == sorted(gloss.PASSES)
    # gloss.PASSES is the library's whole list: one more name is refused.
    with pytest.raises(gloss.ArgumentError) as known:
        gloss.passes(None, ["?"])
    assert str(known.value).endswith("(one of " + ", ".join(gloss.PASSES) + ")")
    for name, a in p.items():
        assert a.shape == (60, 80, 4) and a.dtype == np.float32, name
    seen = p["depth"][..., 3] == 1.0
    assert 0.2 < seen.mean() < 1.0  # the teapot and its floor, and the sky
    # Where something is seen every pass but the texture ones says so; the
    # barycentrics sum to 1, the normals are unit, facing is ±1.
    b = p["barycentric"][seen][:, :3]
    assert np.allclose(b.sum(axis=1), 1.0, atol=1e-5)
    n = p["normal"][seen][:, :3]
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-4)
    assert set(np.unique(p["facing"][seen][:, 0])) <= {-1.0, 1.0}
    assert (p["depth"][seen][:, 0] > 0).all()
    assert (p["depth"][~seen] == 0).all()
    # The object index names one of the scene's two objects.
    assert set(np.unique(p["triangle_id"][seen][:, 0])) == {0.0, 1.0}
    # The wireframes are pictures: opaque everywhere.
    assert (p["wireframe"][..., 3] == 1.0).all()


def test_the_commands_pass_picture_shows_the_same_pixels(tmp_path: Path) -> None:
    from PIL import Image

    out = tmp_path / "t.png"
    run_cli("render", "--size", "64x48", "--pass", "facing", "-o", str(out))
    shown = np.asarray(Image.open(tmp_path / "t.facing.png").convert("RGBA"))
    facing = gloss.passes(None, ["facing"], width=64, height=48)["facing"]
    # Green where the library says front, red where back, clear elsewhere.
    want = np.zeros((48, 64, 4), np.uint8)
    want[facing[..., 0] == 1.0] = [26, 204, 51, 255]
    want[facing[..., 0] == -1.0] = [230, 38, 26, 255]
    assert (facing[..., 3] == 1.0).sum() > 1000
    assert np.array_equal(shown, want)


def test_an_unknown_pass_is_an_argument_error() -> None:
    with pytest.raises(gloss.ArgumentError, match="unknown pass 'wires'.*depth"):
        gloss.passes(None, ["wires"])
