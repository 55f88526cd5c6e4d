# SPDX-License-Identifier: MIT
# player_node: MPEG-4 face model (player_model), FAP deformation (player_deform), glTF assets
# (player_asset); the renderer interface, its backends, the clone texture and player_node follow.

# --- player_model: the FaceMesh type, normals, the default head and its look (std only) ---
add_library(player_model STATIC
  src/face_mesh.cpp
  src/head_model.cpp
  src/look.cpp
)
add_library(player::model ALIAS player_model)
target_include_directories(player_model PUBLIC include PRIVATE src)
target_link_libraries(player_model PUBLIC fap::core PRIVATE fap_warnings PUBLIC fap_sanitize)

# --- player_deform: FAP -> vertex positions (Eigen) and the render LOD (meshoptimizer); knows
# nothing of GL, DDS or tinygltf ---
add_library(player_deform STATIC
  src/deformer.cpp
  src/deform_support.cpp
  src/deform_regions.cpp
  src/deform_jaw.cpp
  src/deform_lids.cpp
  src/deform_eyes.cpp
  src/deform_head.cpp
  src/deform_tongue.cpp
  src/deform_morphs.cpp
  src/expression_tables.cpp
  src/render_lod.cpp
)
add_library(player::deform ALIAS player_deform)
target_include_directories(player_deform PUBLIC include PRIVATE src)
target_link_libraries(player_deform PUBLIC player_model
                      PRIVATE Eigen3::Eigen meshoptimizer::meshoptimizer fap_warnings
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

# --- the clone texture, the renderer and the player_node executable (render engineer's section) ---
# Only player_render touches GL; player_app draws through player::render_api and player_node hands
# it the OSMesa backend. Nothing above depends on them.

# player_render_api: the Renderer interface the player's loop draws through, and NullRenderer (a
# backend that draws nothing), so the loop runs and is tested without OSMesa.
add_library(player_render_api STATIC src/renderer.cpp src/null_renderer.cpp)
add_library(player::render_api ALIAS player_render_api)
target_include_directories(player_render_api PUBLIC include PRIVATE src)
target_link_libraries(player_render_api PUBLIC player::model opencv_core PRIVATE fap_warnings
                      PUBLIC fap_sanitize)

# player_clone: the head fitted to a photo and the photo projected onto it; no GL. cv::Mat is in
# its API.
add_library(player_clone STATIC src/clone_fit.cpp src/clone_texture.cpp)
add_library(player::clone ALIAS player_clone)
target_include_directories(player_clone PUBLIC include PRIVATE src)
target_link_libraries(player_clone PUBLIC player::model fap::core opencv_core
                      PRIVATE opencv_imgproc Eigen3::Eigen fap_warnings PUBLIC fap_sanitize)

# player_render: the OSMesa backend of the Renderer interface (the only GL code).
# OSMesa comes first and libGL / OpenGL::GL is never linked (GLVND would swallow every gl* call).
add_library(player_render STATIC src/offscreen_renderer.cpp)
add_library(player::render ALIAS player_render)
target_include_directories(player_render PUBLIC include PRIVATE src)
target_link_libraries(player_render PUBLIC PkgConfig::OSMesa player::render_api
                      PRIVATE opencv_imgproc Eigen3::Eigen fap_warnings PUBLIC fap_sanitize)

# player_app: player_node's options and its offline/live loop (CLI11, video/PNG output), drawing
# through player::render_api (no GL here); main stays thin and hands it the OSMesa backend.
add_library(player_app STATIC src/player_options.cpp src/player_app.cpp src/run_live.cpp
  src/live_receiver.cpp src/frame_sink.cpp)
add_library(player::app ALIAS player_app)
target_include_directories(player_app PUBLIC include PRIVATE src)
target_link_libraries(player_app PUBLIC player::render_api player::deform player::asset fap::node
                      PRIVATE player::clone fap::transport fap::media CLI11::CLI11
                      nlohmann_json::nlohmann_json
                      opencv_imgcodecs opencv_videoio fap_warnings PUBLIC fap_sanitize)

add_executable(player_node main.cpp)
target_link_libraries(player_node PRIVATE player::app player::render fap_warnings fap_sanitize)
