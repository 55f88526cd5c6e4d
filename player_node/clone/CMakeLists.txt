# SPDX-License-Identifier: MIT
# player_clone: the head fitted to a frontal photo and the photo projected onto it; no GL.
# cv::Mat is in its API.
add_library(player_clone STATIC src/clone_fit.cpp src/clone_texture.cpp)
add_library(player::clone ALIAS player_clone)
target_include_directories(player_clone PUBLIC include PRIVATE src)
target_link_libraries(player_clone PUBLIC player::model fap::core opencv_core
                      PRIVATE opencv_imgproc Eigen3::Eigen fap_warnings PUBLIC fap_sanitize)
