# SPDX-License-Identifier: MIT
# tracker_node's libraries and the built tracker_node.

# tracker_core: stages, FaceTracker on synthetic faces and on franck, to_faps, init boxes, and
# (white box: it sees core/src) the head model and the pose fit.
fap_add_gtest(test_tracker_core LABEL unit
  SOURCES core/test_tracker_core.cpp core/test_head_pose.cpp core/test_neutral_patch.cpp
          core/test_mirror_axis.cpp
  LIBS tracker::core fap::core opencv_imgproc opencv_videoio)
target_include_directories(test_tracker_core PRIVATE ${PROJECT_SOURCE_DIR}/tracker_node/core/src
                                                     ${PROJECT_SOURCE_DIR}/tools/eval)

# tracker_app: the options, the CSV and points outputs and the video source (white box: it sees
# app/src).
fap_add_gtest(test_tracker_app LABEL unit SOURCES app/test_tracker_app.cpp
  LIBS tracker::app tracker::core fap::core fap::transport opencv_imgcodecs opencv_imgproc
       opencv_videoio nlohmann_json::nlohmann_json)
target_include_directories(test_tracker_app PRIVATE ${PROJECT_SOURCE_DIR}/tracker_node/app/src
                                                    ${CMAKE_CURRENT_SOURCE_DIR})

# The built tracker_node run as a user runs it.
fap_add_gtest(test_tracker_node LABEL integration SOURCES test_tracker_node.cpp
  LIBS tracker::app tracker::core fap::core fap::transport opencv_imgcodecs opencv_imgproc
       opencv_videoio nlohmann_json::nlohmann_json
  DEFINES TRACKER_NODE_PATH="$<TARGET_FILE:tracker_node>" FAP_TOOL_PATH="$<TARGET_FILE:fap_tool>"
          EVAL_TRACKING_PATH="$<TARGET_FILE:eval_tracking>"
  DEPENDS tracker_node fap_tool eval_tracking)
target_include_directories(test_tracker_node PRIVATE ${PROJECT_SOURCE_DIR}/tracker_node/app/src)
