# SPDX-License-Identifier: MIT
# player_render_osmesa: the OSMesa backend of the Renderer interface, the only GL code.
# OSMesa comes first and libGL / OpenGL::GL is never linked (GLVND would swallow every gl* call).
add_library(player_render_osmesa STATIC src/offscreen_renderer.cpp)
add_library(player::render_osmesa ALIAS player_render_osmesa)
target_include_directories(player_render_osmesa PUBLIC include PRIVATE src)
target_link_libraries(player_render_osmesa PUBLIC PkgConfig::OSMesa player::render
                      PRIVATE opencv_imgproc Eigen3::Eigen fap_warnings PUBLIC fap_sanitize)
