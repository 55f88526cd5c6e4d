# SPDX-License-Identifier: MIT
# What the programs share, one folder per library: core (the pure MPEG-4 FAP model, std only),
# avatar (FAPs <-> ARKit / VRM names and Unity poses, std only), transport (Cyclone DDS), program
# (logging, signals, shared flags, main), media (OpenCV videoio), the tools built on them, and
# bridge (fap_bridge: FAPs <-> VMC over OSC; fap_arkit_head).
add_subdirectory(core)
add_subdirectory(avatar)
add_subdirectory(transport)
add_subdirectory(program)
add_subdirectory(media)
add_subdirectory(tools)
add_subdirectory(bridge)
