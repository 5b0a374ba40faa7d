"""Frame.trace: one pixel explained (docs/trace.md), as a dict of the trace's
JSON and as the text `gloss trace` prints; its bytes are the frame's."""

from __future__ import annotations

import numpy as np
import pytest

import gloss


def test_trace_bytes_are_the_frames_bytes() -> None:
    frame = gloss.render(None, width=64, height=48, samples=4)
    rng = np.random.default_rng(7)
    for _ in range(40):
        x, y = int(rng.integers(64)), int(rng.integers(48))
        t = frame.trace(x, y)
        assert t["pixel"] == [x, y]
        assert t["display"]["bytes"] == frame.rgba[y, x].tolist(), (x, y)
        assert len(t["samples"]) == 4  # the frame's own sample count


def test_trace_of_the_teapot_names_its_lighting_terms() -> None:
    frame = gloss.render(None, width=64, height=48, shading="phong")
    t = frame.trace(32, 24)
    surface = t["fragments"][0]["surface"]
    assert surface["object_name"] == "teapot"
    phong = surface["phong"]
    # N is unit; each light's diffuse term is kd·Il·max(N·L, 0) ≥ 0.
    assert abs(np.linalg.norm(phong["normal"]) - 1.0) < 1e-5
    assert phong["lights"] and all(min(light["diffuse"]) >= 0 for light in phong["lights"])
    text = frame.trace_text(32, 24)
    assert "Phong shading" in text and "kd·Il·max(N·L, 0)" in text


def test_a_pixel_outside_the_frame_is_an_error() -> None:
    frame = gloss.render(None, width=16, height=12)
    with pytest.raises(gloss.GlossError) as e:
        frame.trace(16, 0)
    assert "outside the 16×12 frame" in str(e.value)
