# SPDX-License-Identifier: MIT
# tracker_core: marker-free face feature tracking -> MPEG-4 FAPs (OpenCV core/imgproc/objdetect only).
add_library(tracker_core STATIC
  src/init_boxes.cpp
  src/auto_init.cpp
  src/stage_motion.cpp
  src/stage_eyes.cpp
  src/stage_mouth.cpp
  src/face_tracker.cpp
  src/face_signature.cpp
  src/intensity_normalizer.cpp
  src/track_eyes.cpp
  src/track_mouth.cpp
  src/head_pose.cpp
  src/fap_conversion.cpp
  src/fap_smoother.cpp
)
add_library(tracker::core ALIAS tracker_core)
target_include_directories(tracker_core PUBLIC include PRIVATE src)
target_link_libraries(tracker_core
  PUBLIC fap::core opencv_core opencv_imgproc
  PRIVATE opencv_objdetect nlohmann_json::nlohmann_json fap_warnings fap_sanitize)

# ---- tracker_node executable (owned by the TRACKER NODE engineer) ----
# tracker_node_app: the node's adapters (options, video source, outputs, DDS publisher, loop);
# a library so test_tracker_node can test them. Only this layer touches videoio and DDS.
add_library(tracker_node_app STATIC
  src/node/tracker_options.cpp
  src/node/video_source.cpp
  src/node/track_csv.cpp
  src/node/overlay.cpp
  src/node/points_out.cpp
  src/node/fap_publisher.cpp
  src/node/run_tracker.cpp
  src/node/run_replay.cpp
)
target_include_directories(tracker_node_app PUBLIC src)
target_link_libraries(tracker_node_app
  PUBLIC tracker::core fap::core fap::node opencv_core opencv_videoio fap_sanitize
  PRIVATE fap::transport fap::media opencv_imgproc opencv_imgcodecs CLI11::CLI11
          nlohmann_json::nlohmann_json fap_warnings)
add_executable(tracker_node main.cpp)
target_link_libraries(tracker_node PRIVATE tracker_node_app fap_warnings)
