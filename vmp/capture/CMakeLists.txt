# SPDX-License-Identifier: MIT
# Video in and out: frames read from files, cameras and image folders, people found and tracked, the
# capture pipeline, and the renderer that draws a motion on the body (video out, synthetic views).
vmp_library(vmp_capture SOURCES batch.cpp capture_detail.cpp capture_pipeline.cpp capture_stream.cpp foreground.cpp head_marks.cpp image_point_fit.cpp person_track.cpp motion_pictures.cpp render.cpp scene_random.cpp synthetic_views.cpp video_frames.cpp
            PUBLIC vmp_model vmp_landmarks ${OpenCV_LIBS} PRIVATE glm::glm)
