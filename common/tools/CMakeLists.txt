# SPDX-License-Identifier: MIT
add_executable(fap_tool fap_tool.cpp fap_tool_info.cpp fap_tool_codec.cpp fap_tool_plot.cpp)
target_link_libraries(fap_tool PRIVATE fap::core fap::node CLI11::CLI11 nlohmann_json::nlohmann_json
                      opencv_imgproc opencv_imgcodecs fap_warnings)

# side_by_side: videos next to each other in one video, kept in sync (the demo's input | overlay
# | avatar).
add_executable(side_by_side side_by_side.cpp)
target_link_libraries(side_by_side PRIVATE fap::media fap::node CLI11::CLI11 opencv_imgproc fap_warnings)
