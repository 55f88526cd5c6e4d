# SPDX-License-Identifier: MIT
# The evaluation harnesses: how fapcast is scored against ground truth, degraded video, a
# landmark model (dlib, for comparison only) and closed loops through the avatar. Built with the
# tests; their runs are ctests labelled slow (skipped without the shared data).
set(eval_dir ${CMAKE_CURRENT_SOURCE_DIR})

# Scoring a run: eval_tracking (points against the GT), compare_fap (two .fap files, per FAP),
# head_pose_fap (a known head-pose animation for the closed loop).
add_executable(eval_tracking eval_tracking.cpp)
target_link_libraries(eval_tracking PRIVATE fap::core fap::program CLI11::CLI11 nlohmann_json::nlohmann_json
                      fap_warnings fap_sanitize)
add_executable(compare_fap compare_fap.cpp)
target_link_libraries(compare_fap PRIVATE fap::core fap::program CLI11::CLI11 nlohmann_json::nlohmann_json
                      fap_warnings fap_sanitize)
add_executable(head_pose_fap head_pose_fap.cpp)
target_link_libraries(head_pose_fap PRIVATE fap::core fap::program CLI11::CLI11 fap_warnings fap_sanitize)

# pose_reference: a head-pose reference from the FG-NET annotation (PnP against a mean 3-D
# face, OpenCV calib3d) and a tracker's FAPs 48-50 against it.
if(TARGET opencv_calib3d)
  add_library(pose_reference_core STATIC pose_reference_core.cpp)
  target_include_directories(pose_reference_core PUBLIC ${eval_dir})
  target_link_libraries(pose_reference_core PUBLIC fap::core opencv_core opencv_calib3d
                        PRIVATE fap_warnings fap_sanitize)
  add_executable(pose_reference pose_reference.cpp)
  target_link_libraries(pose_reference PRIVATE pose_reference_core fap::core fap::program
                        CLI11::CLI11 fap_warnings fap_sanitize)
  # compare_dlib: a tracker's points against dlib_points' per frame (clips without ground truth).
  add_executable(compare_dlib compare_dlib.cpp)
  target_link_libraries(compare_dlib PRIVATE pose_reference_core fap::core fap::program
                        CLI11::CLI11 nlohmann_json::nlohmann_json fap_warnings fap_sanitize)
else()
  message(STATUS "OpenCV calib3d not found: pose_reference is not built")
endif()

# eval_franck: per-feature errors against the FG-NET GT (a developer's harness, not run by ctest).
add_executable(eval_franck eval_franck.cpp)
target_link_libraries(eval_franck PRIVATE tracker::core fap::core opencv_imgcodecs opencv_imgproc
                      opencv_videoio fap_warnings)

find_package(dlib CONFIG QUIET)
set(dlib_model /usr/share/dlib/shape_predictor_68_face_landmarks.dat)
if(dlib_FOUND AND EXISTS ${dlib_model})
  set(have_dlib TRUE)
endif()

# eval_robustness: the tracker on degraded copies of franck (dim, low-bit-rate H.264, noise, size,
# roll, absence), scored as eval_tracking scores. libavcodec (libx264) comes with libopencv-dev.
pkg_check_modules(LIBAV QUIET IMPORTED_TARGET libavcodec libavutil)
if(LIBAV_FOUND)
  # One harness, two trackers under test: fapcast's, and dlib's 68-point model for comparison
  # (eval_robustness_dlib, only when dlib is installed: scripts/setup.sh --with-dlib).
  function(add_robustness_tool name subject_source)
    add_executable(${name} eval_robustness.cpp degraded_video.cpp condition_families.cpp
                   ${subject_source})
    target_link_libraries(${name} PRIVATE tracker::core fap::core fap::program PkgConfig::LIBAV
                          opencv_imgproc opencv_imgcodecs opencv_videoio CLI11::CLI11 nlohmann_json::nlohmann_json
                          fap_warnings ${ARGN})
    target_compile_definitions(${name} PRIVATE FAP_SHARED_DATA="${FAP_SHARED_DATA}")
  endfunction()
  add_robustness_tool(eval_robustness tracker_under_test_fapcast.cpp)
  if(have_dlib)
    add_robustness_tool(eval_robustness_dlib tracker_under_test_dlib.cpp dlib::dlib)
    target_compile_definitions(eval_robustness_dlib PRIVATE DLIB_68_MODEL="${dlib_model}")
  endif()
  # degrade_video: one condition's degraded copy as PNG frames, for tracker_node / player_node.
  add_executable(degrade_video degrade_video.cpp degraded_video.cpp condition_families.cpp)
  target_link_libraries(degrade_video PRIVATE PkgConfig::LIBAV opencv_imgproc opencv_imgcodecs
                        opencv_videoio fap::program CLI11::CLI11 fap_warnings)
else()
  message(STATUS "libavcodec/libavutil not found: eval_robustness and degrade_video are not built")
endif()

# eval_likeness: a render against the person's photo by dlib's 68 landmarks (comparison only).
if(have_dlib)
  # dlib_landmarks: the 68 points both comparison harnesses measure with (one measurer).
  add_library(dlib_landmarks STATIC dlib_landmarks.cpp)
  target_include_directories(dlib_landmarks PUBLIC ${eval_dir})
  target_link_libraries(dlib_landmarks PUBLIC opencv_core PRIVATE dlib::dlib opencv_imgproc
                        fap_warnings)
  target_compile_definitions(dlib_landmarks PRIVATE DLIB_68_MODEL="${dlib_model}")
  add_executable(eval_likeness eval_likeness.cpp)
  target_link_libraries(eval_likeness PRIVATE dlib_landmarks opencv_imgproc opencv_imgcodecs
                        Eigen3::Eigen CLI11::CLI11 nlohmann_json::nlohmann_json fap_warnings)
  # eval_transfer: the person's video and the avatar's render by the same dlib landmarks, per
  # feature the person-avatar r beside a ceiling (the person against a noisy copy).
  add_executable(eval_transfer eval_transfer.cpp)
  target_link_libraries(eval_transfer PRIVATE dlib_landmarks fap::core fap::program opencv_imgproc
                        opencv_imgcodecs opencv_videoio CLI11::CLI11 nlohmann_json::nlohmann_json
                        fap_warnings)
  # dlib_points: dlib's 68 points on every frame, a second pose reference beside the annotation.
  add_executable(dlib_points dlib_points.cpp)
  target_link_libraries(dlib_points PRIVATE dlib_landmarks fap::core fap::program opencv_imgproc
                        opencv_imgcodecs opencv_videoio CLI11::CLI11 fap_warnings)
endif()

if(NOT FAP_BUILD_TESTS)
  return()
endif()
add_subdirectory(tests)
