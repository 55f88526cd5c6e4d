# SPDX-License-Identifier: MIT
# player_deform: FAP frames -> vertex positions and normals (Eigen); knows nothing of GL, DDS or
# tinygltf. One source file per mechanism (regions, jaw, lids, eyes, head, tongue, morphs).
add_library(player_deform STATIC
  src/deformer.cpp
  src/neutral_face.cpp
  src/deform_regions.cpp
  src/deform_jaw.cpp
  src/deform_lids.cpp
  src/deform_eyes.cpp
  src/deform_head.cpp
  src/deform_tongue.cpp
  src/deform_morphs.cpp
  src/expression_tables.cpp
)
add_library(player::deform ALIAS player_deform)
target_include_directories(player_deform PUBLIC include PRIVATE src)
target_link_libraries(player_deform PUBLIC player::model PRIVATE Eigen3::Eigen fap_warnings
                      PUBLIC fap_sanitize)
