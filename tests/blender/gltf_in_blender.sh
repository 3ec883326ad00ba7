#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The .glb files of `vmp convert` (the bundled walk) and `vmp rectify` (a noisy copy of it) imported
# by Debian's Blender, headless (import_glb.py checks the armature, the mesh and the action's frame
# range). Without blender the test skips, and with VMP_REQUIRE_ALL=1 (CI) that skip is a failure
# (tests/skip.h's rule, tag blender); .ci/install-deps --with-blender installs it.
#   bash tests/blender/gltf_in_blender.sh VMP_BINARY WORK_DIR
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
vmp="$(realpath "$1")"
work="$2"
source_dir="$(cd "$here/../.." && pwd)"
source "$here/../skip.sh"
command -v blender > /dev/null || vmp_skip blender "blender is not installed (Debian's blender; .ci/install-deps --with-blender)"
rm -rf "$work" && mkdir -p "$work" && cd "$work"
walk="$source_dir/vmp/data/walk_131_01.npz"
report=$("$vmp" convert "$walk" -o walk.npz --gltf walk.glb)
echo "$report"
frames=$(sed -n 's/^converted \([0-9]*\) frames at \([0-9.]*\) fps.*/\1/p' <<< "$report")
fps=$(sed -n 's/^converted \([0-9]*\) frames at \([0-9.]*\) fps.*/\2/p' <<< "$report")
/usr/bin/python3 "$source_dir/vmp/reference/noisy_motion.py" "$walk" noisy.npz
"$vmp" rectify noisy.npz -o rectified.npz --gltf rectified.glb -q
# Blender's own scripts and its addons' caches stay out of the user's home.
export HOME="$work/home" && mkdir -p "$HOME"
for glb in walk.glb rectified.glb; do
  echo "== $glb in $(blender --version 2>/dev/null | head -1)"
  blender -b --factory-startup --python-exit-code 1 --python "$here/import_glb.py" -- "$work/$glb" "$frames" "$fps" 2>&1 |
    grep -v -e "FutureWarning" -e "numpy.__dict__" || { echo "FAILED: $glb in Blender" >&2; exit 1; }
done
