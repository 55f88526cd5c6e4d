// SPDX-License-Identifier: MIT
// Deterministic FAP frames and face descriptions that the test and its peer processes both build.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "fap/fap_frame.hpp"
#include "fap/transport/face_description.hpp"

namespace fap::transport::testing {

/// Frame `n`: every third frame has all 68 FAPs masked, the others a varying subset; values span
/// the int32 range (frame 7 carries INT32_MIN/INT32_MAX, head angles reach +-60000 AU), and the
/// FAP 1/2 fields change with n.
inline FapFrame pattern_frame(std::uint32_t n) {
    FapFrame f;
    f.frame_number = n;
    f.timestamp_ns = 1'000'000'000'000LL + static_cast<std::int64_t>(n) * 40'000'000LL + 123;
    for (int fap = 3; fap <= kNumFaps; ++fap) {
        const bool on = n % 3 == 0 || (static_cast<std::uint32_t>(fap) * 7U + n) % 5U != 0U;
        if (!on) {
            continue;
        }
        const auto mix =
                static_cast<std::int64_t>(n) * 1009 + static_cast<std::int64_t>(fap) * 7919;
        std::int32_t v = static_cast<std::int32_t>(mix % 2001) - 1000;
        if (fap >= 48 && fap <= 50) {
            v = static_cast<std::int32_t>(mix % 120001) - 60000;  // head pitch/yaw/roll in AU
        }
        if (n == 7) {
            v = fap % 2 == 0 ? std::numeric_limits<std::int32_t>::min()
                             : std::numeric_limits<std::int32_t>::max();
        }
        f.set(fap, v);
    }
    if (n % 2 == 0 || n % 3 == 0) {
        f.set_viseme({static_cast<std::uint8_t>(n % 15), static_cast<std::uint8_t>((n + 4) % 15),
                      static_cast<std::uint8_t>(n % 64), n % 4 == 0});
    }
    if (n % 2 == 1 || n % 3 == 0) {
        f.set_expression({static_cast<std::uint8_t>(n % 7), static_cast<std::uint8_t>(n % 64),
                          static_cast<std::uint8_t>((n + 2) % 7),
                          static_cast<std::uint8_t>((n * 5) % 64), n % 5 == 0, n % 6 == 0});
    }
    return f;
}

/// A plausible description of `face_id` with a handful of neutral points.
inline FaceDescription pattern_description(const std::string& face_id) {
    FaceDescription d;
    d.face_id = face_id;
    d.display_name = "Test face \xc3\xa9 " + face_id;
    d.fapu = Fapu::from_distances(16.0, 69.0, 51.0, 30.0, 50.0);
    d.fps = 25.0;
    d.neutral.set(fp("3.5"), {-34.5, 40.0, 10.25});
    d.neutral.set(fp("3.6"), {34.5, 40.0, 10.25});
    d.neutral.set(fp("9.15"), {0.0, -11.0, 30.0});
    d.neutral.set(fp("2.2"), {0.0, -41.0, 22.5});
    d.neutral.set(fp("11.6"), {1e-3, -2e6, 0.0});
    return d;
}

}  // namespace fap::transport::testing
