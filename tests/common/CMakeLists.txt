# SPDX-License-Identifier: MIT
# The shared libraries' tests (common/): core, program, transport, and the tools with the media
# library they write through.
fap_add_gtest(test_fap_core LABEL unit
  SOURCES core/test_fap_table.cpp core/test_feature_points.cpp core/test_fapu.cpp
          core/test_fap_frame.cpp core/test_fap_file.cpp core/test_fap_codec.cpp
          core/test_loss_recovery.cpp core/test_texture_points.cpp core/test_atomic_output.cpp
  LIBS fap::core nlohmann_json::nlohmann_json
  DEFINES FAP_TOOL_PATH="$<TARGET_FILE:fap_tool>" DEPENDS fap_tool)

fap_add_gtest(test_fap_program LABEL unit SOURCES program/test_fap_program.cpp LIBS fap::program)

# The tools (fap_tool plot, side_by_side) run as built, and the video writer they share with the
# programs (fap_media).
fap_add_gtest(test_fap_tools LABEL unit SOURCES tools/test_fap_tools.cpp
  LIBS fap::core fap::media opencv_imgcodecs opencv_imgproc
  DEFINES FAP_TOOL_PATH="$<TARGET_FILE:fap_tool>" SIDE_BY_SIDE_PATH="$<TARGET_FILE:side_by_side>"
  DEPENDS fap_tool side_by_side)

# FAPs <-> ARKit / VRM blendshape names and Unity poses (fap_avatar): one test per row family.
fap_add_gtest(test_fap_avatar LABEL unit SOURCES avatar/test_fap_avatar.cpp
  LIBS fap::avatar fap::core)

add_subdirectory(transport)
add_subdirectory(bridge)
