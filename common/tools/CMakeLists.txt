# SPDX-License-Identifier: MIT
add_executable(fap_tool fap_tool.cpp fap_tool_info.cpp fap_tool_codec.cpp)
target_link_libraries(fap_tool PRIVATE fap::core CLI11::CLI11 nlohmann_json::nlohmann_json fap_warnings)
