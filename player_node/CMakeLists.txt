# SPDX-License-Identifier: MIT
# player_node: the MPEG-4 face model, its deformation by FAPs, the render LOD, glTF assets, the
# renderer interface and its OSMesa backend, clone mode and the program's loops. One folder per
# library; a library sees only its own src/ and the include/ of what it links (the floors:
# model <- deform <- lod, model <- asset, model <- render <- render_osmesa, model <- clone;
# app draws through render and never sees GL; main hands it the OSMesa backend; serve is the
# HTTP adapter only app links).
add_subdirectory(model)
add_subdirectory(deform)
add_subdirectory(lod)
add_subdirectory(asset)
add_subdirectory(render)
add_subdirectory(render_osmesa)
add_subdirectory(clone)
add_subdirectory(serve)
add_subdirectory(app)

add_executable(player_node main.cpp)
target_link_libraries(player_node PRIVATE player::app player::render_osmesa fap::program fap_warnings
                      fap_sanitize)
