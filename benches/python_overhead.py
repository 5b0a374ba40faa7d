"""Python overhead: the llvmpipe benchmark's 100k-triangle Phong torus at
1920×1080 timed by `gloss bench` (the Rust figure: one `render_into` into a
kept framebuffer) and by `gloss.render` in a warm Python process (the whole
call), in interleaved rounds on one machine; the Python frame is checked
to be the same bytes as the one `gloss bench` rendered, so both time the
same work. Then what turning a frame into NumPy arrays costs.
benches/README.md ("Python") records the figures.

Run (after scripts/python-env and `cargo build --release -p gloss-cli`):
    .venv/bin/python benches/python_overhead.py [--rounds 7] [--frames 10] [--threads 2]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import gloss

ROOT = Path(__file__).resolve().parents[1]
EXPORT = Path(os.environ.get("GLOSS_SHARED", ROOT.parent / "shared")) / "bench" / "llvmpipe" / "export"


def bench_scene(export: Path, threads: int) -> str:
    """The export's Phong scene as a scene file, as gloss-llvmpipe builds it
    (crates/gloss-llvmpipe/src/lib.rs, `LlvmpipeExport::scene`)."""
    j = json.loads((export / "scene.json").read_text())
    m, base, cam = j["material"], j["material"]["base_colour"], j["camera"]
    light = j["light"]
    f32 = lambda x: float(np.float32(x))  # noqa: E731
    scene = {
        "render": {
            "width": j["image"]["width"], "height": j["image"]["height"], "threads": threads,
            "background": j["image"]["clear_colour_rgba"], "encoding": "linear",
        },
        "camera": {"eye": cam["eye"], "target": cam["target"], "up": cam["up"], "fov": cam["fovy_deg"],
                   "near": cam["near"], "far": cam["far"]},
        "lights": [
            {"type": "ambient", "color": [1, 1, 1]},
            {"type": "point", "position": light["position"], "color": light["colour"]},
        ],
        "objects": [{
            "name": "torus_100k", "mesh": str(export / "torus_100k.obj"), "shading": "phong", "cull": "back",
            "transform": {"matrix": j["model"]["matrix"]},
            # ka · base and kd · base in f32, as the Rust side multiplies them.
            "material": {"ka": [f32(f32(m["ka"]) * f32(c)) for c in base], "kd": [f32(f32(m["kd"]) * f32(c)) for c in base],
                         "ks": m["ks"], "shininess": m["shininess"], "model": "phong"},
        }],
    }
    return json.dumps(scene)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--cli", default=str(ROOT / "target" / "release" / "gloss"))
    a = ap.parse_args()
    if not (EXPORT / "scene.json").is_file():
        raise SystemExit(f"no llvmpipe export at {EXPORT} (set GLOSS_SHARED)")
    scene = gloss.Scene.from_json(bench_scene(EXPORT, a.threads))
    assert scene.objects[0].triangles == 100_000, scene.objects
    with tempfile.TemporaryDirectory() as d:
        rust_ms, py_ms, stage_ms = [], [], []
        for r in range(a.rounds):
            out = Path(d) / f"r{r}"
            subprocess.run(
                [a.cli, "bench", "--tris", "100k", "--modes", "phong", "--threads", str(a.threads),
                 "--frames", str(a.frames), "--warmup", "2", "--quiet-wait", "0", "--retries", "0",
                 "--json", str(out / "bench.json"), "--out", str(out)],
                check=True, capture_output=True, text=True,
            )
            rust_ms.append(json.loads((out / "bench.json").read_text())["rows"][0]["median_ms"])
            for _ in range(2):  # warm-up, as gloss bench has
                frame = gloss.render(scene)
            calls, stages = [], []
            for _ in range(a.frames):
                del frame  # the last frame goes back for reuse, as bench's kept framebuffer
                t = time.perf_counter()
                frame = gloss.render(scene)
                calls.append((time.perf_counter() - t) * 1e3)
                st = frame.stats
                stages.append(st["prepare_ms"] + st["setup_ms"] + st["tiles_ms"])
            py_ms.append(statistics.median(calls))
            stage_ms.append(statistics.median(stages))
            if r == 0:
                from PIL import Image

                theirs = np.asarray(Image.open(out / "phong_100k.png").convert("RGBA"))
                same = np.array_equal(frame.rgba, theirs)
                print(f"the Python frame {'IS' if same else 'is NOT'} byte-identical to gloss bench's frame")
        conv: dict = {"linear": [], "depth": [], "rgba (encode)": [], "rgb (after rgba)": []}
        for _ in range(a.frames):
            f = gloss.render(scene)
            for name, get in (("linear", lambda: f.linear), ("depth", lambda: f.depth),
                              ("rgba (encode)", lambda: f.rgba), ("rgb (after rgba)", lambda: f.rgb)):
                t = time.perf_counter()
                get()
                conv[name].append((time.perf_counter() - t) * 1e3)
            del f
    ratios = [p / q for p, q in zip(py_ms, rust_ms)]
    print(f"100k Phong torus (the llvmpipe bench scene), 1920x1080, {a.threads} threads, "
          f"{a.rounds} interleaved rounds of {a.frames} frames (median of each round):")
    print("  gloss bench (Rust, render_into):  " + "  ".join(f"{x:.1f}" for x in rust_ms) + " ms")
    print("  gloss.render (Python, whole call): " + "  ".join(f"{x:.1f}" for x in py_ms) + " ms")
    print("  the same calls' own stage times:   " + "  ".join(f"{x:.1f}" for x in stage_ms) + " ms")
    print("  Python / Rust per round:           " + "  ".join(f"{x:.3f}" for x in ratios))
    print(f"  median Python / Rust: {statistics.median(ratios):.3f}  "
          f"(Rust {statistics.median(rust_ms):.1f} ms, Python {statistics.median(py_ms):.1f} ms)")
    print("frame → NumPy at 1920x1080 (first access; later ones are free), medians:")
    for name, v in conv.items():
        print(f"  .{name}: {statistics.median(v):.3f} ms")


if __name__ == "__main__":
    main()
