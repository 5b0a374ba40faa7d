"""Batch rendering: every frame of a job file, on this machine or on Ray.

A job file (docs/batch.md) names inputs (scene and model files, or globs),
a camera set (a turntable, a list of eyes, random views from a seed) and a
sweep of scene keys; :func:`run` renders each frame into an output folder
with a manifest (``manifest.jsonl``), so that a run that was killed resumes
where it stopped and a finished one can be verified. The local backend is
the same engine as ``gloss batch`` (native threads, the GIL released); the
Ray backend sends each input's files through Ray's object store once and
the frames of an input in chunks of tasks, and this process writes every
result through the same code, so the files are the same bytes either way.

>>> import gloss.batch
>>> callable(gloss.batch.run)
True
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

from . import _gloss

__all__ = ["Summary", "run", "main"]

PathLike = Union[str, "os.PathLike[str]"]


@dataclass
class Summary:
    """What a run did."""

    total: int
    """Frames in the job."""
    skipped: int
    """Frames already done (by the manifest), not rendered again."""
    rendered: int
    """Frames rendered by this run."""
    failed: List[Tuple[str, str]] = field(default_factory=list)
    """(frame key, error) of each frame that failed in this run."""
    cancelled: int = 0
    """Frames left undone because the run was interrupted."""
    backend: str = "local"
    """``local`` or ``ray``."""

    @property
    def ok(self) -> bool:
        """Whether every frame of the job is done."""
        return not self.failed and self.cancelled == 0


def run(
    job: PathLike,
    out: PathLike,
    backend: str = "local",
    address: Optional[str] = None,
    *,
    workers: Optional[int] = None,
    threads: Optional[int] = None,
    chunk: Optional[int] = None,
    progress: Union[None, bool, Callable[[int, int], None]] = None,
    sandbox: bool = False,
) -> Summary:
    """Renders the pending frames of the job file ``job`` into the folder ``out``.

    ``backend="local"`` renders on this machine with ``workers`` frames at
    once of ``threads`` threads each (default: the job's, else one
    single-threaded worker per core). ``backend="ray"`` connects to the Ray
    cluster at ``address`` (``"auto"``: the one running here; ``None``: a
    local one that Ray starts) and renders ``chunk`` frames per task
    (default: an input's frames in about two tasks per CPU of the cluster,
    at most 16 frames a task).
    ``progress(done, todo)`` is called as frames finish; ``progress=True``
    draws a tqdm bar of frames (frames per second, time left). A frame that
    fails is in ``Summary.failed`` and in the manifest; the run goes on.
    ``sandbox=True`` is for jobs and models from others: inputs only from
    inside the job's folder, the files an input names only from inside its
    folder (docs/robustness.md).
    """
    bar = _tqdm_frames() if progress is True else None
    callback: Optional[Callable[[int, int], None]] = (
        bar.update_to if bar is not None else (progress if callable(progress) else None)
    )
    try:
        return _run(job, out, backend, address, workers, threads, chunk, callback, sandbox)
    finally:
        if bar is not None:
            bar.close()


class _Frames:
    """A tqdm bar of frames done."""

    def __init__(self) -> None:
        from tqdm.auto import tqdm  # type: ignore[import-untyped]

        self.bar = tqdm(total=0, unit="frame", leave=True)

    def update_to(self, done: int, todo: int) -> None:
        if self.bar.total != todo:
            self.bar.total = todo
        self.bar.n = done
        self.bar.refresh()

    def close(self) -> None:
        self.bar.close()


def _tqdm_frames() -> _Frames:
    try:
        return _Frames()
    except ImportError as e:  # pragma: no cover - tqdm is in the test environment
        raise ImportError("progress=True draws a bar with tqdm: pip install tqdm") from e


def _run(
    job: PathLike,
    out: PathLike,
    backend: str,
    address: Optional[str],
    workers: Optional[int],
    threads: Optional[int],
    chunk: Optional[int],
    progress: Optional[Callable[[int, int], None]],
    sandbox: bool,
) -> Summary:
    if backend == "local":
        if address is not None:
            raise _gloss_error("ArgumentError", "address is for backend='ray'")
        d = _gloss.batch_run_local(
            os.fspath(job), os.fspath(out), workers, threads, progress, sandbox
        )
        return Summary(
            total=d["total"],
            skipped=d["skipped"],
            rendered=d["rendered"],
            failed=[tuple(f) for f in d["failed"]],
            cancelled=d["cancelled"],
        )
    if backend == "ray":
        return _run_ray(job, out, address, threads, chunk, progress, sandbox)
    raise _gloss_error(
        "ArgumentError", f"backend={backend!r}: use 'local' or 'ray'"
    )


def _gloss_error(name: str, message: str) -> Exception:
    from . import _errors

    cls: Any = getattr(_errors, name)
    return cls(message)  # type: ignore[no-any-return]


def _render_task(
    input_path: str,
    frames: List[str],
    files: Dict[Path, bytes],
    threads: int,
) -> List[Tuple[str, List[bytes]]]:
    """A Ray task: frames of one input and variant, from its files alone."""
    import ray

    die = os.environ.get("GLOSS_BATCH_TEST_KILL_ONCE")
    if die and not os.path.exists(die):
        # The test of a worker killed during a frame (docs/batch.md).
        Path(die).write_text("killed\n")
        os.kill(os.getpid(), 9)
    ctx = ray.get_runtime_context()
    worker = f"ray:{ctx.get_node_id()[:12]}:{os.getpid()}"
    out: List[Tuple[str, List[bytes]]] = _gloss.batch_render(
        input_path, frames, files, threads, worker
    )
    return out


def _run_ray(
    job: PathLike,
    out: PathLike,
    address: Optional[str],
    threads: Optional[int],
    chunk: Optional[int],
    progress: Optional[Callable[[int, int], None]],
    sandbox: bool,
) -> Summary:
    try:
        import ray
    except ImportError as e:  # pragma: no cover - ray is in the test pins
        raise _gloss_error(
            "ArgumentError",
            "backend='ray' needs the ray package (pip install 'ray==2.61.0')",
        ) from e
    if chunk is not None and chunk < 1:
        raise _gloss_error("ArgumentError", f"chunk={chunk}: at least 1")
    plan = _gloss.BatchPlan(os.fspath(job), os.fspath(out), sandbox)
    groups = plan.pending_groups()
    todo = sum(len(g[2]) for g in groups)
    started_here = False
    if not ray.is_initialized():
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
        started_here = True
    try:
        task = ray.remote(max_retries=3)(_render_task)
        per_frame = threads or plan.threads or 1
        cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
        inflight: List[Any] = []
        failed: List[Tuple[str, str]] = []
        done = 0
        for input_index, variant, frames in groups:
            try:
                files = plan.gather(frames[0])
            except Exception as e:  # a broken input: each of its frames failed
                for f in frames:
                    plan.fail(f, str(e), "ray-driver")
                    failed.append((json.loads(plan.frame_json(f))["key"], str(e)))
                    done += 1
                continue
            # Once per input and variant into the object store; the store
            # drops it when its last task is done.
            ref = ray.put(files)
            path = os.fspath(plan.input_path(input_index))
            size = chunk or min(16, max(1, -(-len(frames) // (2 * cpus))))
            for i in range(0, len(frames), size):
                part = [plan.frame_json(f) for f in frames[i : i + size]]
                inflight.append(task.remote(path, part, ref, per_frame))
        while inflight:
            ready, inflight = ray.wait(inflight, num_returns=1)
            for result_json, blobs in ray.get(ready[0]):
                key, error = plan.commit(result_json, list(blobs))
                if error is not None:
                    failed.append((key, error))
                done += 1
                if progress is not None:
                    progress(done, todo)
        return Summary(
            total=plan.total,
            skipped=plan.total - todo,
            rendered=todo - len(failed),
            failed=failed,
            backend="ray",
        )
    finally:
        if started_here:
            ray.shutdown()


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m gloss.batch JOB -o OUT [--ray ADDRESS]``: as ``gloss batch``."""
    p = argparse.ArgumentParser(
        prog="python -m gloss.batch",
        description="Render every frame of a job file (docs/batch.md).",
    )
    p.add_argument("job")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--ray", metavar="ADDRESS", help="a Ray cluster ('auto': the local one)")
    p.add_argument("--workers", type=int)
    p.add_argument("--threads", type=int)
    p.add_argument("--chunk", type=int, help="frames per Ray task (default: about 2 tasks per CPU)")
    p.add_argument("--dry-run", action="store_true", help="say what would be rendered")
    p.add_argument("--sandbox", action="store_true", help="for jobs and models from others")
    a = p.parse_args(argv)
    try:
        if a.dry_run:
            plan = _gloss.BatchPlan(a.job, a.output, a.sandbox)
            n = sum(len(g[2]) for g in plan.pending_groups())
            print(f"{n} of {plan.total} frame(s) to render")
            return 0
        if a.ray is not None:
            s = run(a.job, a.output, "ray", a.ray, threads=a.threads, chunk=a.chunk,
                    sandbox=a.sandbox)
        else:
            s = run(a.job, a.output, workers=a.workers, threads=a.threads, sandbox=a.sandbox)
    except Exception as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(
        f"{a.output}: {s.total} frame(s): {s.rendered} rendered ({s.backend}), "
        f"{s.skipped} already done, {len(s.failed)} failed"
    )
    for key, error in s.failed:
        print(f"failed: {key}: {error}", file=sys.stderr)
    return 0 if s.ok else 1


if __name__ == "__main__":
    sys.exit(main())
