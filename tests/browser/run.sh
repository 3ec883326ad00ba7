#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs one of the Node.js tests here (validate_gltf.mjs, view_in_chromium.mjs) once what it needs is
# present: node, this folder's npm packages (npm ci, pinned by package-lock.json), vmp/view's three.js
# and Debian's chromium. Without them the test skips, and with VMP_REQUIRE_ALL=1 (CI) that skip is a
# failure (tests/skip.h's rule, tag browser). .ci/install-deps --with-browser installs all of it.
#   bash tests/browser/run.sh SCRIPT.mjs VMP_BINARY WORK_DIR
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
script="$1"
shift

source "$here/../skip.sh"
skip() { vmp_skip browser "$1"; }

command -v node > /dev/null || skip "node is not installed (Debian's nodejs and npm; .ci/install-deps --with-browser)"
[ -f "$here/node_modules/gltf-validator/package.json" ] && [ -f "$here/node_modules/pngjs/package.json" ] ||
  skip "the test's npm packages are not installed (npm ci --prefix tests/browser; .ci/install-deps --with-browser)"
[ -f "$here/../../vmp/view/node_modules/three/build/three.module.js" ] ||
  skip "three.js is not installed (npm ci --prefix vmp/view; .ci/install-deps)"
if [ ! -x "${VMP_CHROMIUM:-/usr/bin/chromium}" ]; then
  skip "chromium is not installed (Debian's chromium; .ci/install-deps --with-browser)"
fi
exec node "$here/$script" "$@"
