"""Python overhead: the same frame rendered by the `gloss` command and by
`gloss.render`, interleaved, medians; then what turning a frame into NumPy
arrays costs. benches/README.md ("Python") records the figures.

Run (after scripts/python-env and `cargo build --release -p gloss-cli`):
    .venv/bin/python benches/python_overhead.py [--runs 15] [--threads 2]
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import gloss

ROOT = Path(__file__).resolve().parents[1]

# The 100k-triangle Phong torus at 1920×1080: 250 × 200 quads = 100 000 triangles.
SCENE = """
[render]
width = 1920
height = 1080
threads = {threads}

[camera]
eye = [0, 2.2, 3.2]

[[lights]]
type = "ambient"
intensity = 0.15

[[lights]]
type = "directional"
direction = [-0.5, -1, -0.6]

[[objects]]
mesh = {{ shape = "torus", major = 1, minor = 0.4, segments_major = 250, segments_minor = 200 }}
shading = "phong"
material = {{ kd = [0.7, 0.5, 0.3], ks = 0.4, shininess = 40 }}
"""


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=15)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--cli", default=str(ROOT / "target" / "release" / "gloss"))
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "torus.toml"
        path.write_text(SCENE.format(threads=a.threads))
        scene = gloss.Scene.load(path)
        assert scene.objects[0].triangles == 100_000, scene.objects
        gloss.render(scene, threads=a.threads)  # warm up the pool
        cli_ms, py_ms, stage_ms = [], [], []
        for _ in range(a.runs):
            out = subprocess.run(
                [a.cli, "render", str(path), "-o", str(Path(d) / "cli.png")],
                check=True, capture_output=True, text=True,
            ).stdout
            cli_ms.append(float(re.search(r"rendered in ([0-9.]+) ms", out).group(1)))  # type: ignore[union-attr]
            t = time.perf_counter()
            frame = gloss.render(scene, threads=a.threads)
            py_ms.append((time.perf_counter() - t) * 1e3)
            st = frame.stats
            stage_ms.append(st["prepare_ms"] + st["setup_ms"] + st["tiles_ms"])
        conv = {"linear": [], "depth": [], "rgba (encode)": [], "rgb (encode)": []}
        for _ in range(a.runs):
            f = gloss.render(scene, threads=a.threads)
            for name, get in (("linear", lambda: f.linear), ("depth", lambda: f.depth),
                              ("rgba (encode)", lambda: f.rgba), ("rgb (encode)", lambda: f.rgb)):
                t = time.perf_counter()
                get()
                conv[name].append((time.perf_counter() - t) * 1e3)
    cm, pm = statistics.median(cli_ms), statistics.median(py_ms)
    print(f"100k Phong torus, 1920x1080, {a.threads} threads, {a.runs} interleaved runs (medians):")
    print(f"  gloss render (the Rust command's render time): {cm:.1f} ms  [{min(cli_ms):.1f} – {max(cli_ms):.1f}]")
    print(f"  gloss.render (Python, whole call):             {pm:.1f} ms  [{min(py_ms):.1f} – {max(py_ms):.1f}]")
    sm = statistics.median(stage_ms)
    over = [p - s for p, s in zip(py_ms, stage_ms)]
    print(f"  Python / Rust command: {pm / cm:.3f} (the command is a fresh process: cold pool and pages)")
    print(f"  the same Python calls, the renderer's own stage times: {sm:.1f} ms")
    print(f"  Python call − stages (framebuffer, thread, checks, GIL): median {statistics.median(over):.2f} ms"
          f" = {statistics.median(over) / sm:.1%} of the stages")
    print("frame → NumPy at 1920x1080 (first access; later ones are free):")
    for name, v in conv.items():
        print(f"  .{name}: {statistics.median(v):.3f} ms")
    assert frame.width == 1920


if __name__ == "__main__":
    main()
