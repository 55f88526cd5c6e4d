# SPDX-License-Identifier: MIT
# bridge_app: fap_bridge's options and its two directions, on fap_avatar's table: DDS in and out
# (fap_transport), VMC over OSC in and out (liblo). Its API is what main calls (include/bridge).
add_library(bridge_app STATIC src/bridge_options.cpp src/run_bridge.cpp src/vmc_sender.cpp
  src/vmc_listener.cpp src/bridge_dds.cpp)
add_library(bridge::app ALIAS bridge_app)
target_include_directories(bridge_app PUBLIC include PRIVATE src)
target_link_libraries(bridge_app PUBLIC fap::program fap_sanitize
                      PRIVATE fap::avatar fap::core fap::transport PkgConfig::liblo CLI11::CLI11
                      fap_warnings)
