// SPDX-License-Identifier: MIT
// The two ends of a coded stream without DDS: late joins, loss and resynchronisation, forced intra
// packets, restarts; and the source-time clock and percentiles the nodes report.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "fap/fap_codec.hpp"
#include "fap/latency.hpp"
#include "fap/loss_recovery.hpp"

namespace fap {
namespace {

using Packet = std::vector<std::uint8_t>;

// A talking face: jaw, lips and brows moving at different rates, stamped like a live 25 fps
// source (source times in ns since the epoch).
std::vector<FapFrame> talking_face(int frames) {
    std::vector<FapFrame> out;
    const std::int64_t t0 = 1'700'000'000'000'000'000;
    for (int i = 0; i < frames; ++i) {
        FapFrame f;
        f.frame_number = static_cast<std::uint32_t>(i);
        f.timestamp_ns = t0 + std::int64_t{40'000'000} * i;
        f.set(3, static_cast<int>(300 + 250 * std::sin(i * 0.31)));
        f.set(4, static_cast<int>(-80 * std::sin(i * 0.17)));
        f.set(5, static_cast<int>(-120 + 90 * std::cos(i * 0.23)));
        f.set(31, static_cast<int>(60 * std::sin(i * 0.05)));
        f.set(32, static_cast<int>(60 * std::sin(i * 0.05 + 0.2)));
        f.set(48, static_cast<int>(4000 * std::sin(i * 0.02)));
        out.push_back(f);
    }
    return out;
}

struct Sent {
    std::vector<Packet> packets;
    std::vector<FapFrame> reconstructions;  // what each packet decodes to
};

Sent send(const std::vector<FapFrame>& frames, CodedStreamSender& sender) {
    Sent s;
    for (const auto& f : frames) {
        s.packets.push_back(sender.encode(f));
        s.reconstructions.push_back(sender.last_reconstruction());
    }
    return s;
}

TEST(SequenceGaps, counts_the_numbers_that_never_came) {
    SequenceGaps g;
    EXPECT_EQ(g.next(7), 0);  // the first number a late joiner sees is not preceded by loss
    EXPECT_EQ(g.next(8), 0);
    EXPECT_EQ(g.next(11), 2);
    EXPECT_EQ(g.next(12), 0);
    EXPECT_EQ(g.lost(), 2U);
}

TEST(SequenceGaps, wraps_at_32_bits_and_takes_a_step_back_as_a_new_run) {
    SequenceGaps g;
    EXPECT_EQ(g.next(0xFFFFFFFEU), 0);
    EXPECT_EQ(g.next(0xFFFFFFFFU), 0);
    EXPECT_EQ(g.next(1), 1);   // 0 is missing
    EXPECT_EQ(g.next(0), -1);  // a restarted sender
    EXPECT_EQ(g.next(0), -1);  // a duplicate
    EXPECT_EQ(g.next(1), 0);
    EXPECT_EQ(g.lost(), 1U);
}

TEST(CodedStreamReceiver, decoded_frames_equal_the_encoders_reconstruction) {
    CodedStreamSender sender({.fap_quant = 2, .intra_period = 25});
    const auto frames = talking_face(120);
    const Sent sent = send(frames, sender);
    CodedStreamReceiver rx;
    for (std::size_t i = 0; i < sent.packets.size(); ++i) {
        const auto got = rx.receive(static_cast<std::uint32_t>(i), sent.packets[i]);
        ASSERT_TRUE(got) << "packet " << i;
        EXPECT_EQ(*got, sent.reconstructions[i]) << "packet " << i;
        // Source times survive the coder exactly: the receiver measures latency from them.
        EXPECT_EQ(got->timestamp_ns, frames[i].timestamp_ns);
        for (int fap : {3, 4, 5, 31, 32, 48}) {
            EXPECT_LE(std::abs(got->value(fap) - frames[i].value(fap)), fap_step(fap, 2) / 2)
                    << "FAP " << fap << " of frame " << i;
        }
    }
    EXPECT_EQ(rx.counts().decoded, 120U);
    EXPECT_EQ(rx.counts().lost, 0U);
    EXPECT_EQ(sender.counts().intra, 5U);  // frames 0, 25, 50, 75, 100
}

TEST(CodedStreamReceiver, a_late_joiner_gets_a_face_within_one_intra_period) {
    CodedStreamSender sender({.fap_quant = 1, .intra_period = 25});
    const Sent sent = send(talking_face(100), sender);
    for (std::size_t join : {1U, 13U, 24U, 26U, 49U}) {
        CodedStreamReceiver rx;
        std::optional<std::size_t> first;
        for (std::size_t i = join; i < sent.packets.size() && !first; ++i) {
            if (const auto got = rx.receive(static_cast<std::uint32_t>(i), sent.packets[i])) {
                EXPECT_EQ(*got, sent.reconstructions[i]);
                first = i;
            }
        }
        ASSERT_TRUE(first) << "joined at " << join;
        EXPECT_EQ(*first % 25, 0U) << "the first frame shown is the next intra packet's";
        EXPECT_LE(*first - join, 25U) << "joined at " << join;
        EXPECT_EQ(rx.counts().skipped, *first - join);
        EXPECT_EQ(rx.counts().lost, 0U) << "joining late is not loss";
        EXPECT_EQ(rx.counts().resyncs, 0U);
    }
}

TEST(CodedStreamReceiver, a_reader_that_joins_gets_an_intra_packet_at_once) {
    CodedStreamSender sender({.fap_quant = 1, .intra_period = 25});
    const auto frames = talking_face(40);
    CodedStreamReceiver late;
    std::uint64_t matched = 1;  // the first reader
    for (std::size_t i = 0; i < frames.size(); ++i) {
        if (i == 10) {
            ++matched;  // a second reader's publication-matched count arrives
        }
        sender.note_readers_matched(matched);
        const Packet p = sender.encode(frames[i]);
        EXPECT_EQ(FapDecoder::is_intra_packet(p), i == 0 || i == 3 || i == 10 || i == 13 || i == 38)
                << i;
        if (i == 10) {
            const auto got = late.receive(static_cast<std::uint32_t>(i), p);
            ASSERT_TRUE(got) << "the new reader's first packet shows the face";
            EXPECT_EQ(*got, sender.last_reconstruction());
        } else if (i > 10) {
            EXPECT_TRUE(late.receive(static_cast<std::uint32_t>(i), p));
        }
    }
    // Frame 0 (the first, forced by the first reader too) and frame 10 (the join), each with its
    // second intra packet 3 packets later, then frame 38, an intra period on; a reader count that
    // does not rise forces nothing.
    EXPECT_EQ(sender.counts().intra, 5U);
    EXPECT_EQ(sender.counts().forced_intra, 4U);
    EXPECT_EQ(sender.counts().packets, 40U);
}

TEST(CodedStreamReceiver, packets_lost_on_the_way_hold_the_pose_until_the_next_intra) {
    CodedStreamSender sender({.fap_quant = 1, .intra_period = 25});
    const Sent sent = send(talking_face(80), sender);
    CodedStreamReceiver rx;
    std::vector<std::size_t> shown;
    for (std::size_t i = 0; i < sent.packets.size(); ++i) {
        if (i >= 30 && i <= 33) {
            continue;  // lost on a best-effort link
        }
        const auto got = rx.receive(static_cast<std::uint32_t>(i), sent.packets[i]);
        EXPECT_EQ(rx.waiting_for_intra(), !got) << i;
        if (got) {
            EXPECT_EQ(*got, sent.reconstructions[i]) << "packet " << i << " decoded wrong";
            shown.push_back(i);
        }
    }
    // 0..29 shown, 34..49 waited for the intra packet at 50, then everything again.
    ASSERT_EQ(shown.size(), 30U + 30U);
    EXPECT_EQ(shown[29], 29U);
    EXPECT_EQ(shown[30], 50U);
    EXPECT_EQ(rx.counts().lost, 4U);
    EXPECT_EQ(rx.counts().skipped, 16U);
    EXPECT_EQ(rx.counts().resyncs, 1U);
    EXPECT_EQ(rx.counts().received, 76U);
}

TEST(CodedStreamReceiver, a_corrupt_packet_is_counted_and_held_until_the_next_intra) {
    CodedStreamSender sender({.fap_quant = 1, .intra_period = 10});
    const Sent sent = send(talking_face(30), sender);
    CodedStreamReceiver rx;
    for (std::size_t i = 0; i < sent.packets.size(); ++i) {
        Packet p = sent.packets[i];
        if (i == 5) {
            p.resize(1);  // truncated
        }
        const auto got = rx.receive(static_cast<std::uint32_t>(i), p);
        EXPECT_EQ(got.has_value(), i < 5 || i >= 10) << i;
    }
    EXPECT_EQ(rx.counts().corrupt, 1U);
    EXPECT_FALSE(rx.last_error().empty());
    EXPECT_EQ(rx.counts().skipped, 4U);  // 6..9
    EXPECT_EQ(rx.counts().resyncs, 1U);
    EXPECT_EQ(rx.counts().lost, 0U);
}

TEST(CodedStreamReceiver, a_restarted_sender_is_a_new_stream_not_loss) {
    const auto frames = talking_face(20);
    CodedStreamReceiver rx;
    for (int run = 0; run < 2; ++run) {
        CodedStreamSender sender;  // a new writer counts its packets from 0 again
        const Sent sent = send(frames, sender);
        for (std::size_t i = 0; i < sent.packets.size(); ++i) {
            const auto got = rx.receive(static_cast<std::uint32_t>(i), sent.packets[i]);
            ASSERT_TRUE(got) << "run " << run << " packet " << i;
            EXPECT_EQ(*got, sent.reconstructions[i]);
        }
    }
    EXPECT_EQ(rx.counts().lost, 0U);
    EXPECT_EQ(rx.counts().resyncs, 0U);
    EXPECT_EQ(rx.counts().decoded, 40U);
}

TEST(Latency, a_source_time_of_now_is_a_few_ms_old_and_media_times_are_none) {
    const std::int64_t now = source_time_now_ns();
    const auto ms = ms_since_source(now - 3'000'000);
    ASSERT_TRUE(ms);
    EXPECT_GE(*ms, 3.0);
    EXPECT_LT(*ms, 1000.0);
    EXPECT_FALSE(ms_since_source(0));           // a .fap file's media time of frame 0
    EXPECT_FALSE(ms_since_source(40'000'000));  // frame 1 at 25 fps
    EXPECT_FALSE(ms_since_source(std::numeric_limits<std::int64_t>::min()));
}

TEST(Latency, percentiles_are_nearest_rank) {
    std::vector<double> v;
    for (int i = 100; i >= 1; --i) {
        v.push_back(i);
    }
    const Percentiles p = percentiles_of(v);
    EXPECT_EQ(p.count, 100U);
    EXPECT_DOUBLE_EQ(p.median, 51);
    EXPECT_DOUBLE_EQ(p.p99, 99);
    EXPECT_DOUBLE_EQ(p.max, 100);
    EXPECT_EQ(percentiles_of({}).count, 0U);
    EXPECT_DOUBLE_EQ(percentiles_of({}).max, 0);
}

}  // namespace
}  // namespace fap
