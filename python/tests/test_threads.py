"""The GIL is released, renders run side by side, Ctrl-C stops them, and
memory does not grow."""

from __future__ import annotations

import _thread
import threading
import time

import numpy as np
import pytest

import gloss


def test_other_python_threads_run_during_a_render() -> None:
    count = 0
    stop = threading.Event()

    def counter() -> None:
        nonlocal count
        while not stop.is_set():
            count += 1
            time.sleep(0.001)

    t = threading.Thread(target=counter)
    t.start()
    try:
        start = time.perf_counter()
        before = count
        gloss.render(width=2400, height=1800, threads=1)  # about a second on one core
        elapsed = time.perf_counter() - start
        during = count - before
    finally:
        stop.set()
        t.join()
    # A counter starved by the GIL would advance a handful of times at most.
    assert during >= min(50, int(elapsed * 100)), (during, elapsed)


def test_four_threads_rendering_at_once_get_the_right_frames() -> None:
    jobs = [dict(width=160, height=120, shading=s) for s in ("constant", "gouraud", "phong")]
    jobs.append(dict(width=200, height=100, shading="phong"))
    expected = [gloss.render(**j).rgb for j in jobs]  # type: ignore[arg-type]
    results: list[np.ndarray] = [np.empty(0)] * 4
    errors: list[BaseException] = []

    def work(i: int) -> None:
        try:
            for _ in range(3):
                results[i] = gloss.render(**jobs[i]).rgb  # type: ignore[arg-type]
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    for got, want in zip(results, expected):
        assert np.array_equal(got, want)


def test_ctrl_c_stops_a_long_render_quickly() -> None:
    fired: list[float] = []

    def interrupt() -> None:
        fired.append(time.perf_counter())
        _thread.interrupt_main()

    # About a second on one core: a finely tessellated teapot with a texture
    # and a reflection rendered from the scene, at 4000 × 3000.
    scene = gloss.Scene(
        lights=[gloss.Light.directional([0, -1, -1])],
        objects=[
            gloss.Object(
                gloss.shapes.teapot(level=32),
                texture=gloss.Texture(procedural="marble", size=256, filter="ewa"),
                reflection=gloss.Reflection("scene", face_size=512),
            )
        ],
        width=4000,
        height=3000,
    )
    # The whole render, uninterrupted, as the yardstick of "stopped early".
    start = time.perf_counter()
    gloss.render(scene, threads=1)
    whole = time.perf_counter() - start
    seen: list[tuple[int, int]] = []
    timer = threading.Timer(0.3, interrupt)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        gloss.render(scene, threads=1, progress=lambda d, t: seen.append((d, t)))
    stopped = time.perf_counter()
    timer.join()
    assert fired, "the timer did not fire"
    # Stopped inside the frame, not after it: the last report before the
    # interrupt has tiles left (or the tiles were not counted yet).
    done, total = seen[-1] if seen else (0, 0)
    assert total == 0 or done < total, seen[-1]
    # It stops at its next tile or cube face: far sooner than a render that
    # ignored Ctrl-C, which would run its remaining (whole - 0.3) s. Measured
    # against the same machine's whole render, not against a fixed time
    # (speed is for benchmarks).
    latency = stopped - fired[0]
    assert latency < 0.5 * whole, f"KeyboardInterrupt {latency:.3f} s after Ctrl-C; the whole render takes {whole:.3f} s"
    # The renderer is still usable afterwards.
    assert gloss.render(width=32, height=24).width == 32


def test_a_time_limit_stops_a_long_render_with_timeout_error() -> None:
    # 4000 × 3000 at 16 samples of a finely tessellated teapot: seconds.
    scene = gloss.Scene(
        lights=[gloss.Light.directional([0, -1, -1])],
        objects=[gloss.Object(gloss.shapes.teapot(level=32))],
        width=4000,
        height=3000,
        render={"samples": 16},
    )
    start = time.perf_counter()
    with pytest.raises(TimeoutError, match=r"time limit of 0\.2 s \(time_limit\) ran out while"):
        gloss.render(scene, threads=1, time_limit=0.2)
    took = time.perf_counter() - start
    # Stopped at its next tile, not at the end of the frame (the same scene
    # whole takes many times the limit).
    assert took < 2.0, f"stopped {took:.2f} s after a 0.2 s limit"
    # A limit the render meets changes nothing.
    small = gloss.render(width=64, height=48)
    assert np.array_equal(gloss.render(width=64, height=48, time_limit=60).rgb, small.rgb)
    for bad in (0, -1, float("nan"), 1e9):
        with pytest.raises(gloss.ArgumentError, match="time_limit"):
            gloss.render(width=8, height=8, time_limit=bad)


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    import os

    return pages * os.sysconf("SC_PAGE_SIZE")


def test_a_thousand_renders_do_not_leak() -> None:
    scene = gloss.default_scene(256, 256)
    for _ in range(50):  # warm up: pools, caches, the allocator's arenas
        scene.render().rgb
    before = rss_bytes()
    for _ in range(1000):
        f = scene.render()
        f.rgb
        f.linear
    growth = rss_bytes() - before
    assert growth < 20 * 2**20, f"RSS grew by {growth / 2**20:.1f} MB over 1000 renders"
