# SPDX-License-Identifier: MIT
# fap_core: the pure MPEG-4 FAP model (std only; nlohmann_json privately for the texture-points
# JSON): table, feature points, FAPU, frames, .fap files, coding, loss recovery, and the file
# formats and output rules every program shares.
add_library(fap_core STATIC
  src/error.cpp
  src/run_files.cpp
  src/printable.cpp
  src/stderr_capture.cpp
  src/atomic_output.cpp
  src/read_file.cpp
  src/fap_table.cpp
  src/feature_points.cpp
  src/fapu.cpp
  src/fap_frame.cpp
  src/fap_file.cpp
  src/arithmetic_coder.cpp
  src/fap_codec.cpp
  src/loss_recovery.cpp
  src/latency.cpp
  src/texture_points.cpp
)
add_library(fap::core ALIAS fap_core)
target_include_directories(fap_core PUBLIC include PRIVATE src)
target_link_libraries(fap_core PRIVATE nlohmann_json::nlohmann_json fap_warnings PUBLIC fap_sanitize)
