// SPDX-License-Identifier: MIT
// Tests of the FAP coder: round trips on every real file, error bounds, corrupt input, framing.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fap/arithmetic_coder.hpp"
#include "fap/error.hpp"
#include "fap/fap_codec.hpp"
#include "fap/fap_file.hpp"

namespace fap {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

// Fixed-seed 32-bit generator (mt19937 yields unsigned long here).
class Rng {
public:
    explicit Rng(std::uint32_t seed) : gen_(seed) {}
    std::uint32_t operator()() { return static_cast<std::uint32_t>(gen_()); }

private:
    std::mt19937 gen_;
};

std::vector<fs::path> real_fap_files() {
    std::vector<fs::path> files;
    const fs::path root = fs::path(FAP_SHARED_DATA) / "fap";
    if (!fs::is_directory(root)) {
        return files;
    }
    for (const auto& e : fs::recursive_directory_iterator(root)) {
        if (e.is_regular_file() && e.path().extension() == ".fap") {
            files.push_back(e.path());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

// Checks `b` against the original `a`: same mask, FAP 1/2, frame number and time; values
// within step/2 (exact at fap_quant 0).
void expect_close(const FapFrame& a, const FapFrame& b, int fap_quant, const std::string& where) {
    ASSERT_EQ(a.mask, b.mask) << where;
    EXPECT_EQ(a.frame_number, b.frame_number) << where;
    EXPECT_EQ(a.timestamp_ns, b.timestamp_ns) << where;
    if (a.mask[0]) {
        EXPECT_EQ(a.viseme, b.viseme) << where;
    }
    if (a.mask[1]) {
        EXPECT_EQ(a.expression, b.expression) << where;
    }
    for (int fap = 3; fap <= kNumFaps; ++fap) {
        if (!a.has(fap)) {
            EXPECT_EQ(b.value(fap), 0) << where;
            continue;
        }
        const std::int64_t err = std::int64_t{a.value(fap)} - b.value(fap);
        const int step = fap_step(fap, fap_quant);
        EXPECT_LE(2 * std::abs(err), step) << where << " FAP " << fap << " in " << a.value(fap)
                                           << " out " << b.value(fap) << " step " << step;
        if (fap_quant == 0) {
            EXPECT_EQ(err, 0) << where << " FAP " << fap;
        }
        EXPECT_EQ(b.value(fap) % step, 0) << where << " FAP " << fap;
    }
}

// A synthetic animation that exercises every feature: masks changing every few frames,
// FAP 1/2, smooth and jumpy motion, values far beyond the table ranges, odd frame numbers and
// timestamps.
FapAnimation synthetic(std::uint32_t seed, int frames) {
    Rng rng(seed);
    FapAnimation anim;
    anim.name = "synthetic " + std::to_string(seed);
    anim.fps = 30;
    std::bitset<kNumFaps> mask;
    for (int k = 0; k < kNumFaps; ++k) {
        mask[static_cast<std::size_t>(k)] = (rng() % 2) != 0;
    }
    std::array<std::int32_t, kNumFaps> value{};
    std::uint32_t frame_number = rng();
    std::int64_t t = static_cast<std::int64_t>(rng()) * 1000;
    for (int i = 0; i < frames; ++i) {
        FapFrame f;
        frame_number += (rng() % 8 == 0) ? 1 + rng() % 5 : 1;  // drops, and it wraps
        f.frame_number = frame_number;
        t += 33'333'333 + ((rng() % 4 == 0) ? static_cast<std::int64_t>(rng() % 1000) : 0);
        f.timestamp_ns = t;
        if (rng() % 5 == 0) {  // flip a few mask bits
            for (int n = 0; n < 3; ++n) {
                mask.flip(rng() % kNumFaps);
            }
        }
        f.mask = mask;
        for (int k = 2; k < kNumFaps; ++k) {
            const auto r = rng() % 16;
            if (r == 0) {
                value[static_cast<std::size_t>(k)] =
                        static_cast<std::int32_t>(static_cast<int>(rng() % 2'000'001) - 1'000'000);
            } else if (r < 8) {
                value[static_cast<std::size_t>(k)] += static_cast<std::int32_t>(rng() % 21) - 10;
            }
            if (mask[static_cast<std::size_t>(k)]) {
                f.values[static_cast<std::size_t>(k)] = value[static_cast<std::size_t>(k)];
            }
        }
        if (mask[0]) {
            f.viseme = {static_cast<std::uint8_t>(rng() % 15),
                        static_cast<std::uint8_t>(rng() % 15),
                        static_cast<std::uint8_t>(rng() % 64), rng() % 2 == 0};
        }
        if (mask[1]) {
            f.expression = {static_cast<std::uint8_t>(rng() % 7),
                            static_cast<std::uint8_t>(rng() % 64),
                            static_cast<std::uint8_t>(rng() % 7),
                            static_cast<std::uint8_t>(rng() % 64),
                            rng() % 2 == 0,
                            rng() % 3 == 0};
        }
        anim.frames.push_back(f);
    }
    return anim;
}

std::vector<Bytes> encode_packets(FapEncoder& enc, const FapAnimation& anim) {
    std::vector<Bytes> packets;
    for (const FapFrame& f : anim.frames) {
        packets.push_back(enc.encode(f));
    }
    return packets;
}

// What a decoder that saw every packet from the first one decodes.
std::vector<FapFrame> decode_all(const std::vector<Bytes>& packets) {
    FapDecoder full;
    std::vector<FapFrame> frames;
    for (const Bytes& p : packets) {
        frames.push_back(full.decode(p));
    }
    return frames;
}

void round_trip_packets(const FapAnimation& anim, CodecConfig config, const std::string& name) {
    FapEncoder enc(config);
    FapDecoder dec;
    for (std::size_t i = 0; i < anim.frames.size(); ++i) {
        const Bytes packet = enc.encode(anim.frames[i]);
        const FapFrame out = dec.decode(packet);
        const std::string where = name + " frame " + std::to_string(i);
        expect_close(anim.frames[i], out, config.fap_quant, where);
        ASSERT_EQ(out, enc.last_reconstruction()) << where;
        const bool should_be_intra =
                i == 0 ||
                (config.intra_period > 0 && i % static_cast<std::size_t>(config.intra_period) == 0);
        EXPECT_EQ(FapDecoder::is_intra_packet(packet), should_be_intra) << where;
    }
}

TEST(FapCodec, round_trips_every_real_file_within_half_a_step) {
    const auto files = real_fap_files();
    if (files.empty()) {
        GTEST_SKIP() << "no real .fap files under " << FAP_SHARED_DATA;
    }
    for (const auto& path : files) {
        const FapAnimation anim = read_fap_file(path);
        for (const int quant : {0, 1, 2, 4, 8, 16, 31}) {
            const CodecConfig config{quant, 25};
            const Bytes stream = encode_animation(anim, config);
            const FapAnimation back = decode_animation(stream, path.string());
            ASSERT_EQ(back.frames.size(), anim.frames.size()) << path;
            EXPECT_EQ(back.name, anim.name);
            EXPECT_EQ(back.version, anim.version);
            EXPECT_EQ(back.fps, anim.fps);
            for (std::size_t i = 0; i < anim.frames.size(); ++i) {
                expect_close(anim.frames[i], back.frames[i], quant,
                             path.filename().string() + " q" + std::to_string(quant) + " frame " +
                                     std::to_string(i));
            }
            if (quant == 0) {
                EXPECT_EQ(back.frames, anim.frames) << path;
            }
        }
        round_trip_packets(anim, {1, 10}, path.filename().string());
    }
}

TEST(FapCodec, xface_files_take_under_a_tenth_of_raw_16_bit_values) {
    const fs::path dir = fs::path(FAP_SHARED_DATA) / "fap" / "xface-new";
    if (!fs::is_directory(dir)) {
        GTEST_SKIP() << dir << " is not there";
    }
    // Over the 8 files together, and per file (pride and happy-for mask only 38-40 FAPs, so
    // they compress least). Measured: 7.6 % of raw with one intra frame (13.2x), 9.0 % with one
    // every 25 frames (11.1x); the worst file at period 25 is pride (9.5x). The bounds leave
    // ~1.5 % of slack: a change that costs ~1 bit a frame at period 25 fails here.
    for (const int period : {0, 25}) {
        double raw_bits = 0;
        double packet_bits = 0;
        for (const auto& e : fs::directory_iterator(dir)) {
            const FapAnimation anim = read_fap_file(e.path());
            double file_raw = 0;
            for (const FapFrame& f : anim.frames) {
                file_raw += 16.0 * f.count();
            }
            const Bytes stream = encode_animation(anim, {1, period});
            const double file_packets =
                    8.0 *
                    static_cast<double>(stream.size() - read_stream_info(stream).header_bytes);
            EXPECT_LT(file_packets, file_raw / (period == 0 ? 10.8 : 9.4))
                    << e.path().filename() << " at intra period " << period;
            raw_bits += file_raw;
            packet_bits += file_packets;
        }
        EXPECT_LT(packet_bits, raw_bits / (period == 0 ? 13.0 : 10.95))
                << "intra period " << period;
    }
}

TEST(FapCodec, synthetic_streams_with_mask_changes_and_fap1_fap2_round_trip) {
    for (std::uint32_t seed = 1; seed <= 6; ++seed) {
        const FapAnimation anim = synthetic(seed, 120);
        for (const int quant : {0, 1, 3, 31}) {
            for (const int period : {0, 1, 7}) {
                round_trip_packets(anim, {quant, period},
                                   "seed " + std::to_string(seed) + " q" + std::to_string(quant));
                const FapAnimation back = decode_animation(encode_animation(anim, {quant, period}));
                ASSERT_EQ(back.frames.size(), anim.frames.size());
            }
        }
    }
}

TEST(FapCodec, extreme_values_and_timestamps_survive) {
    FapAnimation anim;
    const std::array<std::int32_t, 6> values{std::numeric_limits<std::int32_t>::max(),
                                             std::numeric_limits<std::int32_t>::min(),
                                             0,
                                             -1,
                                             std::numeric_limits<std::int32_t>::max() - 1,
                                             1};
    const std::array<std::int64_t, 6> times{std::numeric_limits<std::int64_t>::min(),
                                            std::numeric_limits<std::int64_t>::max(),
                                            -5,
                                            0,
                                            std::numeric_limits<std::int64_t>::min() + 1,
                                            1};
    for (std::size_t i = 0; i < values.size(); ++i) {
        FapFrame f;
        f.frame_number = i % 2 == 0 ? 0xFFFFFFFFu : 0u;
        f.timestamp_ns = times[i];
        for (int fap = 3; fap <= kNumFaps; ++fap) {
            f.set(fap, values[(i + static_cast<std::size_t>(fap)) % values.size()]);
        }
        f.set_viseme({255, 255, 255, true});
        f.set_expression({255, 0, 255, 255, true, true});
        anim.frames.push_back(f);
    }
    EXPECT_EQ(decode_animation(encode_animation(anim, {0, 0})).frames, anim.frames);
    // With a step, only values within step/2 of the int32 limits may be off by up to a step.
    const FapAnimation back = decode_animation(encode_animation(anim, {31, 0}));
    for (std::size_t i = 0; i < anim.frames.size(); ++i) {
        EXPECT_EQ(back.frames[i].timestamp_ns, anim.frames[i].timestamp_ns);
        for (int fap = 3; fap <= kNumFaps; ++fap) {
            const std::int64_t err =
                    std::int64_t{anim.frames[i].value(fap)} - back.frames[i].value(fap);
            EXPECT_LE(std::abs(err), fap_step(fap, 31)) << "frame " << i << " FAP " << fap;
        }
    }
}

TEST(FapCodec, encoding_is_deterministic) {
    const FapAnimation anim = synthetic(7, 80);
    EXPECT_EQ(encode_animation(anim, {2, 25}), encode_animation(anim, {2, 25}));
    EXPECT_NE(encode_animation(anim, {2, 25}), encode_animation(anim, {3, 25}));
}

TEST(FapCodec, a_late_joiner_starts_at_an_intra_packet) {
    const FapAnimation anim = synthetic(11, 60);
    FapEncoder enc({1, 20});
    const std::vector<Bytes> packets = encode_packets(enc, anim);
    const std::vector<FapFrame> reference = decode_all(packets);
    FapDecoder late;
    EXPECT_FALSE(late.has_reference());
    EXPECT_THROW((void)late.decode(packets[5]), InputError);
    std::size_t i = 5;
    while (!FapDecoder::is_intra_packet(packets[i])) {
        ++i;
    }
    EXPECT_EQ(i, 20U);
    for (; i < packets.size(); ++i) {
        EXPECT_EQ(late.decode(packets[i]), reference[i]) << "frame " << i;
    }
    // force_intra() makes the next packet a fresh start.
    enc.force_intra();
    EXPECT_TRUE(FapDecoder::is_intra_packet(enc.encode(anim.frames[0])));
}

TEST(FapCodec, late_joiners_on_a_real_file_match_the_full_decoder) {
    const fs::path path = fs::path(FAP_SHARED_DATA) / "fap" / "xface-new" / "joy.fap";
    if (!fs::is_regular_file(path)) {
        GTEST_SKIP() << path << " is not there";
    }
    // Intra packets must reset every adaptive part (models, pairings, velocities, signs):
    // a decoder that starts at any of them sees exactly what the full decoder sees.
    const FapAnimation anim = read_fap_file(path);
    FapEncoder enc({1, 25});
    const std::vector<Bytes> packets = encode_packets(enc, anim);
    const std::vector<FapFrame> reference = decode_all(packets);
    for (std::size_t start = 25; start < packets.size(); start += 25) {
        ASSERT_TRUE(FapDecoder::is_intra_packet(packets[start])) << start;
        FapDecoder late;
        for (std::size_t i = start; i < packets.size(); ++i) {
            ASSERT_EQ(late.decode(packets[i]), reference[i])
                    << "joined " << start << " frame " << i;
        }
    }
}

TEST(FapCodec, the_frame_interval_hint_makes_the_first_predicted_frame_cheap) {
    FapAnimation anim;
    anim.fps = 25;
    for (std::uint32_t i = 0; i < 3; ++i) {
        FapFrame f;
        f.frame_number = i;
        f.timestamp_ns = std::int64_t{i} * 40'000'000;
        f.mask.set(2);
        anim.frames.push_back(f);
    }
    FapEncoder plain({1, 25});
    FapEncoder hinted({1, 25, 40'000'000});
    (void)plain.encode(anim.frames[0]);
    (void)hinted.encode(anim.frames[0]);
    const Bytes p_plain = plain.encode(anim.frames[1]);
    const Bytes p_hinted = hinted.encode(anim.frames[1]);
    // Without the hint the first timestamp step (40 ms) is coded outright.
    EXPECT_LE(p_hinted.size(), 1U);
    EXPECT_GE(p_plain.size(), 3U);
    FapDecoder dec;
    FapEncoder again({1, 25, 40'000'000});
    for (const FapFrame& f : anim.frames) {
        EXPECT_EQ(dec.decode(again.encode(f)), f);
    }
    EXPECT_THROW(FapEncoder({1, 25, -1}), std::logic_error);
}

TEST(FapCodec, stream_headers_keep_odd_fps_and_long_names) {
    for (const double fps : {25.0, 29.97, 30000.0 / 1001.0, 1.0 / 3.0, 0.001, 1e6}) {
        FapAnimation anim = synthetic(4, 3);
        anim.fps = fps;
        anim.name = std::string(300, 'n') + " C:\\path with spaces";
        anim.version = "2.0";
        const FapAnimation out = decode_animation(encode_animation(anim, {2, 7}));
        EXPECT_EQ(out.fps, fps);
        EXPECT_EQ(out.name, anim.name);
        EXPECT_EQ(out.version, anim.version);
        EXPECT_EQ(read_stream_info(encode_animation(anim, {2, 7})).intra_period, 7);
    }
}

TEST(FapCodec, packets_are_self_delimiting) {
    const FapAnimation anim = synthetic(3, 40);
    FapEncoder enc({1, 25});
    Bytes joined;
    std::vector<std::size_t> sizes;
    for (const FapFrame& f : anim.frames) {
        const Bytes p = enc.encode(f);
        EXPECT_FALSE(p.empty());
        sizes.push_back(p.size());
        joined.insert(joined.end(), p.begin(), p.end());
    }
    FapDecoder dec;
    std::size_t pos = 0;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
        std::size_t consumed = 0;
        (void)dec.decode_prefix(std::span(joined).subspan(pos), consumed);
        EXPECT_EQ(consumed, sizes[i]) << "frame " << i;
        pos += consumed;
    }
    EXPECT_EQ(pos, joined.size());
}

TEST(FapCodec, packets_with_extra_or_missing_bytes_are_rejected) {
    const FapAnimation anim = synthetic(5, 30);
    FapEncoder enc({1, 0});
    const std::vector<Bytes> packets = encode_packets(enc, anim);
    const auto decoder_before = [&packets](std::size_t i) {
        FapDecoder dec;
        for (std::size_t j = 0; j < i; ++j) {
            (void)dec.decode(packets[j]);
        }
        return dec;
    };
    int accepted_truncations = 0;
    int truncations = 0;
    for (std::size_t i = 0; i < packets.size(); ++i) {
        for (std::size_t n = 0; n < packets[i].size(); ++n) {
            FapDecoder dec = decoder_before(i);
            ++truncations;
            try {
                (void)dec.decode(std::span(packets[i]).first(n));
                ++accepted_truncations;
            } catch (const InputError&) {
            }
        }
        FapDecoder dec = decoder_before(i);
        Bytes longer = packets[i];
        longer.push_back(0);
        EXPECT_THROW((void)dec.decode(longer), InputError) << "packet " << i;
        EXPECT_FALSE(dec.has_reference());
    }
    // A cut packet decodes with zeros in place of its tail; that is caught by the length
    // check unless the damaged decode happens to end exactly at the cut (rare: 2 cuts here).
    EXPECT_LE(accepted_truncations * 100, truncations)
            << accepted_truncations << " of " << truncations;
}

TEST(FapCodec, truncation_at_every_byte_of_a_stream_is_rejected) {
    const FapAnimation anim = synthetic(9, 25);
    const Bytes stream = encode_animation(anim, {1, 10});
    for (std::size_t n = 0; n < stream.size(); ++n) {
        const std::span<const std::uint8_t> cut(stream.data(), n);
        EXPECT_THROW((void)decode_animation(cut, "cut"), InputError) << "cut at " << n;
    }
    Bytes longer = stream;
    longer.push_back(0x42);
    EXPECT_THROW((void)decode_animation(longer), InputError);
}

TEST(FapCodec, flipped_bits_are_rejected_or_decoded_without_a_crash) {
    std::vector<FapAnimation> anims{synthetic(13, 30)};
    const auto files = real_fap_files();
    if (!files.empty()) {
        anims.push_back(read_fap_file(files.front()));
    }
    int rejected = 0;
    int trials = 0;
    for (const FapAnimation& anim : anims) {
        const Bytes stream = encode_animation(anim, {1, 10});
        for (std::uint32_t seed = 0; seed < 400; ++seed) {
            Rng rng(seed);
            Bytes bad = stream;
            const int flips = 1 + static_cast<int>(rng() % 3);
            for (int f = 0; f < flips; ++f) {
                bad[rng() % bad.size()] ^= static_cast<std::uint8_t>(1U << (rng() % 8));
            }
            ++trials;
            try {
                const FapAnimation out = decode_animation(bad, "flipped");
                EXPECT_EQ(out.frames.size(), anim.frames.size());
            } catch (const InputError&) {
                ++rejected;
            }
        }
    }
    // Most damage shows up as a wrong length or an impossible value.
    EXPECT_GT(rejected, trials / 2) << rejected << " of " << trials;
}

TEST(FapCodec, random_packets_never_crash_the_decoder) {
    // Junk must either be rejected with InputError (and leave the decoder waiting for an intra
    // packet) or decode to a frame inside the FAP table's ranges; nothing else may come out.
    Rng rng(1234);
    int rejected = 0;
    int accepted = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        Bytes junk(rng() % 64);
        for (auto& b : junk) {
            b = static_cast<std::uint8_t>(rng());
        }
        FapDecoder dec;
        for (int pass = 0; pass < 2; ++pass) {
            try {
                const FapFrame f = dec.decode(junk);
                ++accepted;
                EXPECT_TRUE(dec.has_reference()) << "trial " << trial;
                EXPECT_TRUE(range_violations(f).empty()) << "trial " << trial;
            } catch (const InputError&) {
                ++rejected;
                EXPECT_FALSE(dec.has_reference()) << "trial " << trial;
            }
        }
    }
    // Most junk is not a valid packet (a predicted packet has no reference, lengths do not add
    // up); the decoder must say so rather than make up frames.
    EXPECT_EQ(rejected + accepted, 6000);
    EXPECT_GT(rejected, 5000) << accepted << " junk packets decoded";
}

TEST(FapCodec, bad_stream_headers_name_the_problem) {
    const Bytes stream = encode_animation(synthetic(2, 5), {1, 25});
    for (std::size_t n = 0; n < read_stream_info(stream).header_bytes; ++n) {
        EXPECT_THROW((void)read_stream_info(std::span(stream).first(n), "hdr"), InputError);
    }
    Bytes bad_magic = stream;
    bad_magic[0] = 'X';
    try {
        (void)decode_animation(bad_magic, "clip.fapc");
        ADD_FAILURE() << "bad magic accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("clip.fapc"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("FAPC"), std::string::npos) << e.what();
    }
    Bytes bad_version = stream;
    bad_version[4] = 99;
    EXPECT_THROW((void)decode_animation(bad_version), InputError);
    Bytes old_version = stream;
    old_version[4] = 1;  // the fixed-width header of version 1 is not read any more
    EXPECT_THROW((void)decode_animation(old_version), InputError);
    // A header whose fap_quant disagrees with the packets' (found by the fuzzer: a re-encoder
    // trusting the header would change the values).
    Bytes other_quant = stream;
    other_quant[5] = static_cast<std::uint8_t>(other_quant[5] == 7 ? 8 : 7);
    EXPECT_THROW((void)decode_animation(other_quant), InputError);
    // A varint that never ends, and a version text longer than the writer allows.
    Bytes endless(stream.begin(), stream.begin() + 6);
    endless.insert(endless.end(), 12, 0xFF);
    EXPECT_THROW((void)read_stream_info(endless), InputError);
    Bytes long_version(stream.begin(), stream.begin() + 6);
    // Period 7, 25 fps, 5 frames, version length 300.
    const Bytes fields{0x07, 0xD0, 0x86, 0x03, 0x05, 0xAC, 0x02};
    long_version.insert(long_version.end(), fields.begin(), fields.end());
    long_version.insert(long_version.end(), 400, 'v');
    try {
        (void)read_stream_info(long_version, "v.fapc");
        ADD_FAILURE() << "a 300-byte version text was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("at most 255"), std::string::npos) << e.what();
    }
}

TEST(FapCodec, bad_config_is_a_contract_violation) {
    EXPECT_THROW(FapEncoder({32, 25}), std::logic_error);
    EXPECT_THROW(FapEncoder({-1, 25}), std::logic_error);
    EXPECT_THROW(FapEncoder({1, -1}), std::logic_error);
    EXPECT_EQ(fap_step(3, 0), 1);
    EXPECT_EQ(fap_step(3, 2), 8);     // open_jaw QP 4
    EXPECT_EQ(fap_step(48, 1), 170);  // head_pitch QP 170
}

TEST(ArithmeticCoder, shortest_tails_decode_whatever_follows) {
    Rng rng(99);
    for (int trial = 0; trial < 200; ++trial) {
        BinaryEncoder enc;
        std::vector<bool> bits;
        std::vector<std::uint32_t> probs;
        const int n = static_cast<int>(rng() % 300);
        for (int i = 0; i < n; ++i) {
            probs.push_back(1 + rng() % 65535);
            bits.push_back(rng() % 65536 < probs.back());
            enc.encode(bits.back(), probs.back());
        }
        Bytes out = enc.finish();
        for (const int filler : {0x00, 0xFF, 0x5A}) {
            Bytes padded = out;
            padded.insert(padded.end(), 4, static_cast<std::uint8_t>(filler));
            BinaryDecoder dec(padded);
            for (int i = 0; i < n; ++i) {
                ASSERT_EQ(dec.decode(probs[static_cast<std::size_t>(i)]),
                          bits[static_cast<std::size_t>(i)])
                        << "trial " << trial << " bit " << i;
            }
            EXPECT_EQ(dec.finish(), out.size());
        }
    }
}

TEST(ArithmeticCoder, adaptive_bits_approach_the_entropy) {
    Rng rng(5);
    BinaryEncoder enc;
    AdaptiveBit model;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        enc.encode(rng() % 100 < 5, model);  // p = 0.05: entropy 0.286 bit
    }
    const double bits_per_symbol = 8.0 * static_cast<double>(enc.finish().size()) / n;
    EXPECT_LT(bits_per_symbol, 0.31);
    EXPECT_GT(bits_per_symbol, 0.26);
}

// fap_tool's codec subcommands, run as a process.
int run_tool(const std::string& args, std::string* output = nullptr) {
    const fs::path log =
            fs::temp_directory_path() / ("fap_codec_tool_" + std::to_string(::getpid()));
    const std::string cmd =
            std::string(FAP_TOOL_PATH) + " " + args + " > " + log.string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    if (output != nullptr) {
        std::ifstream in(log);
        std::stringstream ss;
        ss << in.rdbuf();
        *output = ss.str();
    }
    fs::remove(log);
    return rc;
}

TEST(FapTool, encode_decode_and_bitrate_work_on_files) {
    const fs::path dir =
            fs::temp_directory_path() / ("fap_codec_test_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    FapAnimation anim = synthetic(21, 50);
    for (FapFrame& f : anim.frames) {  // a .fap file keeps neither times nor FAP 2's fields
        f.mask[1] = false;
        f.expression = {};
    }
    write_fap_file(dir / "in.fap", anim);
    const FapAnimation parsed = read_fap_file(dir / "in.fap");
    const std::string in = (dir / "in.fap").string();
    const std::string coded = (dir / "in.fapc").string();
    const std::string out = (dir / "out.fap").string();
    EXPECT_EQ(run_tool("encode " + in + " " + coded + " --quant 0 --intra-period 10"), 0);
    EXPECT_EQ(run_tool("decode " + coded + " " + out), 0);
    EXPECT_EQ(read_fap_file(out).frames, parsed.frames);

    std::string json;
    EXPECT_EQ(run_tool("bitrate " + in + " --quant 2", &json), 0) << json;
    for (const char* key : {"\"frames\": 50", "\"bits_per_frame\"", "\"kbit_per_s\"",
                            "\"mean_abs_err\"", "\"max_abs_err\"", "\"raw_bits_per_frame\""}) {
        EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
    }

    std::string err;
    EXPECT_NE(run_tool("decode " + in + " " + out, &err), 0);  // a .fap is not a stream
    EXPECT_NE(err.find(in), std::string::npos) << err;
    EXPECT_NE(run_tool("encode " + in + " " + coded + " --quant 40", &err), 0);
    EXPECT_NE(err.find("--quant"), std::string::npos) << err;
    EXPECT_NE(run_tool("bitrate " + (dir / "missing.fap").string(), &err), 0);
    EXPECT_NE(err.find("missing.fap"), std::string::npos) << err;
    fs::remove_all(dir);
}

// A synthetic animation a .fap file can hold (no times, no FAP 2 fields) and a fresh folder.
FapAnimation fap_file_animation(std::uint32_t seed, int frames) {
    FapAnimation anim = synthetic(seed, frames);
    for (FapFrame& f : anim.frames) {
        f.mask[1] = false;
        f.expression = {};
    }
    return anim;
}

fs::path fresh_dir(const std::string& name) {
    const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

// A decoded header the .fap reader would reject is refused, not written; and an
// output that is the input is a usage error that leaves the input as it was.
TEST(FapTool, decode_refuses_headers_a_fap_file_cannot_hold_and_never_overwrites_its_input) {
    const fs::path dir = fresh_dir("fap_codec_hdr");
    FapAnimation anim = fap_file_animation(5, 10);
    const std::string out = (dir / "out.fap").string();
    std::string err;
    for (const auto& [version, fps] : {std::pair<std::string, double>{"v2.1 beta", 25.0},
                                       std::pair<std::string, double>{"2.1", 1e300}}) {
        FapAnimation bad = anim;
        bad.version = version;
        bad.fps = fps;
        const std::string coded = (dir / "bad.fapc").string();
        {
            std::ofstream f(coded, std::ios::binary);
            const auto bytes = encode_animation(bad, CodecConfig{1, 25});
            f.write(reinterpret_cast<const char*>(bytes.data()),
                    static_cast<std::streamsize>(bytes.size()));
        }
        EXPECT_EQ(WEXITSTATUS(run_tool("decode " + coded + " " + out, &err)), 1) << err;
        EXPECT_NE(err.find("out.fap"), std::string::npos) << err;
        EXPECT_NE(err.find(fps > 1e6 ? "fps" : "version"), std::string::npos) << err;
        EXPECT_FALSE(fs::exists(out));
    }

    const std::string in = (dir / "in.fap").string();
    write_fap_file(in, anim);
    const std::string before = [&] {
        std::ifstream f(in, std::ios::binary);
        std::stringstream ss;
        ss << f.rdbuf();
        return ss.str();
    }();
    for (const std::string& cmd :
         {"encode " + in + " " + in, "decode " + in + " " + in, "recover " + in + " " + in,
          "encode " + in + " " + (dir / "." / "in.fap").string()}) {
        EXPECT_EQ(WEXITSTATUS(run_tool(cmd, &err)), 2) << cmd << ": " << err;
        EXPECT_NE(err.find("is the input"), std::string::npos) << err;
    }
    std::ifstream f(in, std::ios::binary);
    std::stringstream after;
    after << f.rdbuf();
    EXPECT_EQ(after.str(), before);
    fs::remove_all(dir);
}

// `fap_tool recover` turns a file cut at any byte into a valid .fap of its whole frames.
TEST(FapTool, recover_keeps_every_complete_frame_of_a_cut_file) {
    const fs::path dir = fresh_dir("fap_codec_recover");
    FapAnimation anim = fap_file_animation(8, 12);
    const std::string text = format_fap(anim);
    const std::string cut = text.substr(0, text.size() * 2 / 3);
    {
        std::ofstream f(dir / "cut.fap", std::ios::binary);
        f << cut;
    }
    std::string out;
    EXPECT_NE(run_tool("info " + (dir / "cut.fap").string(), &out), 0);  // the reader refuses it
    ASSERT_EQ(run_tool("recover " + (dir / "cut.fap").string() + " " + (dir / "back.fap").string(),
                       &out),
              0)
            << out;
    const FapAnimation back = read_fap_file(dir / "back.fap");
    ASSERT_GT(back.frames.size(), 0U);
    ASSERT_LT(back.frames.size(), anim.frames.size());
    EXPECT_NE(out.find("\"frames\": " + std::to_string(back.frames.size())), std::string::npos);
    const FapAnimation parsed = parse_fap(text, "full");
    for (std::size_t i = 0; i < back.frames.size(); ++i) {
        EXPECT_EQ(back.frames[i], parsed.frames[i]) << i;
    }
    EXPECT_EQ(WEXITSTATUS(run_tool(
                      "recover " + (dir / "none.fap").string() + " " + (dir / "x.fap").string(),
                      &out)),
              1);
    EXPECT_NE(out.find("none.fap"), std::string::npos) << out;
    EXPECT_EQ(
            WEXITSTATUS(run_tool("recover " + dir.string() + " " + (dir / "x.fap").string(), &out)),
            1);
    EXPECT_NE(out.find("is a directory"), std::string::npos) << out;
    EXPECT_FALSE(fs::exists(dir / "x.fap"));
    fs::remove_all(dir);
}

// One damaged line in the middle of a recording loses its frame only: the frames after it are
// kept, the line is named on stderr and in the JSON.
TEST(FapTool, recover_skips_a_damaged_line_and_keeps_the_frames_after_it) {
    const fs::path dir = fresh_dir("fap_codec_recover_damaged");
    const FapAnimation anim = fap_file_animation(8, 12);
    std::string text = format_fap(anim);
    // Line 5 is frame 1's value line (1: the header, then a mask and a value line per frame):
    // garble its first value.
    std::size_t at = 0;
    for (int l = 1; l < 5; ++l) {
        at = text.find('\n', at) + 1;
    }
    text.replace(text.find(' ', at) + 1, 1, "?");
    {
        std::ofstream f(dir / "damaged.fap", std::ios::binary);
        f << text;
    }
    std::string out;
    ASSERT_EQ(run_tool("recover " + (dir / "damaged.fap").string() + " " +
                               (dir / "back.fap").string(),
                       &out),
              0)
            << out;
    const FapAnimation back = read_fap_file(dir / "back.fap");
    ASSERT_EQ(back.frames.size(), anim.frames.size() - 1) << out;
    const FapAnimation parsed = parse_fap(format_fap(anim), "full");
    EXPECT_EQ(back.frames[0], parsed.frames[0]);
    for (std::size_t i = 1; i < back.frames.size(); ++i) {
        FapFrame expected = parsed.frames[i + 1];
        expected.timestamp_ns = back.frames[i].timestamp_ns;  // a .fap's times are its places
        EXPECT_EQ(back.frames[i], expected) << i;
    }
    EXPECT_NE(out.find("warning: skipped " + (dir / "damaged.fap").string() + ":5: "),
              std::string::npos)
            << out;
    EXPECT_NE(out.find("\"lines_skipped\": [\n    4,\n    5\n  ]"), std::string::npos) << out;
    fs::remove_all(dir);
}

// A name that is not UTF-8 (a Latin-1 .fap header) still gives valid JSON.
TEST(FapTool, info_of_a_latin1_name_is_valid_json) {
    const fs::path dir = fresh_dir("fap_codec_latin1");
    FapAnimation anim = fap_file_animation(9, 3);
    anim.name = "caf\xe9";
    write_fap_file(dir / "caf\xe9.fap", anim);
    std::string out;
    ASSERT_EQ(run_tool("info '" + (dir / "caf\xe9.fap").string() + "'", &out), 0) << out;
    const auto j = nlohmann::json::parse(out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << out;
    EXPECT_EQ(j["frames"], 3);
    EXPECT_EQ(j["name"], "caf\xef\xbf\xbd");  // U+FFFD stands in for the byte
    fs::remove_all(dir);
}

}  // namespace
}  // namespace fap
