# SPDX-License-Identifier: MIT
# Tracker tests, one executable per area.

# --- test_tracker_node: tracker_node options, adapters, the built binary, eval/compare tools ---
add_executable(test_tracker_node test_tracker_node.cpp)
target_link_libraries(test_tracker_node PRIVATE tracker_node_app tracker::core fap::core fap::transport
                      opencv_imgcodecs opencv_imgproc opencv_videoio nlohmann_json::nlohmann_json
                      GTest::gtest_main fap_test_support fap_warnings)
target_compile_definitions(test_tracker_node PRIVATE
  FAP_SHARED_DATA="${FAP_SHARED_DATA}"
  TRACKER_NODE_PATH="$<TARGET_FILE:tracker_node>"
  FAP_TOOL_PATH="$<TARGET_FILE:fap_tool>"
  EVAL_TRACKING_PATH="$<TARGET_FILE:eval_tracking>"
  COMPARE_FAP_PATH="$<TARGET_FILE:compare_fap>")
add_dependencies(test_tracker_node tracker_node fap_tool eval_tracking compare_fap)
gtest_discover_tests(test_tracker_node PROPERTIES LABELS integration DISCOVERY_TIMEOUT 30)

# --- test_tracker_core: stages, FaceTracker on synthetic faces, to_faps, init boxes, franck ---
add_executable(test_tracker_core test_tracker_core.cpp)
target_link_libraries(test_tracker_core PRIVATE tracker::core fap::core opencv_imgproc
                      opencv_videoio GTest::gtest_main fap_warnings)
target_compile_definitions(test_tracker_core PRIVATE FAP_SHARED_DATA="${FAP_SHARED_DATA}")
gtest_discover_tests(test_tracker_core PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
# --- test_head_pose: the head model, the pose fit, and to_faps with the pose out (src/head_pose.*) ---
add_executable(test_head_pose test_head_pose.cpp)
target_include_directories(test_head_pose PRIVATE ${PROJECT_SOURCE_DIR}/tracker_node/src)
target_link_libraries(test_head_pose PRIVATE tracker::core fap::core GTest::gtest_main fap_warnings)
gtest_discover_tests(test_head_pose PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
# --- closed_loop.head_pose: a known head-pose animation rendered on the clone, tracked back, and
# FAPs 48/49/50/23/24 and 3 (head level or raised) checked against thresholds
# (scripts/closed_loop_head_pose.sh; ~15 s) ---
add_test(NAME closed_loop.head_pose
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/closed_loop_head_pose.sh
                 ${CMAKE_CURRENT_BINARY_DIR}/closed_loop_head_pose)
set_tests_properties(closed_loop.head_pose PROPERTIES
                     LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 180
                     ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR};CLIP=${FAP_SHARED_DATA}/video/franck.webm;LP_NUM_THREADS=1;MESA_SHADER_CACHE_DISABLE=true")
# eval_franck: developer harness, per-feature errors against the FG-NET GT (not run by ctest).
add_executable(eval_franck eval_franck.cpp)
target_link_libraries(eval_franck PRIVATE tracker::core fap::core opencv_imgcodecs opencv_imgproc opencv_videoio
                      fap_warnings)
# eval_robustness: the tracker on degraded copies of franck (dim, low-bit-rate H.264, noise, size,
# roll, absence), scored as eval_tracking scores. libavcodec (libx264) comes with libopencv-dev.
pkg_check_modules(LIBAV QUIET IMPORTED_TARGET libavcodec libavutil)
if(LIBAV_FOUND)
  # One harness, two trackers under test: fapcast's, and dlib's 68-point model for comparison
  # (eval_robustness_dlib, only when dlib is installed: scripts/setup.sh --with-dlib).
  function(add_robustness_tool name subject_source)
    add_executable(${name} eval_robustness.cpp degraded_video.cpp ${subject_source})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/tools)
    target_link_libraries(${name} PRIVATE tracker::core fap::core fap::node PkgConfig::LIBAV
                          opencv_imgproc opencv_videoio CLI11::CLI11 nlohmann_json::nlohmann_json
                          fap_warnings ${ARGN})
    target_compile_definitions(${name} PRIVATE FAP_SHARED_DATA="${FAP_SHARED_DATA}")
  endfunction()
  add_robustness_tool(eval_robustness tracker_under_test_fapcast.cpp)
  # degrade_video: one condition's degraded copy as PNG frames, for tracker_node / player_node.
  add_executable(degrade_video degrade_video.cpp degraded_video.cpp)
  target_link_libraries(degrade_video PRIVATE PkgConfig::LIBAV opencv_imgproc opencv_imgcodecs
                        opencv_videoio fap::node CLI11::CLI11 fap_warnings)
  add_test(NAME degrade_video.writes_the_frames
           COMMAND bash -c "v='${FAP_SHARED_DATA}/video/franck.webm'; [ -f \"$v\" ] || exit 77; \
d=$(mktemp -d) && trap 'rm -rf \"$d\"' EXIT && \
$<TARGET_FILE:degrade_video> \"$v\" \"$d/f\" --condition absence --max-frames 3 --absence-at 1 && \
[ $(ls \"$d/f\" | wc -l) -eq 53 ] && \
{ $<TARGET_FILE:degrade_video> \"$v\" \"$d/g\" --condition fog; [ $? -eq 2 ]; }")
  set_tests_properties(degrade_video.writes_the_frames PROPERTIES LABELS integration
                       SKIP_RETURN_CODE 77)
  find_package(dlib CONFIG QUIET)
  if(dlib_FOUND AND EXISTS /usr/share/dlib/shape_predictor_68_face_landmarks.dat)
    add_robustness_tool(eval_robustness_dlib tracker_under_test_dlib.cpp dlib::dlib)
    target_compile_definitions(eval_robustness_dlib PRIVATE
      DLIB_68_MODEL="/usr/share/dlib/shape_predictor_68_face_landmarks.dat")
  endif()
  # The figures of every condition on the tune half, against robustness_thresholds.json
  # (about 10-25 s each on 2 cores; skipped without the shared data).
  foreach(init gt auto)
    add_test(NAME eval_robustness.tune_${init}
             COMMAND eval_robustness --half tune --init ${init}
                     --check ${CMAKE_CURRENT_SOURCE_DIR}/robustness_thresholds.json)
    set_tests_properties(eval_robustness.tune_${init} PROPERTIES
                         LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 900)
  endforeach()
  # --check itself: a limit nobody meets is named and fails the run with exit 3.
  add_test(NAME eval_robustness.check_reports_a_missed_threshold
           COMMAND sh -c [[out=$("$0" --conditions clean --max-frames 25 --check "$1"); rc=$?
                           echo "$out"; [ $rc -eq 77 ] && exit 77
                           [ $rc -eq 3 ] && echo "$out" | grep -q "FAIL clean pupils_median_iod"]]
                   $<TARGET_FILE:eval_robustness> ${FAP_TEST_DATA}/robustness_check_must_fail.json)
  set_tests_properties(eval_robustness.check_reports_a_missed_threshold PROPERTIES
                       LABELS integration SKIP_RETURN_CODE 77)

  # --- test_degraded_video: the degradations map points as they move pixels; deterministic ---
  add_executable(test_degraded_video test_degraded_video.cpp degraded_video.cpp)
  target_link_libraries(test_degraded_video PRIVATE PkgConfig::LIBAV opencv_imgproc
                        GTest::gtest_main fap_warnings)
  gtest_discover_tests(test_degraded_video PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
else()
  message(STATUS "libavcodec/libavutil not found: eval_robustness and its test are not built")
endif()
