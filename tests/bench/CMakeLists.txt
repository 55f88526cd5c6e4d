# SPDX-License-Identifier: MIT
# Google Benchmark programs (built when FAP_BUILD_BENCH=ON, never run by ctest). One block per area.
