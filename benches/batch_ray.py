"""Issue 17's Ray figure (benches/README.md, "Batch rendering"): the same
100-view teapot job as benches/batch.sh, rendered by the local backend and
by the Ray backend from one driver already connected to a running cluster,
in interleaved rounds, so that Ray's steady state is compared with the
local backend's and its start-up (import, connect) is timed apart.

Usage: .venv/bin/python benches/batch_ray.py ADDRESS [ROUNDS]
(start the cluster first: ray start --head --node-ip-address=127.0.0.1
--port=6391 --num-cpus=2 --include-dashboard=false)
"""

import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

t0 = time.perf_counter()
import ray  # noqa: E402

import gloss.batch  # noqa: E402

address = sys.argv[1]
rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 3
root = Path(__file__).resolve().parents[1]
work = Path(tempfile.mkdtemp(prefix="gloss-batch-ray."))
shutil.copy(root / "docs" / "examples" / "teapot.toml", work / "teapot.toml")
job = work / "job.toml"
job.write_text(
    'inputs = ["teapot.toml"]\nsize = "512x512"\nsamples = 4\n'
    "[views]\nturntable = { frames = 100, elevation = 20 }\n"
)
t1 = time.perf_counter()
ray.init(address=address, log_to_driver=False)
t2 = time.perf_counter()
print(f"import {t1 - t0:.2f} s, connect {t2 - t1:.2f} s")
print("round backend seconds frames/s")
for r in range(rounds + 1):
    for backend in ("local", "ray"):
        out = work / f"out-{backend}-{r}"
        s = time.perf_counter()
        summary = gloss.batch.run(job, out, backend=backend)
        e = time.perf_counter() - s
        assert summary.rendered == 100, summary
        # Round 0 warms Ray's worker processes up; it is shown, not counted.
        print(f"{r}{'' if r else ' (warm-up)'} {backend} {e:.2f} {100 / e:.1f}")
ps = subprocess.run(["ps", "-eo", "rss,args"], capture_output=True, text=True).stdout
workers = [int(line.split()[0]) for line in ps.splitlines() if "ray::" in line and "IDLE" in line]
print("ray worker RSS (MiB):", sorted(w // 1024 for w in workers))
ray.shutdown()
shutil.rmtree(work)
