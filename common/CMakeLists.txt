# SPDX-License-Identifier: MIT
# fap_core: the pure MPEG-4 FAP model (std only): table, feature points, FAPU, frames, .fap files, coding.
add_library(fap_core STATIC
  src/error.cpp
  src/atomic_output.cpp
  src/fap_table.cpp
  src/feature_points.cpp
  src/fapu.cpp
  src/fap_frame.cpp
  src/fap_file.cpp
  src/arithmetic_coder.cpp
  src/fap_codec.cpp
)
add_library(fap::core ALIAS fap_core)
target_include_directories(fap_core PUBLIC include PRIVATE src)
target_link_libraries(fap_core PRIVATE fap_warnings PUBLIC fap_sanitize)

add_subdirectory(transport)
add_subdirectory(tools)
