# SPDX-License-Identifier: MIT
# player_lod: the triangles a renderer draws (meshoptimizer), checked against probe deformations.
add_library(player_lod STATIC src/render_lod.cpp)
add_library(player::lod ALIAS player_lod)
target_include_directories(player_lod PUBLIC include PRIVATE src)
target_link_libraries(player_lod PUBLIC player::deform
                      PRIVATE Eigen3::Eigen meshoptimizer::meshoptimizer fap_warnings
                      PUBLIC fap_sanitize)
