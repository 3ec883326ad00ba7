#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Re-makes vmp/data/landmarks from the pinned npm package: BlazePose GHUM's landmark models (lite and
# full; heavy is 27 MB and is converted where it is used) and the person detector (the package's
# pose_solution_packed_assets.data is pose_detection.tflite byte for byte), by `vmp convert-tflite`. The
# package comes from `npm ci --prefix vmp/landmarks/upstream` (.ci/install-deps --with-blazepose), pinned
# with its sha512 in package-lock.json; each .tflite's sha256 is written into the converted file's
# metadata, and tests/test_blazepose.cpp checks that a fresh conversion gives the same bytes.
#   bash vmp/landmarks/convert_upstream.sh [BUILD_DIR]   (default build)
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${1:-build}"
pkg=vmp/landmarks/upstream/node_modules/@mediapipe/pose
[ -d "$pkg" ] || { echo "convert_upstream: $pkg is missing: run npm ci --prefix vmp/landmarks/upstream" >&2; exit 1; }
# The files must be the ones recorded (vmp/landmarks/upstream/SHA256SUMS), not merely the same version.
(cd "$pkg" && sha256sum --quiet -c "$OLDPWD/vmp/landmarks/upstream/SHA256SUMS") ||
  { echo "convert_upstream: $pkg's files differ from vmp/landmarks/upstream/SHA256SUMS" >&2; exit 1; }
version=$(sed -n 's/^ *"version": *"\(.*\)",*$/\1/p' "$pkg/package.json" | head -1)
mkdir -p vmp/data/landmarks
for model in lite full; do
  "$build/vmp/vmp" convert-tflite "$pkg/pose_landmark_$model.tflite" -o "vmp/data/landmarks/pose_landmark_$model.safetensors" \
    --package "@mediapipe/pose@$version" --license "Apache-2.0" \
    --attribution "BlazePose GHUM 3D landmark model ($model), Copyright Google LLC, Apache License 2.0; from MediaPipe's npm package @mediapipe/pose $version. Converted by vmp convert-tflite: the fp16 weights keep their bits, convolution filters are reordered, the graph is translated op for op."
done
"$build/vmp/vmp" convert-tflite "$pkg/pose_solution_packed_assets.data" -o vmp/data/landmarks/pose_detection.safetensors \
  --source-name "pose_detection.tflite (pose_solution_packed_assets.data)" --package "@mediapipe/pose@$version" --license "Apache-2.0" \
  --attribution "BlazePose person detector, Copyright Google LLC, Apache License 2.0; from MediaPipe's npm package @mediapipe/pose $version. Converted by vmp convert-tflite: sparse weights densified (kept as fp16: every value is one), the graph translated op for op."
