"""The examples and the lecture notebook run clean."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT

EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def test_there_are_examples() -> None:
    assert len(EXAMPLES) >= 3, EXAMPLES


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(example: Path, tmp_path: Path) -> None:
    from PIL import Image

    before = set(tmp_path.iterdir())
    subprocess.run([sys.executable, str(example)], cwd=tmp_path, check=True, capture_output=True, text=True)
    pictures = sorted(set(tmp_path.glob("*.png")) - before)
    assert pictures, f"{example.name} wrote no picture"
    for p in pictures:
        pixels = np.asarray(Image.open(p))
        assert pixels.std() > 1.0, f"{p.name} is blank"


def test_lecture_notebook_runs_clean() -> None:
    import nbformat
    from nbclient import NotebookClient

    path = ROOT / "examples" / "lecture.ipynb"
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
    errors = [
        o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"
    ]
    assert not errors, errors
    images = [
        o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
        if "image/png" in o.get("data", {})
    ]
    assert len(images) >= 6, f"the notebook showed {len(images)} pictures"
