"""What multisampling costs llvmpipe: the benchmark torus (the shared
harness's scene, shaders and camera) drawn into a 1-sample and an N-sample
framebuffer, the N-sample one resolved into a 1-sample one, as Gloss's
frame is. It is the yardstick for the cost of Gloss's own MSAA
(benches/README.md, "MSAA against llvmpipe's").

Needs the harness's Python environment (shared/bench/llvmpipe/README.md:
EGL + Mesa, and a venv with moderngl and numpy):

    LP_NUM_THREADS=2 VENV/bin/python benches/llvmpipe_msaa.py --samples 1,4 --mode phong --tris 100k

Prints one line per sample count: median and minimum ms of clear + draw
(+ resolve) + glFinish over --frames frames after --warmup.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

HARNESS = Path(__file__).resolve().parents[2] / "shared" / "bench" / "llvmpipe"
sys.path.insert(0, str(HARNESS))
os.environ.setdefault("GALLIUM_DRIVER", "llvmpipe")
os.environ.setdefault("LIBGL_ALWAYS_SOFTWARE", "1")

import bench  # noqa: E402  (the shared harness: scene, shaders, timing)
import moderngl  # noqa: E402


def framebuffer(ctx: "moderngl.Context", w: int, h: int, samples: int) -> "moderngl.Framebuffer":
    s = 0 if samples == 1 else samples
    color = ctx.renderbuffer((w, h), 4, dtype="f1", samples=s)
    depth = ctx.depth_renderbuffer((w, h), samples=s)
    return ctx.framebuffer([color], depth)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--samples", default="1,4")
    ap.add_argument("--mode", default="phong")
    ap.add_argument("--tris", default="100k")
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=3, help="sample counts interleaved this many times")
    args = ap.parse_args()
    w, h = args.width, args.height
    ctx = moderngl.create_standalone_context(require=330, backend="egl")
    _textures = bench.make_textures(ctx)  # kept alive: the texture modes sample them
    scene = bench.scene_setup(w, h, 2.9)
    prog = bench.make_programs(ctx, [args.mode], scene["uniforms"])[args.mode]
    verts, tris = bench.torus(*bench.TRI_PRESETS[args.tris])
    vbo, ibo = ctx.buffer(verts.tobytes()), ctx.buffer(tris.tobytes())
    flat = ctx.buffer(bench.unroll_flat(verts, tris).tobytes()) if args.mode == "flat" else None
    vao = bench.make_vao(ctx, prog, args.mode, vbo, ibo, flat)
    resolved = framebuffer(ctx, w, h, 1)
    counts = [int(s) for s in args.samples.split(",")]
    fbos = {n: framebuffer(ctx, w, h, n) for n in counts}
    times: dict[int, list[float]] = {n: [] for n in counts}
    print(f"{ctx.info['GL_RENDERER']} | {ctx.info['GL_VERSION']} | LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS')}")
    for _ in range(args.rounds):
        for n in counts:
            fbo = fbos[n]

            def frame() -> None:
                fbo.use()
                ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
                fbo.clear(*bench.CLEAR_RGBA, depth=1.0)
                vao.render(moderngl.TRIANGLES)
                if n > 1:
                    ctx.copy_framebuffer(resolved, fbo)  # the multisample resolve
                ctx.finish()

            times[n].extend(bench.timed(frame, args.warmup, args.frames))
    one = statistics.median(times[counts[0]])
    for n in counts:
        med, low = statistics.median(times[n]), min(times[n])
        print(f"{args.mode} {args.tris} {w}x{h} samples {n}: median {med:.2f} ms, min {low:.2f} ms, "
              f"x{med / one:.2f} of {counts[0]} sample(s)")


if __name__ == "__main__":
    main()
