// SPDX-License-Identifier: MIT
// The cost of DDS Security: one-way latency per FAP frame and bytes on lo per frame, a tracker
// publishing at a fixed rate (25 fps) to one player, plain or --secure. Run by
// tests/bench/security_cost.sh (which isolates lo in a network namespace so the byte counts
// are ours alone); not a ctest.
//   bench_security sub --domain N --frames F [--secure DIR]
//   bench_security pub --domain N --frames F --fps R [--idle-s S] [--secure DIR]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fap/error.hpp"
#include "fap/transport/transport.hpp"

namespace {

using namespace std::chrono_literals;
namespace ft = fap::transport;
using Clock = std::chrono::steady_clock;  // CLOCK_MONOTONIC: one clock for both processes

struct Args {
    std::string role;
    std::uint32_t domain = 0;
    std::uint32_t frames = 250;
    double fps = 25;
    double idle_s = 5;
    std::string secure;
};

Args parse(int argc, char** argv) {
    if (argc < 2) {
        throw fap::UsageError("expected a role: pub | sub");
    }
    Args a;
    a.role = argv[1];
    for (int i = 2; i + 1 < argc; i += 2) {
        const std::string key = argv[i];
        const std::string value = argv[i + 1];
        if (key == "--domain") {
            a.domain = static_cast<std::uint32_t>(std::stoul(value));
        } else if (key == "--frames") {
            a.frames = static_cast<std::uint32_t>(std::stoul(value));
        } else if (key == "--fps") {
            a.fps = std::stod(value);
        } else if (key == "--idle-s") {
            a.idle_s = std::stod(value);
        } else if (key == "--secure") {
            a.secure = value;
        } else {
            throw fap::UsageError("unknown flag " + key);
        }
    }
    return a;
}

std::int64_t now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
            .count();
}

// Bytes and packets through lo so far (/proc/net/dev, the receive side: each loopback packet
// is counted once there, IP and UDP headers included).
std::pair<long long, long long> lo_counters() {
    std::ifstream in("/proc/net/dev");
    std::string line;
    while (std::getline(in, line)) {
        const auto colon = line.find(':');
        if (colon == std::string::npos) {
            continue;
        }
        std::string name = line.substr(0, colon);
        name.erase(0, name.find_first_not_of(' '));
        if (name == "lo") {
            std::istringstream s(line.substr(colon + 1));
            long long bytes = 0, packets = 0;
            s >> bytes >> packets;
            return {bytes, packets};
        }
    }
    return {-1, -1};
}

ft::Participant join(const Args& a) {
    return ft::Participant(a.domain, std::nullopt,
                           a.secure.empty() ? std::nullopt : std::optional(a.secure));
}

// A frame as the tracker sends it: 66 FAPs masked (3..68).
fap::FapFrame frame_for(std::uint32_t n) {
    fap::FapFrame f;
    f.frame_number = n;
    for (int fap = 3; fap <= 68; ++fap) {
        f.set(fap, static_cast<std::int32_t>((n * 7 + static_cast<std::uint32_t>(fap) * 13) % 600) -
                           300);
    }
    return f;
}

int sub(const Args& a) {
    ft::Participant participant = join(a);
    ft::FapReader reader(participant, {ft::Delivery::Reliable, "bench"});
    std::cout << "ready" << std::endl;
    std::vector<double> us;
    const auto deadline = Clock::now() + std::chrono::duration<double>(a.frames / a.fps + 60);
    while (us.size() < a.frames && Clock::now() < deadline) {
        if (!reader.wait_for(100ms)) {
            continue;
        }
        for (const auto& s : reader.take()) {
            us.push_back(static_cast<double>(now_ns() - s.frame.timestamp_ns) / 1000.0);
        }
    }
    std::sort(us.begin(), us.end());
    const auto pct = [&](double p) {
        return us.empty() ? 0.0
                          : us[static_cast<std::size_t>(p * static_cast<double>(us.size() - 1))];
    };
    std::printf("latency_us frames=%zu p50=%.1f p90=%.1f p99=%.1f min=%.1f max=%.1f\n", us.size(),
                pct(0.5), pct(0.9), pct(0.99), pct(0), pct(1));
    return us.size() == a.frames ? 0 : 1;
}

int pub(const Args& a) {
    ft::Participant participant = join(a);
    ft::FapWriter writer(participant, "bench", {ft::Delivery::Reliable, 1000ms});
    if (!writer.wait_for_readers(1, 30s)) {
        std::cerr << "bench_security: no reader within 30 s\n";
        return 1;
    }
    std::this_thread::sleep_for(1s);  // discovery and (secure) key exchange settle
    // Background: what the two participants send without frames (SPDP, heartbeats, liveliness).
    const auto idle0 = lo_counters();
    std::this_thread::sleep_for(std::chrono::duration<double>(a.idle_s));
    const auto idle1 = lo_counters();
    const auto period =
            std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / a.fps));
    const auto c0 = lo_counters();
    const auto t0 = Clock::now();
    auto next = t0;
    for (std::uint32_t n = 0; n < a.frames; ++n) {
        std::this_thread::sleep_until(next);
        next += period;
        fap::FapFrame f = frame_for(n);
        f.timestamp_ns = now_ns();
        if (!writer.publish(f)) {
            std::cerr << "bench_security: frame " << n << " blocked\n";
            return 1;
        }
    }
    std::this_thread::sleep_until(next);  // the last frame's acks
    const double stream_s = std::chrono::duration<double>(Clock::now() - t0).count();
    const auto c1 = lo_counters();
    const double idle_bps = static_cast<double>(idle1.first - idle0.first) / a.idle_s;
    const double idle_pps = static_cast<double>(idle1.second - idle0.second) / a.idle_s;
    const double bytes = static_cast<double>(c1.first - c0.first);
    const double packets = static_cast<double>(c1.second - c0.second);
    std::printf(
            "wire frames=%u stream_s=%.2f lo_bytes_per_frame=%.1f lo_packets_per_frame=%.2f "
            "background_bytes_per_s=%.1f net_bytes_per_frame=%.1f net_packets_per_frame=%.2f\n",
            a.frames, stream_s, bytes / a.frames, packets / a.frames, idle_bps,
            (bytes - idle_bps * stream_s) / a.frames, (packets - idle_pps * stream_s) / a.frames);
    std::this_thread::sleep_for(500ms);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const Args a = parse(argc, argv);
        if (a.role == "sub") {
            return sub(a);
        }
        if (a.role == "pub") {
            return pub(a);
        }
        throw fap::UsageError("unknown role '" + a.role + "', expected pub | sub");
    } catch (const fap::UsageError& e) {
        std::cerr << "bench_security: error: " << e.what() << '\n';
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "bench_security: error: " << e.what() << '\n';
        return 1;
    }
}
