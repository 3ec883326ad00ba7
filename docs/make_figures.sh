#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Makes every picture in README.md and docs/images/ and the README's accuracy table from what ships
# (vmp/data/*) with the built vmp, so that new weights that forget the docs show up in the diff:
#   - docs/images/capture_squats.png  frames of the overlay of `vmp capture` on pose_squats.mp4 (and the
#                                     quick start's accuracy clip, scored against its truth)
#   - docs/images/viewer.png          that capture's viewer page in headless Chromium
#   - docs/images/viewer_rectify.png  a noisy walk, its rectification by the shipped prior, the truth
#   - docs/images/prior_samples.png, prior_interpolation.png, and the prior's held-out table
#                                     (`vmp eval --dataset`; needs ../shared/data)
#   - docs/images/prior_losses.png, capture_losses.png   the shipped runs' losses.csv (`vmp plot`)
#   - docs/images/synth_views.png     randomised training views (`vmp synth`)
#   - every figure written <!--f:NAME-->text<!--/f--> in README.md and docs/*.md (docs/figures/figures.py names
#     them: the shipped weights' metadata, the measurements above, the tests that print them, the recorded benchmark run)
#   - README.md's table between <!-- accuracy:begin --> and <!-- accuracy:end -->, and docs/TRAINING.md's
#     held-out tables of the prior between <!-- prior-heldout:begin --> and <!-- prior-heldout:end -->
#   - the speed tables of README.md (<!-- speed:begin -->) and docs/PERFORMANCE.md (<!-- speed-all:begin -->)
#     from the recorded run docs/bench/vmp_bench.json; with --bench, `vmp_bench all --torch` first
#     rewrites that file (about 8 more minutes; run it on a quiet machine)
# Work files go to build/figures/. About 12 minutes on 2 cores. Look at every picture afterwards.
#   bash docs/make_figures.sh [--bench]   (after bash .ci/build; chromium from .ci/install-deps --with-browser)
set -euo pipefail
cd "$(dirname "$0")/.."
VMP=./build/vmp/vmp
OUT=build/figures
IMG=docs/images
DATA=${VMP_SHARED_DATA:-../shared/data}
[[ -x $VMP ]] || { echo "make_figures: build vmp first (bash .ci/build)" >&2; exit 1; }
command -v chromium >/dev/null || { echo "make_figures: needs chromium (.ci/install-deps --with-browser)" >&2; exit 1; }
[[ -d $DATA ]] || { echo "make_figures: needs the shared motion capture at $DATA (VMP_SHARED_DATA)" >&2; exit 1; }
PY=python3
for p in /usr/bin/python3 python3; do $p -c "import numpy" 2>/dev/null && { PY=$p; break; }; done
mkdir -p "$OUT" "$IMG"
step() { echo "make_figures: $*" >&2; }

# Headless Chromium's picture of a viewer page as it opens (frame 1, paused).
screenshot() {
  chromium --headless=new --no-sandbox --use-gl=angle --use-angle=swiftshader --enable-unsafe-swiftshader \
    --hide-scrollbars --window-size=960,600 --virtual-time-budget=4000 --screenshot="$2" "file://$PWD/$1" 2>/dev/null
}

step "capture of a real person (pose_squats.mp4)"
$VMP capture vmp/data/video/pose_squats.mp4 -o $OUT/squats --overlay $OUT/squats/overlay.mp4 --html -q
$VMP frames $OUT/squats/overlay.mp4 --at 0,10,30,50 --height 420 -o $IMG/capture_squats.png
screenshot $OUT/squats/view.html $IMG/viewer.png

step "the accuracy clip of the quick start (build/share/vmp/walk.mp4, CMU 35_03 drawn on the stand-in body)"
$VMP capture build/share/vmp/walk.mp4 -o $OUT/walk -q
$VMP eval --capture $OUT/walk/motion.json --labels build/share/vmp/walk_labels.json | tail -1 > $OUT/walk_eval.txt

step "the tests whose measurements the docs quote: BlazePose against its original and MediaPipe, rectify's guard, live capture"
for t in test_blazepose test_rectify_guard test_capture_stream; do  # the figures they print are quoted in docs/
  ./build/tests/$t > $OUT/$t.txt || { cat $OUT/$t.txt >&2; exit 1; }
done

step "the shipped prior: a noisy walk rectified"
$PY vmp/reference/noisy_motion.py vmp/data/walk_35_03.npz $OUT/noisy.npz
$VMP rectify $OUT/noisy.npz -o $OUT/rectified.npz -q
$VMP view $OUT/noisy.npz $OUT/rectified.npz --reference vmp/data/walk_35_03.npz -o $OUT/rectify.html
screenshot $OUT/rectify.html $IMG/viewer_rectify.png

step "the shipped prior on the held-out takes (vmp eval --dataset), samples and interpolation"
$VMP dataset "$DATA" -o build/dataset -q --hold-out "cmu 131_01" --hold-out-subject "hdm05 mm" \
    --hold-out-action rotateArmsBothBackward1Reps   # the split the shipped prior was trained on (docs/TRAINING.md)
$VMP eval --dataset build/dataset --samples 8 --report $OUT/prior_heldout.md --pictures $OUT/prior -q
$VMP eval --dataset build/dataset --samples 8 --fit 0 --report $OUT/prior_heldout_fit0.md -q  # the encoder's mean, as the paper
$PY docs/figures/fill_block.py docs/TRAINING.md prior-heldout $OUT/prior_heldout.md
cp $OUT/prior/samples.png $IMG/prior_samples.png
cp $OUT/prior/interpolation.png $IMG/prior_interpolation.png

step "loss curves of the shipped runs"
$VMP plot vmp/data/prior/losses.csv -o $IMG/prior_losses.png --title "vmp/data/prior: stage I losses"
$VMP plot vmp/data/capture/losses.csv -o $IMG/capture_losses.png --title "vmp/data/capture: the landmark lifter's loss"

step "randomised training views"
$VMP synth vmp/data/walk_131_01.npz -o $OUT/views --views 8 --frames 8 --size 192 --seed 3 -q
$PY docs/figures/views_sheet.py $OUT/views $IMG/synth_views.png

step "the speed tables (docs/bench/vmp_bench.json)"
if [[ ${1:-} == --bench ]]; then
  mkdir -p docs/bench
  ./build/bench/vmp_bench all --torch --json docs/bench/vmp_bench.json > $OUT/vmp_bench.txt  # written whole or not at all
fi
step "the figures in README.md and docs/ (<!--f:NAME--> and the accuracy table)"
$PY docs/figures/figures.py --capture vmp/data/capture --squats $OUT/squats/motion.json \
  --mediapipe vmp/data/video/pose_squats.full.json --prior-report $OUT/prior_heldout.md \
  --prior-report-fit0 $OUT/prior_heldout_fit0.md --walk-eval $OUT/walk_eval.txt \
  --blazepose-log $OUT/test_blazepose.txt --rectify-log $OUT/test_rectify_guard.txt \
  --stream-log $OUT/test_capture_stream.txt --bench docs/bench/vmp_bench.json -o $OUT/figures.json
$PY docs/figures/accuracy_table.py $OUT/figures.json > $OUT/accuracy.md
$PY docs/figures/fill_block.py README.md accuracy $OUT/accuracy.md
$PY docs/figures/fill_inline.py $OUT/figures.json README.md docs/*.md
$PY docs/figures/performance_table.py docs/bench/vmp_bench.json --summary > $OUT/speed.md
$PY docs/figures/fill_block.py README.md speed $OUT/speed.md
$PY docs/figures/performance_table.py docs/bench/vmp_bench.json --all > $OUT/speed_all.md
$PY docs/figures/fill_block.py docs/PERFORMANCE.md speed-all $OUT/speed_all.md
step "done: look at docs/images/*.png and git diff README.md docs/TRAINING.md docs/PERFORMANCE.md"
