# SPDX-License-Identifier: MIT
# fap_bridge: fapcast's FAPs <-> the VMC protocol the avatar apps speak. A program of its own like
# the two nodes: its table is common/avatar (pure), its adapters (DDS, OSC) are app/.
add_subdirectory(app)

add_executable(fap_bridge main.cpp)
target_link_libraries(fap_bridge PRIVATE bridge::app fap::program fap_warnings fap_sanitize)
