# SPDX-License-Identifier: MIT
# player_render: the Renderer interface the player's loop draws through, and NullRenderer (a
# backend that draws nothing), so the loop runs and is tested without OSMesa.
add_library(player_render STATIC src/renderer.cpp src/null_renderer.cpp)
add_library(player::render ALIAS player_render)
target_include_directories(player_render PUBLIC include PRIVATE src)
target_link_libraries(player_render PUBLIC player::model opencv_core PRIVATE fap_warnings
                      PUBLIC fap_sanitize)
