# SPDX-License-Identifier: MIT
# fap_bridge: fapcast's FAPs <-> the VMC protocol the avatar apps speak. A program of its own like
# the two nodes: its table is common/avatar (pure), its adapters (DDS, OSC) are app/.
add_subdirectory(app)

add_executable(fap_bridge main.cpp)
target_link_libraries(fap_bridge PRIVATE bridge::app fap::program fap_warnings fap_sanitize)

# The built-in head (or a clone) with ARKit's 52 blendshapes as glTF morph targets, for three.js,
# Blender or Unity users who drive a face from any ARKit source.
add_executable(fap_arkit_head arkit_head.cpp)
target_link_libraries(fap_arkit_head PRIVATE fap::avatar fap::program player::model player::deform
                      player::asset player::clone CLI11::CLI11 opencv_imgcodecs fap_warnings
                      fap_sanitize)
