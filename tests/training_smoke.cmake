# SPDX-License-Identifier: MIT
# Both training stages run from their documented commands, briefly, and what they export loads in vmp:
# stage I on the bundled walk, stage II on views `vmp synth` renders, then `vmp rectify` and
# `vmp capture` with the result. Skips without a python3 that imports torch (tests/skip.cmake: a
# failure under VMP_REQUIRE_ALL=1).
#   cmake -DVMP=<vmp> -DSOURCE=<source dir> -DOUT=<scratch> -P training_smoke.cmake
include(${CMAKE_CURRENT_LIST_DIR}/torch_python.cmake)
vmp_require_torch()
set(python ${torch_python})
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "${cmd} failed (${rc}):\n${out}\n${err}")
  endif()
  set(last_out "${out}${err}" PARENT_SCOPE)
endfunction()
# The last run printed `text`, and `csv` has `count` lines (its header included).
function(expect_said_and_rows text csv count what)
  string(FIND "${last_out}" "${text}" at)
  file(STRINGS ${csv} rows)
  list(LENGTH rows n)
  if(at EQUAL -1 OR NOT n EQUAL ${count})
    message(FATAL_ERROR "${what}: expected it to print '${text}' and ${csv} to have ${count} lines, got ${n}:\n${last_out}")
  endif()
endfunction()
# The last run printed `text`.
function(expect_said text what)
  string(FIND "${last_out}" "${text}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${what}:\n${last_out}")
  endif()
endfunction()
# A .safetensors file's header (its metadata first) holds `text`.
function(expect_in_metadata file text what)
  file(READ ${file} header OFFSET 8 LIMIT 16384)
  string(FIND "${header}" "${text}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${what}:\n${header}")
  endif()
endfunction()
# The command fails, and its error output says `text`.
function(expect_refused text what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(FIND "${err}" "${text}" at)
  if(rc EQUAL 0 OR at EQUAL -1)
    message(FATAL_ERROR "${what}:\n${out}${err}")
  endif()
endfunction()
set(walk ${SOURCE}/vmp/data/walk_131_01.npz)
run(${VMP} init-model --config tiny -o ${OUT}/random)
run(${python} ${SOURCE}/vmp/reference/train_prior.py --vmp ${VMP} --body ${OUT}/random/body.safetensors --out ${OUT}/prior
    --d-model 32 --layers 2 --ff 48 --steps 30 --batch 4 --save-every 20 ${walk})
run(${python} ${SOURCE}/vmp/reference/train_prior.py --vmp ${VMP} --body ${OUT}/random/body.safetensors --out ${OUT}/prior
    --d-model 32 --layers 2 --ff 48 --steps 40 --batch 4 --resume ${walk})
expect_said("resumed at step 30" "train_prior.py --resume did not continue from the checkpoint")
run(${VMP} rectify ${walk} -o ${OUT}/rectified.npz --model ${OUT}/prior -q)
# From a `vmp dataset` folder: six takes (copies of the walk), about half held out; the validation
# loss is reported and written to losses.csv at every check.
foreach(take a b c d e f)
  file(MAKE_DIRECTORY ${OUT}/data/${take})
  file(COPY_FILE ${walk} ${OUT}/data/${take}/walk_${take}.npz)
endforeach()
file(WRITE ${OUT}/data/a/LICENSE "Attribution-NonCommercial 4.0 International\n")
run(${VMP} dataset ${OUT}/data -o ${OUT}/dataset --validation 0.5 -q)
run(${python} ${SOURCE}/vmp/reference/train_prior.py --dataset ${OUT}/dataset --body ${OUT}/random/body.safetensors
    --out ${OUT}/prior_ds --d-model 32 --layers 2 --ff 48 --steps 20 --batch 4 --save-every 10 --val-windows 8)
expect_said_and_rows("step 20: validation loss" ${OUT}/prior_ds/losses.csv 3 "train_prior.py --dataset (2 checks)")
# The data's terms travel with the weights; --resume at the last step only exports again (keeping the
# last logged loss).
run(${python} ${SOURCE}/vmp/reference/train_prior.py --dataset ${OUT}/dataset --body ${OUT}/random/body.safetensors
    --out ${OUT}/prior_ds --d-model 32 --layers 2 --ff 48 --steps 20 --batch 4 --save-every 10 --val-windows 8 --resume)
foreach(want "non-commercial use only" "final_loss")
  expect_in_metadata(${OUT}/prior_ds/motion_generator.safetensors "${want}" "the dataset-trained weights' metadata lacks '${want}'")
endforeach()
# --init starts from exported weights of the same config, and refuses another config.
run(${python} ${SOURCE}/vmp/reference/train_prior.py --dataset ${OUT}/dataset --body ${OUT}/random/body.safetensors
    --out ${OUT}/prior_init --d-model 32 --layers 2 --ff 48 --steps 2 --batch 4 --val-windows 4 --init ${OUT}/prior_ds
    --draw duration)
expect_said("starting from the weights in" "train_prior.py --init did not start from the given weights")
# (--draw duration, windows in proportion to the clips' lengths, is recorded with the weights.)
expect_in_metadata(${OUT}/prior_init/motion_generator.safetensors "duration" "train_prior.py --draw duration is not in the weights' metadata")
expect_refused("has another config" "train_prior.py --init with another config should fail naming it"
               ${python} ${SOURCE}/vmp/reference/train_prior.py --dataset ${OUT}/dataset
               --body ${OUT}/random/body.safetensors --out ${OUT}/prior_bad --d-model 16 --layers 2 --ff 48
               --steps 2 --batch 4 --init ${OUT}/prior_ds)
# --equal-databases rescales the dataset's weights, so it is refused without --draw weight.
expect_refused("it needs --draw weight" "train_prior.py --equal-databases without --draw weight should fail saying so"
               ${python} ${SOURCE}/vmp/reference/train_prior.py --dataset ${OUT}/dataset
               --body ${OUT}/random/body.safetensors --out ${OUT}/prior_bad --equal-databases)
# --init from a narrower feed-forward grows it (the engine runs the grown prior); --equal-databases is recorded.
run(${python} ${SOURCE}/vmp/reference/train_prior.py --dataset ${OUT}/dataset --body ${OUT}/random/body.safetensors
    --out ${OUT}/prior_wide --d-model 32 --layers 2 --ff 96 --steps 2 --batch 4 --val-windows 4 --init ${OUT}/prior_ds
    --draw weight --equal-databases)
expect_said("feed-forward grown from 48 to 96" "train_prior.py --init with a narrower feed-forward did not grow it")
expect_in_metadata(${OUT}/prior_wide/motion_generator.safetensors "equal_databases\\\": true" "train_prior.py --equal-databases is not in the weights' metadata")
run(${VMP} rectify ${walk} -o ${OUT}/rectified_wide.npz --model ${OUT}/prior_wide -q)
# Coverage: a motion against itself is covered exactly (median nearest-frame distance 0).
run(${python} ${SOURCE}/vmp/reference/motion_coverage.py --vmp ${VMP} --body ${OUT}/random/body.safetensors --test ${walk} ${walk})
expect_said("median 0.0 /" "motion_coverage.py: a motion does not cover itself")
run(${VMP} synth ${walk} -o ${OUT}/views --views 6 -q)
run(${VMP} synth ${walk} -o ${OUT}/held --views 2 --seed 9 -q)
run(${python} ${SOURCE}/vmp/reference/train_video.py ${OUT}/views --prior ${OUT}/prior --body ${OUT}/random/body.safetensors
    --out ${OUT}/capture --holdout ${OUT}/held --steps 4 --finetune 2 --batch 2 --save-every 2 --cosine)
expect_said("held-out after training: MPJPE" "train_video.py reported no held-out error")
# Held-out figures at steps 0, 2 and 4; a resumed run appends to them; --init starts a new run from the weights.
run(${python} ${SOURCE}/vmp/reference/train_video.py ${OUT}/views --prior ${OUT}/prior --body ${OUT}/random/body.safetensors
    --out ${OUT}/capture --holdout ${OUT}/held --steps 6 --finetune 2 --batch 2 --save-every 2 --cosine --resume)
expect_said_and_rows("resumed at step 4" ${OUT}/capture/heldout.csv 5 "train_video.py --resume (held-out rows for steps 0-6)")
run(${python} ${SOURCE}/vmp/reference/train_video.py ${OUT}/views --prior ${OUT}/prior --body ${OUT}/random/body.safetensors
    --out ${OUT}/capture_init --init ${OUT}/capture --steps 2 --finetune 0 --batch 2)
expect_said("starting the video encoder from" "train_video.py --init did not start from the given weights")
# Stage 0, the backbone alone on keypoint heatmaps: held-out rows at steps 0, 2 and 4, --resume appends; its
# export starts stage II's backbone and, with --heatmap, stage II's heatmap head.
run(${python} -c "import sys; sys.path.insert(0, '${SOURCE}/vmp/reference'); import train_keypoints, train_video, train_landmarks, train_prior; train_keypoints.self_check(); train_video.self_check(); train_landmarks.self_check(); train_prior.self_check()")
run(${python} ${SOURCE}/vmp/reference/train_keypoints.py ${OUT}/views --holdout ${OUT}/held --out ${OUT}/keypoints
    --steps 4 --batch 4 --save-every 2)
expect_said_and_rows("step 4: 2 held-out clips" ${OUT}/keypoints/heldout.csv 4 "train_keypoints.py (held-out rows for steps 0-4)")
run(${python} ${SOURCE}/vmp/reference/train_keypoints.py ${OUT}/views --holdout ${OUT}/held --out ${OUT}/keypoints
    --steps 6 --batch 4 --save-every 2 --resume)
expect_said_and_rows("resumed at step 4" ${OUT}/keypoints/heldout.csv 5 "train_keypoints.py --resume (held-out rows for steps 0-6)")
# ... with the teacher terms (which first score the teacher itself) and a float16 export, which vmp captures with.
run(${python} ${SOURCE}/vmp/reference/train_video.py ${OUT}/views --prior ${OUT}/prior --body ${OUT}/random/body.safetensors
    --out ${OUT}/capture_kp --holdout ${OUT}/held --backbone ${OUT}/keypoints --heatmap 1 --latent 1 --orient 1 --half
    --steps 2 --finetune 0 --batch 2)
foreach(said "starting the backbone from" "the teacher's own held-out errors")
  expect_said("${said}" "train_video.py --backbone --latent --orient did not say '${said}'")
endforeach()
# The keypoint-lifting encoder's stage II on stage 0's backbone and heatmaps: held-out rows at steps 2 and 4,
# the teacher's floor first, a whole model folder at the end.
run(${python} ${SOURCE}/vmp/reference/train_lifter.py ${OUT}/views --holdout ${OUT}/held --keypoints ${OUT}/keypoints
    --prior ${OUT}/prior --body ${OUT}/random/body.safetensors --out ${OUT}/lifter --steps 4 --batch 2 --save-every 2 --half)
expect_said_and_rows("the teacher's own held-out errors" ${OUT}/lifter/heldout.csv 3 "train_lifter.py (held-out rows for steps 2 and 4)")
if(NOT EXISTS ${OUT}/lifter/video_encoder.safetensors OR NOT EXISTS ${OUT}/lifter/motion_generator.safetensors)
  message(FATAL_ERROR "train_lifter.py wrote no model folder:\n${last_out}")
endif()
# ... on the training clips' labels plus the net's own keypoint errors, with the 3-D term through the generator.
run(${python} ${SOURCE}/vmp/reference/train_lifter.py ${OUT}/views --holdout ${OUT}/held --keypoints ${OUT}/keypoints
    --prior ${OUT}/prior --body ${OUT}/random/body.safetensors --out ${OUT}/lifter_residuals --steps 2 --batch 2
    --save-every 2 --train-on residuals --joints-weight 1)
expect_said_and_rows("the training clips' predicted keypoints are" ${OUT}/lifter_residuals/heldout.csv 2
                     "train_lifter.py --train-on residuals --joints-weight (a held-out row for step 2)")
if(NOT EXISTS ${OUT}/lifter_residuals/video_encoder.safetensors)
  message(FATAL_ERROR "train_lifter.py --train-on residuals wrote no model folder:\n${last_out}")
endif()
# The landmark lifter's stage II: rendered views through BlazePose (lite, to be brief) and geometric views
# of a dataset's training clips; the prior's floor first, a held-out row at step 2, a whole model folder.
file(MAKE_DIRECTORY ${OUT}/mocap)
file(COPY ${walk} ${SOURCE}/vmp/data/walk_35_03.npz DESTINATION ${OUT}/mocap)
run(${VMP} dataset ${OUT}/mocap -o ${OUT}/dataset -q)
run(${VMP} synth ${walk} -o ${OUT}/lm_views --views 3 --frames 8 --size 96 --landmarks lite
    --body ${OUT}/random/body.safetensors --seed 0 -q)
run(${VMP} synth ${walk} -o ${OUT}/lm_held --views 2 --frames 8 --size 96 --landmarks lite
    --body ${OUT}/random/body.safetensors --seed 1 -q)
run(${python} ${SOURCE}/vmp/reference/train_landmarks.py --dataset ${OUT}/dataset --rendered ${OUT}/lm_views
    --holdout ${OUT}/lm_held --prior ${OUT}/prior --body ${OUT}/random/body.safetensors --out ${OUT}/landmark_lifter
    --steps 2 --batch 2 --save-every 2 --joints-weight 1 --half --mirror)
expect_said_and_rows("the prior's own floor on the held-out views" ${OUT}/landmark_lifter/heldout.csv 2
                     "train_landmarks.py (a held-out row for step 2)")
# The image-point fit beside the lifter (fit_landmarks.py, an experiment in the reference), briefly.
run(${python} ${SOURCE}/vmp/reference/fit_landmarks.py --holdout ${OUT}/lm_held --model ${OUT}/landmark_lifter
    --prior ${OUT}/prior --body ${OUT}/random/body.safetensors --steps 2)
expect_said("step both passes fitted, then averaged" "fit_landmarks.py (its four rows)")
run(${VMP} render ${walk} -o ${OUT}/walk.avi --seconds 0.4 --width 160 --height 120 -q)
run(${VMP} capture ${OUT}/walk.avi -o ${OUT}/captured_landmarks --model ${OUT}/landmark_lifter --landmarks lite -q)
run(${VMP} capture ${OUT}/walk.avi -o ${OUT}/captured_fitted --model ${OUT}/landmark_lifter --landmarks lite --fit 1 -q)
run(${VMP} capture ${OUT}/walk.avi -o ${OUT}/captured_lifter --model ${OUT}/lifter -q)
if(NOT EXISTS ${OUT}/captured_lifter/motion.npz)
  message(FATAL_ERROR "vmp capture with the keypoint lifter wrote no motion:\n${last_out}")
endif()
run(${VMP} capture ${OUT}/walk.avi -o ${OUT}/captured --model ${OUT}/capture_kp -q)
# Views longer than every motion: a clear error, no folder.
execute_process(COMMAND ${VMP} synth ${walk} -o ${OUT}/too_long --frames 100000 -q RESULT_VARIABLE rc ERROR_VARIABLE err)
string(FIND "${err}" "every motion is shorter than --frames 100000" at)
if(rc EQUAL 0 OR at EQUAL -1 OR EXISTS ${OUT}/too_long)
  message(FATAL_ERROR "vmp synth --frames 100000 on a 3-s walk: expected a clear error and no folder, got ${rc}:\n${err}")
endif()
foreach(f prior/motion_encoder.safetensors prior/motion_generator.safetensors capture/video_encoder.safetensors
          capture/motion_generator.safetensors captured/motion.npz rectified.npz
          landmark_lifter/video_encoder.safetensors landmark_lifter/motion_generator.safetensors captured_landmarks/motion.npz
          captured_fitted/motion.npz)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "${f} was not written")
  endif()
endforeach()
