# SPDX-License-Identifier: MIT
# tracker_core: marker-free face feature tracking -> MPEG-4 FAPs (OpenCV core/imgproc/objdetect
# only). src/ is grouped by feature; its headers are the core's own (include paths from src/).
add_library(tracker_core STATIC
  src/init/init_boxes.cpp
  src/init/auto_init.cpp
  src/head/nose_motion.cpp
  src/head/head_pose.cpp
  src/head/eye_corners.cpp
  src/head/neutral_patch.cpp
  src/eyes/pupil_stage.cpp
  src/eyes/lid_stage.cpp
  src/eyes/track_eyes.cpp
  src/brows/brow_stage.cpp
  src/mouth/mouth_edges.cpp
  src/mouth/mouth_profile.cpp
  src/faps/fap_conversion.cpp
  src/faps/fap_smoother.cpp
  src/face_tracker.cpp
  src/face_signature.cpp
  src/intensity_normalizer.cpp
  src/mirror_axis.cpp
)
add_library(tracker::core ALIAS tracker_core)
target_include_directories(tracker_core PUBLIC include PRIVATE src)
target_link_libraries(tracker_core
  PUBLIC fap::core opencv_core opencv_imgproc
  PRIVATE opencv_objdetect nlohmann_json::nlohmann_json fap_warnings fap_sanitize)
