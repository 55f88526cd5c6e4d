# SPDX-License-Identifier: MIT
# player_model: the FaceMesh type, normals, the default head and its look (std, and Eigen inside).
add_library(player_model STATIC src/face_mesh.cpp src/head_model.cpp src/look.cpp)
add_library(player::model ALIAS player_model)
target_include_directories(player_model PUBLIC include PRIVATE src)
target_link_libraries(player_model PUBLIC fap::core PRIVATE Eigen3::Eigen fap_warnings PUBLIC fap_sanitize)
