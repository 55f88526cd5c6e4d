# SPDX-License-Identifier: MIT
# player_app: player_node's options and its offline and live loops (CLI11, DDS, video/PNG/y4m
# output; --serve through player_serve), drawing through player::render (no GL here); main hands
# it the OSMesa backend.
add_library(player_app STATIC src/player_options.cpp src/player_app.cpp src/run_live.cpp
  src/live_receiver.cpp src/frame_sink.cpp)
add_library(player::app ALIAS player_app)
target_include_directories(player_app PUBLIC include PRIVATE src)
target_link_libraries(player_app PUBLIC player::render player::deform fap::program
                      PRIVATE player::lod player::asset player::clone player::serve fap::transport
                      fap::media CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgcodecs
                      opencv_imgproc opencv_videoio fap_warnings PUBLIC fap_sanitize)
