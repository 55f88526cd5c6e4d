# SPDX-License-Identifier: MIT
# tracker_node: the tracking core (no video I/O, no DDS) and the program's adapters around it.
add_subdirectory(core)
add_subdirectory(app)

add_executable(tracker_node main.cpp)
target_link_libraries(tracker_node PRIVATE tracker::app fap::program fap_warnings fap_sanitize)
