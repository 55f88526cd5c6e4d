# SPDX-License-Identifier: MIT
# tracker_app: tracker_node's adapters around the core (options, video source, file outputs, the
# DDS publisher, the tracking and replay loops). Only this layer touches videoio and DDS; its API
# is what main calls (include/tracker_app), the rest is private.
add_library(tracker_app STATIC
  src/tracker_options.cpp
  src/video_source.cpp
  src/track_csv.cpp
  src/overlay.cpp
  src/points_out.cpp
  src/fap_publisher.cpp
  src/run_tracker.cpp
  src/run_replay.cpp
)
add_library(tracker::app ALIAS tracker_app)
target_include_directories(tracker_app PUBLIC include PRIVATE src)
target_link_libraries(tracker_app
  PUBLIC tracker::core fap::core fap::program fap_sanitize
  PRIVATE fap::transport fap::media opencv_core opencv_videoio opencv_imgproc opencv_imgcodecs
          CLI11::CLI11 nlohmann_json::nlohmann_json fap_warnings)
