# SPDX-License-Identifier: MIT
# fap_media: what both nodes share around OpenCV videoio (writing and checking a video, quieting
# the libraries' own log lines), apart from fap_core (std only) and fap_program (no OpenCV).
add_library(fap_media STATIC src/video_check.cpp src/video_file_writer.cpp)
add_library(fap::media ALIAS fap_media)
target_include_directories(fap_media PUBLIC include PRIVATE src)
target_link_libraries(fap_media PUBLIC fap::core fap_sanitize opencv_core opencv_videoio
                      PRIVATE fap_warnings)
