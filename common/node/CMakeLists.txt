# SPDX-License-Identifier: MIT
# fap_node: what every program shares around its work: the main wrapper (exceptions to one
# message line and an exit code), levelled logging, stop signals, and the CLI11 flags
# (--log-level, --domain, --dds-config) with their checks. Apart from
# fap_core so the pure core never sees CLI11.
add_library(fap_node STATIC
  src/log.cpp
  src/stop_signals.cpp
  src/node_options.cpp
  src/run_main.cpp
)
add_library(fap::node ALIAS fap_node)
target_include_directories(fap_node PUBLIC include PRIVATE src)
target_link_libraries(fap_node PUBLIC fap::core CLI11::CLI11 fap_sanitize PRIVATE fap_warnings)
