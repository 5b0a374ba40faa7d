#!/usr/bin/env bash
# Prints a SHA-256 per frame for a fixed list of renders, so that a change
# meant to keep the bytes can be checked: run it with the `gloss` binary of
# the commit before and of the commit after, and diff the two lists.
#
#   benches/frame-hashes.sh target/release/gloss > after.txt
#
# The list: the built-in scene in its three shading modes and both
# encodings, on 1 and on all threads, and as linear float EXR; every scene
# of docs/examples (PNG and EXR);
# the six llvmpipe benchmark modes at 1k and 100k triangles (when the
# export is beside the checkout, `gloss bench --out`).
set -euo pipefail
gloss=$(realpath "$1")
cd "$(dirname "$0")/.."
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

for shading in constant gouraud phong; do
    "$gloss" render --shading "$shading" -o "$out/default_$shading.png" >/dev/null
    "$gloss" render --shading "$shading" -o "$out/default_$shading.exr" >/dev/null
done
"$gloss" render --encoding linear -o "$out/default_linear.png" >/dev/null
"$gloss" render --threads 1 -o "$out/default_1thread.png" >/dev/null
for scene in docs/examples/*.toml; do
    name=$(basename "$scene" .toml)
    "$gloss" render "$scene" -o "$out/example_$name.png" >/dev/null
    "$gloss" render "$scene" -o "$out/example_$name.exr" >/dev/null
done
if [ -f ../shared/bench/llvmpipe/export/scene.json ]; then
    "$gloss" bench --tris 1k,100k --threads 2 --frames 1 --warmup 0 --quiet-wait 0 \
        --out "$out/bench" >/dev/null
else
    echo "note: ../shared/bench/llvmpipe/export is missing: the benchmark frames are not in the list" >&2
fi
cd "$out"
find . -type f \( -name '*.png' -o -name '*.exr' \) | sort | xargs sha256sum
