# SPDX-License-Identifier: MIT
# player_serve: the live player's pictures over HTTP (cpp-httplib, Debian's libcpp-httplib-dev):
# the page, the MJPEG stream and /stats.json; JPEG through OpenCV's imgcodecs (libjpeg-turbo).
# An adapter: only player_app links it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Threads REQUIRED)
add_library(player_serve STATIC src/live_server.cpp)
add_library(player::serve ALIAS player_serve)
target_include_directories(player_serve PUBLIC include PRIVATE src)
target_link_libraries(player_serve PUBLIC fap::core opencv_core
                      PRIVATE PkgConfig::CPP_HTTPLIB opencv_imgcodecs nlohmann_json::nlohmann_json
                      Threads::Threads fap_warnings PUBLIC fap_sanitize)
