// SPDX-License-Identifier: MIT
// FAP coder benchmarks: encode/decode frames per second and a rate table per real .fap file.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "fap/fap_codec.hpp"
#include "fap/fap_file.hpp"

namespace {

namespace fs = std::filesystem;

// The Xface animations (48 FAPs, 25 fps), or a synthetic one when the data is not there.
fap::FapAnimation load_xface() {
    fap::FapAnimation all;
    const fs::path dir = fs::path(FAP_SHARED_DATA) / "fap" / "xface-new";
    if (fs::is_directory(dir)) {
        for (const auto& e : fs::directory_iterator(dir)) {
            for (const auto& f : fap::read_fap_file(e.path()).frames) {
                all.frames.push_back(f);
            }
        }
    }
    if (all.frames.empty()) {
        for (int i = 0; i < 800; ++i) {
            fap::FapFrame f;
            f.frame_number = static_cast<std::uint32_t>(i);
            for (int fap = 3; fap <= 50; ++fap) {
                f.set(fap, static_cast<std::int32_t>(200 * std::sin(0.05 * i + fap)));
            }
            all.frames.push_back(f);
        }
    }
    for (std::size_t i = 0; i < all.frames.size(); ++i) {
        all.frames[i].frame_number = static_cast<std::uint32_t>(i);
        all.frames[i].timestamp_ns = static_cast<std::int64_t>(i) * 40'000'000;
    }
    return all;
}

const fap::FapAnimation& xface() {
    static const fap::FapAnimation anim = load_xface();
    return anim;
}

void BM_FapEncode(benchmark::State& state) {
    const auto& frames = xface().frames;
    const fap::CodecConfig config{static_cast<int>(state.range(0)), 25};
    std::size_t bytes = 0;
    for (auto _ : state) {
        fap::FapEncoder enc(config);
        for (const auto& f : frames) {
            auto packet = enc.encode(f);
            bytes += packet.size();
            benchmark::DoNotOptimize(packet.data());
        }
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(frames.size()));
    state.counters["bits_per_frame"] = 8.0 * static_cast<double>(bytes) /
                                       static_cast<double>(state.iterations() * frames.size());
}
BENCHMARK(BM_FapEncode)->Arg(1)->Arg(8)->Unit(benchmark::kMicrosecond);

void BM_FapDecode(benchmark::State& state) {
    const auto& frames = xface().frames;
    fap::FapEncoder enc({static_cast<int>(state.range(0)), 25});
    std::vector<std::vector<std::uint8_t>> packets;
    for (const auto& f : frames) {
        packets.push_back(enc.encode(f));
    }
    for (auto _ : state) {
        fap::FapDecoder dec;
        for (const auto& p : packets) {
            auto f = dec.decode(p);
            benchmark::DoNotOptimize(f.values.data());
        }
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(frames.size()));
}
BENCHMARK(BM_FapDecode)->Arg(1)->Arg(8)->Unit(benchmark::kMicrosecond);

// The rate table: one entry per real .fap file and quant, figures in the counters.
void BM_FapCodec_rate(benchmark::State& state, const fs::path& path, int quant) {
    const fap::FapAnimation anim = fap::read_fap_file(path);
    std::vector<std::uint8_t> stream;
    for (auto _ : state) {
        stream = fap::encode_animation(anim, {quant, 25});
        benchmark::DoNotOptimize(stream.data());
    }
    const fap::FapAnimation back = fap::decode_animation(stream);
    double sum = 0;
    double max = 0;
    double n = 0;
    for (std::size_t i = 0; i < anim.frames.size(); ++i) {
        for (int fap = 3; fap <= fap::kNumFaps; ++fap) {
            if (anim.frames[i].has(fap)) {
                const double e = std::abs(static_cast<double>(anim.frames[i].value(fap)) -
                                          back.frames[i].value(fap));
                sum += e;
                max = std::max(max, e);
                n += 1;
            }
        }
    }
    const auto frames = static_cast<double>(std::max<std::size_t>(1, anim.frames.size()));
    // As fap_tool bitrate: the rate is the packets; the file adds its one-off header.
    const double file_bpf = 8.0 * static_cast<double>(stream.size()) / frames;
    const double bpf =
            8.0 * static_cast<double>(stream.size() - fap::read_stream_info(stream).header_bytes) /
            frames;
    state.counters["bits_per_frame"] = bpf;
    state.counters["file_bits_per_frame"] = file_bpf;
    state.counters["kbit_per_s"] = bpf * anim.fps / 1000.0;
    state.counters["mean_abs_err"] = n > 0 ? sum / n : 0.0;
    state.counters["max_abs_err"] = max;
}

const bool kRateTable = [] {
    const fs::path root = fs::path(FAP_SHARED_DATA) / "fap";
    if (!fs::is_directory(root)) {
        return false;
    }
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
        if (e.is_regular_file() && e.path().extension() == ".fap") {
            files.push_back(e.path());
        }
    }
    std::sort(files.begin(), files.end());
    for (const auto& path : files) {
        for (const int quant : {1, 2, 4, 8, 16}) {
            const std::string name = "BM_FapCodec_rate/" + path.parent_path().filename().string() +
                                     "/" + path.filename().string() + "/q" + std::to_string(quant);
            benchmark::RegisterBenchmark(name.c_str(), BM_FapCodec_rate, path, quant)
                    ->Iterations(1);
        }
    }
    return true;
}();

}  // namespace

BENCHMARK_MAIN();
