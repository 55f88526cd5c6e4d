# SPDX-License-Identifier: MIT
# fap_avatar: FAPs <-> the avatar apps' vocabularies (ARKit's 52 blendshapes, VRM 0.x and 1.0
# expression presets) and the head and eye poses in Unity's frame, as VMC carries them. Pure data
# and arithmetic on fap::core (std only): no network, no OSC; fap_bridge puts it on the wire.
add_library(fap_avatar STATIC src/vmc_mapping.cpp src/unity_pose.cpp)
add_library(fap::avatar ALIAS fap_avatar)
target_include_directories(fap_avatar PUBLIC include PRIVATE src)
target_link_libraries(fap_avatar PUBLIC fap::core PRIVATE fap_warnings PUBLIC fap_sanitize)
