"""gloss.batch (docs/batch.md): the local backend is `gloss batch`, the Ray
backend on a local cluster started here gives the same bytes, and a killed
driver or a killed worker loses no frame and leaves no half file."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, Iterator, List

import pytest

import gloss.batch
from conftest import cli

TETRA = "v 0 1 0\nv -1 -0.6 0.7\nv 1 -0.6 0.7\nv 0 -0.6 -1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n"
CUBE = (
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 3 4 8 7\nf 2 3 7 6\nf 1 5 8 4\n"
)
BALL = """
[[lights]]
type = "ambient"
intensity = 0.3

[[lights]]
type = "directional"
direction = [0.5, -1, -0.7]

[[objects]]
name = "ball"
mesh = { shape = "icosphere" }
material = { kd = [0.8, 0.3, 0.2] }
shading = "phong"
"""


# The tetrahedron with uvs and an MTL whose diffuse map is a PNG: the Ray
# driver must ship the MTL and the image with the OBJ.
TETRA_TEXTURED = (
    "mtllib tetra.mtl\nusemtl checker\n"
    + TETRA.split("f ")[0]
    + "vt 0 0\nvt 1 0\nvt 0.5 1\n"
    + "f 1/3 2/1 3/2\nf 1/3 3/1 4/2\nf 1/3 4/1 2/2\nf 2/1 4/2 3/3\n"
)


def make_job(dir: Path, views: int = 12, size: str = "48x48", samples: int = 4) -> Path:
    """3 models (one textured) x `views` views x (the picture and 2 passes)."""
    import numpy as np
    from PIL import Image

    (dir / "models").mkdir(parents=True, exist_ok=True)
    (dir / "models" / "tetra.obj").write_text(TETRA_TEXTURED)
    (dir / "models" / "tetra.mtl").write_text("newmtl checker\nKd 1 1 1\nmap_Kd maps/checker.png\n")
    (dir / "models" / "maps").mkdir(exist_ok=True)
    checker = (np.indices((16, 16)).sum(axis=0) % 2 * 200 + 30).astype(np.uint8)
    Image.fromarray(np.stack([checker, checker // 2, 255 - checker], axis=-1)).save(
        dir / "models" / "maps" / "checker.png"
    )
    (dir / "models" / "cube.obj").write_text(CUBE)
    (dir / "ball.toml").write_text(BALL)
    job = dir / "job.toml"
    job.write_text(
        f'inputs = ["models/*.obj", "ball.toml"]\nsize = "{size}"\nsamples = {samples}\n'
        f'passes = ["depth", "normal"]\n[views]\nturntable = {{ frames = {views}, elevation = 20 }}\n'
    )
    return job


def tree(dir: Path) -> Dict[str, bytes]:
    """Every file under `dir` but the manifest and the run's lock, by relative path."""
    return {
        str(p.relative_to(dir)): p.read_bytes()
        for p in sorted(dir.rglob("*"))
        if p.is_file() and p.name not in ("manifest.jsonl", ".gloss-batch.lock")
    }


def records(dir: Path) -> List[dict]:
    path = dir / "manifest.jsonl"
    if not path.exists():
        return []
    out = []
    for line in path.read_text().splitlines():
        try:
            out.append(json.loads(line))
        except ValueError:
            pass
    return out


def test_the_local_backend_is_gloss_batch(tmp_path: Path) -> None:
    job = make_job(tmp_path, views=3)
    seen: List[int] = []
    s = gloss.batch.run(job, tmp_path / "py", workers=2, progress=lambda d, t: seen.append(d))
    assert (s.total, s.rendered, s.skipped, s.failed, s.ok) == (9, 9, 0, [], True)
    assert seen and seen[-1] == 9
    subprocess.run([str(cli()), "batch", str(job), "-o", str(tmp_path / "cli")], check=True, capture_output=True)
    assert tree(tmp_path / "py") == tree(tmp_path / "cli")
    assert len(tree(tmp_path / "py")) == 27
    again = gloss.batch.run(job, tmp_path / "py", progress=True)
    assert (again.rendered, again.skipped) == (0, 9)


def test_a_broken_model_fails_alone(tmp_path: Path) -> None:
    job = make_job(tmp_path, views=2)
    (tmp_path / "models" / "broken.obj").write_text("v 0 0 0\nf 1 2 9\n")
    s = gloss.batch.run(job, tmp_path / "out")
    assert s.rendered == 6 and not s.ok
    assert sorted(k for k, _ in s.failed) == ["models/broken.obj|0|0", "models/broken.obj|0|1"]
    assert "broken.obj:2:" in s.failed[0][1]
    with pytest.raises(gloss.ArgumentError, match="use 'local' or 'ray'"):
        gloss.batch.run(job, tmp_path / "out", backend="dask")


def test_the_docs_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import contextlib
    import io
    import re

    from conftest import ROOT

    text = (ROOT / "docs" / "batch.md").read_text()
    block = re.findall(r"```python\n(.*?)```", text, re.S)[0]
    monkeypatch.chdir(ROOT)
    code = block.replace('"out"', repr(str(tmp_path / "out")))
    said = io.StringIO()
    with contextlib.redirect_stdout(said):
        exec(compile(code, "docs/batch.md", "exec"), {"__name__": "docs"})
    assert said.getvalue().strip() == "16 0 []"
    assert (tmp_path / "out" / "teapot" / "007_normal.png").is_file()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def ray_cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """A local Ray cluster of 2 CPUs on 127.0.0.1, no dashboard; its address."""
    ray_bin = Path(sys.executable).parent / "ray"
    port = free_port()
    temp = tmp_path_factory.mktemp("ray")
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")
    subprocess.run(
        [str(ray_bin), "start", "--head", "--node-ip-address=127.0.0.1", f"--port={port}",
         "--num-cpus=2", "--include-dashboard=false", "--disable-usage-stats",
         f"--temp-dir={temp}"],
        check=True, capture_output=True, env=env, timeout=180,
    )
    try:
        yield f"127.0.0.1:{port}"
    finally:
        subprocess.run([str(ray_bin), "stop", "--force"], capture_output=True, env=env, timeout=120)


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The 3 x 12 x 3 job rendered by the local backend."""
    dir = tmp_path_factory.mktemp("reference")
    job = make_job(dir)
    s = gloss.batch.run(job, dir / "out")
    assert s.rendered == 36
    return dir


def test_ray_gives_the_local_bytes_and_a_whole_manifest(
    ray_cluster: str, reference: Path, tmp_path: Path
) -> None:
    job = make_job(tmp_path)
    s = gloss.batch.run(job, tmp_path / "out", backend="ray", address=ray_cluster, chunk=5)
    assert (s.total, s.rendered, s.failed, s.backend) == (36, 36, [], "ray")
    assert tree(tmp_path / "out") == tree(reference / "out")
    rs = records(tmp_path / "out")
    assert len(rs) == 36 and {r["key"] for r in rs} == {r["key"] for r in records(reference / "out")}
    for r in rs:
        assert r["status"] == "ok" and r["worker"].startswith("ray:")
        assert [o["pass"] for o in r["outputs"]] == ["color", "depth", "normal"]
        assert r["inputs"] and len(r["scene_hash"]) == 64
        if r["key"].startswith("models/tetra.obj"):
            read = sorted(Path(i["path"]).name for i in r["inputs"])
            assert read == ["checker.png", "tetra.mtl", "tetra.obj"], read
    # The same job again: nothing left to do.
    again = gloss.batch.run(job, tmp_path / "out", backend="ray", address=ray_cluster)
    assert (again.rendered, again.skipped) == (0, 36)


def test_a_killed_ray_driver_resumes_to_the_same_bytes(
    ray_cluster: str, tmp_path: Path
) -> None:
    job = make_job(tmp_path, views=24, size="160x160", samples=16)
    whole = tmp_path / "whole"
    assert gloss.batch.run(job, whole).rendered == 72
    out = tmp_path / "out"
    driver = subprocess.Popen(
        [sys.executable, "-m", "gloss.batch", str(job), "-o", str(out), "--ray", ray_cluster,
         "--chunk", "1"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    start = time.monotonic()
    while len(records(out)) < 36:
        assert driver.poll() is None, "the driver ended before it was killed"
        assert time.monotonic() - start < 300, "no progress"
        time.sleep(0.01)
    driver.send_signal(signal.SIGKILL)
    driver.wait()
    done = len(records(out))
    assert done < 72, "the driver finished before it was killed: make the frames slower"
    reference = tree(whole)
    for name, data in tree(out).items():
        if ".gloss-partial-" not in name:
            assert reference.get(name) == data, f"{name} is not whole"
    s = gloss.batch.run(job, out, backend="ray", address=ray_cluster)
    assert s.rendered == 72 - done, (s, done)
    assert tree(out) == reference


def test_a_worker_killed_during_a_frame_is_retried(
    ray_cluster: str, reference: Path, tmp_path: Path
) -> None:
    import ray

    marker = tmp_path / "killed"
    ray.init(
        address=ray_cluster,
        runtime_env={"env_vars": {"GLOSS_BATCH_TEST_KILL_ONCE": str(marker)}},
        log_to_driver=False,
    )
    try:
        job = make_job(tmp_path)
        s = gloss.batch.run(job, tmp_path / "out", backend="ray", chunk=6)
    finally:
        ray.shutdown()
    assert marker.exists(), "no worker was killed"
    assert (s.rendered, s.failed) == (36, [])
    assert tree(tmp_path / "out") == tree(reference / "out")


def test_gloss_batch_ray_hands_the_job_to_the_python_backend(
    ray_cluster: str, reference: Path, tmp_path: Path
) -> None:
    job = make_job(tmp_path)
    env = dict(os.environ, GLOSS_PYTHON=sys.executable)
    o = subprocess.run(
        [str(cli()), "batch", str(job), "-o", str(tmp_path / "out"), "--ray", ray_cluster],
        capture_output=True, text=True, env=env,
    )
    assert o.returncode == 0, o.stderr
    assert "36 rendered (ray)" in o.stdout
    assert tree(tmp_path / "out") == tree(reference / "out")
    bad = subprocess.run(
        [str(cli()), "batch", str(job), "-o", str(tmp_path / "x"), "--ray", ray_cluster],
        capture_output=True, text=True, env=dict(env, GLOSS_PYTHON="/nonexistent/python"),
    )
    assert bad.returncode == 1 and "GLOSS_PYTHON" in bad.stderr


def test_the_sandbox_fails_inputs_that_reach_out(tmp_path: Path) -> None:
    jobs = tmp_path / "jobs"
    job = make_job(jobs, views=1)
    outside = tmp_path / "outside.obj"
    outside.write_text(TETRA)
    (jobs / "evil.toml").write_text(f'[[objects]]\nmesh = "{outside}"\n')
    job.write_text(job.read_text().replace('"ball.toml"]', '"ball.toml", "evil.toml"]'))
    s = gloss.batch.run(job, tmp_path / "out", sandbox=True)
    assert s.rendered == 3 and [k for k, _ in s.failed] == ["evil.toml|0|0"]
    assert "absolute path" in s.failed[0][1]
    assert gloss.batch.run(job, tmp_path / "own").ok


def test_a_frame_past_its_time_limit_fails_alone_on_both_backends(
    ray_cluster: str, tmp_path: Path
) -> None:
    job = make_job(tmp_path, views=1)
    # The ball at 4096² and 16 samples takes seconds; a model alone (800x600), moments.
    (tmp_path / "heavy.toml").write_text("[render]\nwidth = 4096\nheight = 4096\nsamples = 16\n" + BALL)
    job.write_text(
        'inputs = ["models/*.obj", "heavy.toml"]\nframe_time_limit = "500ms"\n'
        'output = "{model}/{view}.png"\n[views]\nturntable = { frames = 1 }\n'
    )
    for backend in ("local", "ray"):
        address = ray_cluster if backend == "ray" else None
        s = gloss.batch.run(job, tmp_path / backend, backend=backend, address=address)
        assert s.rendered == 2, (backend, s)
        assert [k for k, _ in s.failed] == ["heavy.toml|0|0"], (backend, s)
        assert "time limit of 0.5 s (frame_time_limit)" in s.failed[0][1], (backend, s)
