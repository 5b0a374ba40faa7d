#!/usr/bin/env bash
# Makes the pictures of README.md and docs/ again, each by the command that
# makes it; none is drawn by hand. Run from anywhere:
#
#   docs/images/make.sh            # the gloss pictures, then the Python examples'
#
# The gloss pictures come from the release build of this checkout. The
# Python examples' pictures need the package installed from this checkout
# (scripts/python-env makes .venv; PYTHON=... picks another interpreter);
# without it they are skipped, with a note. The docs test
# (crates/gloss-cli/tests/docs.rs) checks that each gloss command below is
# the one the docs give and still draws its picture; python/tests/
# test_examples.py does the same for the examples.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
images=docs/images

cargo build --release -p gloss-cli
gloss() { target/release/gloss "$@"; }

# The built-in scene (README.md).
gloss render -o "$images/teapot.png"
# Constant, Gouraud and Phong shading side by side (README.md, docs/compare.md).
gloss compare --vary shading=constant,gouraud,phong --size 400x300 --shadows off -o "$images/shading-modes.png"
# The lecture's Mach bands as numbers (docs/profile.md).
gloss profile docs/examples/mach_bands.toml --row 150 --vary shading=constant,gouraud,phong -o "$images/mach-bands.png"
# The example scenes (README.md, docs/scene-format.md).
gloss render docs/examples/globe.toml -o "$images/globe.png"
gloss render docs/examples/reflections.toml -o "$images/reflections.png"

# The Python examples that say "docs/images/NAME.png is this picture" make
# NAME.png in the folder they run in: each runs in a fresh folder, and
# only its picture is kept.
python="${PYTHON:-$root/.venv/bin/python}"
if "$python" -c "import gloss" 2>/dev/null; then
    for example in $(grep -l "docs/images/.*is this picture" examples/*.py); do
        name=$(grep -o "docs/images/[A-Za-z0-9_.-]*\.png is this picture" "$example" | sed 's|docs/images/||; s| is this picture||')
        work=$(mktemp -d)
        (cd "$work" && "$python" "$root/$example" >/dev/null)
        cp "$work/$name" "$images/$name"
        rm -rf "$work"
        echo "$images/$name: $example"
    done
else
    echo "note: the Python examples' pictures were not made: $python cannot import gloss (scripts/python-env makes .venv)" >&2
fi

# The lecture's figures are a page of their own, made by `gloss gallery -o
# DIR` (docs/gallery.md) and checked by its goldens; none of them is a
# picture of README.md or docs/, so none is made here. A docs page that
# shows one adds the command that makes it above.

# The browser lab (README.md, docs/lab.md): the page served by `gloss lab`
# in headless Chromium, one pixel clicked (tests/browser's playwright-core).
if [ -d "$root/tests/browser/node_modules/playwright-core" ] && [ -x /usr/bin/chromium ]; then
    (cd "$root/tests/browser" && node screenshot-lab.mjs "$root/target/release/gloss" "$images/lab.png")
else
    echo "note: docs/images/lab.png was not made: it needs /usr/bin/chromium and tests/browser's npm packages (scripts/browser-test installs both)" >&2
fi
