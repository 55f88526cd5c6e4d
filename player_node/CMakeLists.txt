# SPDX-License-Identifier: MIT
# player_node: MPEG-4 face model (player_model), FAP deformation (player_deform), glTF assets
# (player_asset); the renderer (player_render) and the player_node executable follow below.

# --- player_model: the FaceMesh type, normals and the project's own default head (std only) ---
add_library(player_model STATIC
  src/face_mesh.cpp
  src/head_model.cpp
)
add_library(player::model ALIAS player_model)
target_include_directories(player_model PUBLIC include PRIVATE src)
target_link_libraries(player_model PUBLIC fap::core PRIVATE fap_warnings PUBLIC fap_sanitize)

# --- player_deform: FAP -> vertex positions (Eigen); knows nothing of GL, DDS or tinygltf ---
add_library(player_deform STATIC
  src/deformer.cpp
  src/expression_tables.cpp
)
add_library(player::deform ALIAS player_deform)
target_include_directories(player_deform PUBLIC include PRIVATE src)
target_link_libraries(player_deform PUBLIC player_model PRIVATE Eigen3::Eigen fap_warnings
                      PUBLIC fap_sanitize)

# --- player_asset: FaceMesh <-> glTF 2.0 (.glb/.gltf) with the MPEG-4 feature point map ---
add_library(player_asset STATIC
  src/gltf_io.cpp
)
add_library(player::asset ALIAS player_asset)
target_include_directories(player_asset PUBLIC include PRIVATE src)
target_link_libraries(player_asset PUBLIC player_model
                      PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json fap_warnings
                      PUBLIC fap_sanitize)

# --- player_render and the player_node executable (render engineer's section) ---
# player_render (OSMesa; takes spans of positions/normals/indices) and the player_node executable
# go here. They link player::deform and player::asset; nothing above depends on them.

# player_render: OSMesa offscreen renderer (the only GL code) and the clone-texture warp.
# OSMesa comes first and libGL / OpenGL::GL is never linked (GLVND would swallow every gl* call).
add_library(player_render STATIC src/offscreen_renderer.cpp src/clone_texture.cpp)
add_library(player::render ALIAS player_render)
target_include_directories(player_render PUBLIC include PRIVATE src)
target_link_libraries(player_render
                      PUBLIC PkgConfig::OSMesa player::model opencv_core
                      PRIVATE opencv_imgproc Eigen3::Eigen fap_warnings PUBLIC fap_sanitize)

# player_app: player_node's options and offline loop (CLI11, video/PNG output); main stays thin.
add_library(player_app STATIC src/player_options.cpp src/player_app.cpp src/frame_sink.cpp)
add_library(player::app ALIAS player_app)
target_include_directories(player_app PUBLIC include PRIVATE src)
target_link_libraries(player_app PUBLIC player::render player::deform player::asset fap::node
                      PRIVATE fap::transport CLI11::CLI11 nlohmann_json::nlohmann_json
                      opencv_imgcodecs opencv_videoio fap_warnings PUBLIC fap_sanitize)

add_executable(player_node main.cpp)
target_link_libraries(player_node PRIVATE player::app fap_warnings fap_sanitize)
