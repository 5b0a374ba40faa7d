"""Shared helpers of the Python tests (docs/python.md; scripts/test runs them)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
SHARED_ASSETS = ROOT.parent / "shared" / "assets"


def cli() -> Path:
    """The `gloss` command, built by scripts/test (GLOSS_CLI) or by cargo."""
    given = os.environ.get("GLOSS_CLI")
    path = Path(given) if given else ROOT / "target" / "release" / "gloss"
    if not path.is_file():
        pytest.fail(
            f"the gloss command is not built at {path}: run scripts/test, or "
            "`cargo build --release -p gloss-cli` first"
        )
    return path


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(cli()), *args], check=True, capture_output=True, text=True)


def assert_same_image(actual: np.ndarray, expected: np.ndarray, name: str, tmp_path: Path) -> None:
    """Byte-equal images, or a failure that writes both and their difference."""
    if actual.shape == expected.shape and np.array_equal(actual, expected):
        return
    from PIL import Image

    out = tmp_path / name
    out.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.ascontiguousarray(actual)).save(out / "actual.png")
    Image.fromarray(np.ascontiguousarray(expected)).save(out / "expected.png")
    if actual.shape == expected.shape:
        diff = np.abs(actual.astype(np.int16) - expected.astype(np.int16)).astype(np.uint8)
        Image.fromarray(np.ascontiguousarray(diff * 8)).save(out / "difference.png")
        bad = int(np.count_nonzero(diff.reshape(-1, diff.shape[-1]).any(axis=1)))
        raise AssertionError(f"{name}: {bad} pixels differ (max {int(diff.max())}); images in {out}")
    raise AssertionError(f"{name}: shape {actual.shape} != {expected.shape}; images in {out}")
