"""The examples and the lecture notebook run clean."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT

EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def test_there_are_examples() -> None:
    assert len(EXAMPLES) >= 3, EXAMPLES


# A docs picture and its example's output may differ by this much: at most
# 0.1 % of the pixels by more than 2 levels (of 255) in any channel. The
# renderer is deterministic, so a fresh build gives the same bytes; the
# margin is for the text labels of Pillow's font across its versions.
MAX_DIFFERING = 0.001
LEVELS = 2


def docs_picture(example: Path) -> "Path | None":
    """The docs picture an example says it makes ("docs/images/X.png is this picture")."""
    m = re.search(r"docs/images/([\w.-]+\.png) is this picture", example.read_text())
    return ROOT / "docs" / "images" / m.group(1) if m else None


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
    docs = docs_picture(example)
    if docs is None:
        return
    made = tmp_path / docs.name
    assert made.exists(), f"{example.name} says it makes {docs.name} but wrote {[p.name for p in pictures]}"
    a = np.asarray(Image.open(made).convert("RGB")).astype(np.int16)
    b = np.asarray(Image.open(docs).convert("RGB")).astype(np.int16)
    assert a.shape == b.shape, f"{docs} is {b.shape[1]}x{b.shape[0]}, {example.name} makes {a.shape[1]}x{a.shape[0]}"
    diff = np.abs(a - b).max(axis=2)
    share = float((diff > LEVELS).mean())
    if share > MAX_DIFFERING:
        out = ROOT / "target" / "test-output" / "docs-pictures"
        out.mkdir(parents=True, exist_ok=True)
        Image.fromarray(a.astype(np.uint8)).save(out / f"actual-{docs.name}")
        Image.fromarray(np.clip(diff * 8, 0, 255).astype(np.uint8)).save(out / f"diff-{docs.name}")
        pytest.fail(
            f"{docs.relative_to(ROOT)} is not what {example.name} makes: {share:.2%} of the pixels differ by "
            f"more than {LEVELS} levels (up to {int(diff.max())}); the actual picture and the difference (x8) "
            f"are in {out}; regenerate the docs picture with `python {example.relative_to(ROOT)}`"
        )


def test_every_docs_picture_has_a_maker() -> None:
    """Each picture in docs/images is made by an example or by a `gloss` command
    that the Rust docs test renders (crates/gloss-cli/tests/docs.rs)."""
    by_examples = {p.name for p in (docs_picture(e) for e in EXAMPLES) if p is not None}
    by_commands = {"teapot.png", "globe.png", "reflections.png", "shading-modes.png", "mach-bands.png"}
    # The browser lab's picture: a screenshot of the page in Chromium, which
    # docs/images/make.sh takes with tests/browser/screenshot-lab.mjs.
    make = (ROOT / "docs" / "images" / "make.sh").read_text()
    by_screenshot = {"lab.png"} if 'screenshot-lab.mjs "$root/target/release/gloss" "$images/lab.png"' in make else set()
    assert (ROOT / "tests" / "browser" / "screenshot-lab.mjs").is_file()
    pictures = {p.name for p in (ROOT / "docs" / "images").glob("*.png")}
    assert pictures - by_examples - by_commands - by_screenshot == set(), "docs pictures without a maker"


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
