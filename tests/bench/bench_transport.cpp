// SPDX-License-Identifier: MIT
// fap_transport between two processes on loopback: ping-pong latency (p50/p99) and throughput.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <span>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "dds_domain.hpp"
#include "fap/transport/transport.hpp"

namespace {

using namespace std::chrono_literals;
namespace ft = fap::transport;
using Clock = std::chrono::steady_clock;

constexpr int kWarmup = 200;
// Coded FAP packets of fap::FapEncoder are mostly 10..40 bytes for predicted frames; a fixed
// 20-byte payload stands for one (the transport never looks inside).
constexpr std::size_t kCodedPayloadBytes = 20;

std::string face(const char* role) { return std::string(role) + "-" + std::to_string(getpid()); }

fap::FapFrame typical_frame(std::uint32_t n) {
    fap::FapFrame f;
    f.frame_number = n;
    f.timestamp_ns = static_cast<std::int64_t>(n) * 40'000'000;
    for (int fap = 3; fap <= fap::kNumFaps; ++fap) {
        f.set(fap,
              static_cast<std::int32_t>((n * 31U + static_cast<unsigned>(fap) * 17U) % 400U) - 200);
    }
    return f;
}

void report_rtt(benchmark::State& state, std::vector<double>& rtt_us) {
    if (rtt_us.empty()) {
        return;
    }
    std::sort(rtt_us.begin(), rtt_us.end());
    const auto at = [&](double q) {
        return rtt_us[static_cast<std::size_t>(q * static_cast<double>(rtt_us.size() - 1))];
    };
    state.counters["rtt_p50_us"] = at(0.50);
    state.counters["rtt_p90_us"] = at(0.90);
    state.counters["rtt_p99_us"] = at(0.99);
    state.counters["rtt_min_us"] = rtt_us.front();
}

ft::testing::ChildProcess spawn_peer(const std::string& mode, const std::string& in,
                                     const std::string& out) {
    return ft::testing::ChildProcess(
            BENCH_TRANSPORT_PEER,
            {"--mode", mode, "--domain", std::to_string(fap::testing::test_domain()), "--in", in,
             "--out", out});
}

// The ping writers wait for 2 readers: the peer's and our own pong reader (same topic).

// Waits for one sample on `reader`; false after 1 s (a lost round trip would hang otherwise).
template <class Reader>
bool await_one(Reader& reader) {
    const auto deadline = Clock::now() + 1s;
    while (Clock::now() < deadline) {
        if (reader.wait_for(100ms) && !reader.take(1).empty()) {
            return true;
        }
    }
    return false;
}

// Round trips of `next()` through an echoing peer; RTT percentiles as counters.
template <class Writer, class Reader, class Next>
void pingpong(benchmark::State& state, const char* mode, const char* tag, Next next) {
    const std::string ping = face(tag) + "-ping";
    const std::string pong = face(tag) + "-pong";
    ft::Participant participant(fap::testing::test_domain());
    Writer writer(participant, ping);
    Reader reader(participant, {ft::Delivery::Reliable, pong});
    auto peer = spawn_peer(mode, ping, pong);
    if (peer.read_line(10s) != "ready" || !writer.wait_for_readers(2, 10s)) {
        state.SkipWithError("pong peer did not come up");
        return;
    }
    for (int i = 0; i < kWarmup; ++i) {
        (void)writer.publish(next());
        if (!await_one(reader)) {
            state.SkipWithError("warm-up round trip lost");
            return;
        }
    }
    std::vector<double> rtt_us;
    rtt_us.reserve(static_cast<std::size_t>(state.max_iterations));
    for (auto _ : state) {
        const auto message = next();
        const auto t0 = Clock::now();
        if (!writer.publish(message) || !await_one(reader)) {
            state.SkipWithError("round trip lost");
            break;
        }
        rtt_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
    report_rtt(state, rtt_us);
}

void BM_FapStream_pingpong(benchmark::State& state) {
    std::uint32_t n = 0;
    pingpong<ft::FapWriter, ft::FapReader>(state, "echo", "raw",
                                           [&] { return typical_frame(n++); });
}
BENCHMARK(BM_FapStream_pingpong)->Iterations(10000)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_CodedStream_pingpong(benchmark::State& state) {
    std::vector<std::uint8_t> payload(kCodedPayloadBytes);
    for (std::size_t i = 0; i < payload.size(); ++i) {
        payload[i] = static_cast<std::uint8_t>(i * 37U);
    }
    pingpong<ft::CodedWriter, ft::CodedReader>(
            state, "coded-echo", "coded", [&] { return std::span<const std::uint8_t>(payload); });
    state.counters["payload_bytes"] = static_cast<double>(kCodedPayloadBytes);
}
BENCHMARK(BM_CodedStream_pingpong)->Iterations(10000)->UseRealTime()->Unit(benchmark::kMicrosecond);

// One iteration = a burst of `batch` reliable frames; the peer acks the last one.
void BM_FapStream_throughput(benchmark::State& state) {
    constexpr std::uint32_t kBatch = 1000;
    const std::string ping = face("blast");
    const std::string pong = face("ack");
    ft::Participant participant(fap::testing::test_domain());
    ft::FapWriter writer(participant, ping);
    ft::FapReader reader(participant, {ft::Delivery::Reliable, pong});
    auto peer = spawn_peer("sink", ping, pong);
    if (peer.read_line(10s) != "ready" || !writer.wait_for_readers(2, 10s)) {
        state.SkipWithError("sink peer did not come up");
        return;
    }
    std::uint32_t n = 0;
    std::int64_t blocked = 0;
    for (auto _ : state) {
        for (std::uint32_t i = 0; i < kBatch; ++i) {
            const fap::FapFrame frame = typical_frame(n++);
            // Reliable flow control: a full writer history blocks up to kMaxBlockingTime; retry.
            while (!writer.publish(frame)) {
                ++blocked;
            }
        }
        if (!await_one(reader)) {
            state.SkipWithError("batch ack lost");
            return;
        }
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kBatch);
    state.counters["blocked_writes"] = static_cast<double>(blocked);
}
BENCHMARK(BM_FapStream_throughput)->Iterations(100)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
