# SPDX-License-Identifier: MIT
# player_node's libraries, one unit-test executable each, and the built player_node (integration).
set(player_test_dir ${CMAKE_CURRENT_SOURCE_DIR})  # face_fixture.hpp, render_test_util.hpp

function(player_gtest name)
  fap_add_gtest(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${player_test_dir})
endfunction()

player_gtest(test_player_model LABEL unit SOURCES model/test_player_model.cpp LIBS player::deform)
player_gtest(test_player_deform LABEL unit SOURCES deform/test_player_deform.cpp
  LIBS player::deform fap::core)
player_gtest(test_player_asset LABEL unit SOURCES asset/test_player_asset.cpp
  LIBS player::asset player::deform)
player_gtest(test_player_render LABEL unit SOURCES render/test_player_render.cpp
  LIBS player::render_osmesa)
# The pixels: the OSMesa renderer and the default head as it is drawn.
player_gtest(test_player_render_osmesa LABEL unit
  SOURCES render_osmesa/test_offscreen_renderer.cpp render_osmesa/test_default_head_pixels.cpp
  LIBS player::render_osmesa player::deform player::lod opencv_imgcodecs)
player_gtest(test_player_lod LABEL unit SOURCES lod/test_player_lod.cpp
  LIBS player::lod player::render_osmesa player::clone opencv_imgcodecs)
player_gtest(test_player_clone LABEL unit SOURCES clone/test_player_clone.cpp
  LIBS player::clone player::render_osmesa player::deform opencv_imgcodecs)
# run_player's offline loop through NullRenderer (no OSMesa linked).
player_gtest(test_player_app LABEL unit SOURCES app/test_player_app.cpp
  LIBS player::app opencv_imgcodecs opencv_videoio)

# The built player_node run as a user runs it.
find_package(ZLIB REQUIRED)  # the test writes a huge one-bit PNG itself
player_gtest(test_player_node LABEL integration SOURCES test_player_node.cpp
  LIBS player::app player::render_osmesa player::deform nlohmann_json::nlohmann_json
       opencv_imgcodecs opencv_videoio ZLIB::ZLIB
  DEFINES FAP_PLAYER_NODE="$<TARGET_FILE:player_node>" DEPENDS player_node)
# player_node --live, and the live loop with NullRenderer, against FapWriters on loopback.
player_gtest(test_player_live LABEL integration SOURCES test_player_live.cpp
  LIBS player::app fap::transport nlohmann_json::nlohmann_json opencv_imgcodecs
  DEFINES FAP_PLAYER_NODE="$<TARGET_FILE:player_node>"
          FAP_TRANSPORT_PEER="$<TARGET_FILE:fap_transport_peer>"
  DEPENDS player_node fap_transport_peer)
# player_serve in this process: the MJPEG parts, the viewer bound, a stalled viewer, a port in use.
player_gtest(test_player_serve LABEL unit SOURCES serve/test_player_serve.cpp
  LIBS player::serve nlohmann_json::nlohmann_json opencv_imgcodecs)
