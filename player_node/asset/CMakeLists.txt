# SPDX-License-Identifier: MIT
# player_asset: FaceMesh <-> glTF 2.0 (.glb/.gltf) with the MPEG-4 feature point map.
add_library(player_asset STATIC src/gltf_io.cpp)
add_library(player::asset ALIAS player_asset)
target_include_directories(player_asset PUBLIC include PRIVATE src)
target_link_libraries(player_asset PUBLIC player::model
                      PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json fap_warnings
                      PUBLIC fap_sanitize)
