# SPDX-License-Identifier: MIT
# fap_program: what every program shares around its work: the main wrapper (exceptions to one
# message line and an exit code), levelled logging, stop signals, and the CLI11 flags both nodes take (--log-level, --domain, --dds-config, --secure) with their checks.
# Apart from fap_core so the pure core never sees CLI11.
add_library(fap_program STATIC
  src/log.cpp
  src/stop_signals.cpp
  src/shared_flags.cpp
  src/run_main.cpp
)
add_library(fap::program ALIAS fap_program)
target_include_directories(fap_program PUBLIC include PRIVATE src)
target_link_libraries(fap_program PUBLIC fap::core CLI11::CLI11 fap_sanitize PRIVATE fap_warnings)
