// SPDX-License-Identifier: MIT
// Integration tests: real publisher/subscriber processes on loopback through fap_transport.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <memory>
#include <thread>

#include "child_process.hpp"
#include "dds_domain.hpp"
#include "fap/transport/transport.hpp"
#include "frame_pattern.hpp"

namespace {

using namespace std::chrono_literals;
namespace ft = fap::transport;
using ft::testing::ChildProcess;
using ft::testing::pattern_description;
using ft::testing::pattern_frame;
using Clock = std::chrono::steady_clock;

using fap::testing::test_domain;  // a domain of this test process's own

std::string unique_face(const char* what) {
    static std::atomic<int> counter{0};
    return std::string(what) + "-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
}

std::vector<std::string> peer_args(const std::string& mode, const std::string& face,
                                   std::vector<std::string> extra) {
    std::vector<std::string> args{mode, "--domain", std::to_string(test_domain()), "--face", face};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
}

class TransportLoopback : public ::testing::Test {
protected:
    void SetUp() override {
        // Tests always use the built-in loopback config, whatever the developer's shell says.
        unsetenv("CYCLONEDDS_URI");
    }
};

TEST_F(TransportLoopback, eight_subscribers_get_all_500_frames_in_order) {
    constexpr int kSubscribers = 8;
    constexpr std::uint32_t kFrames = 500;
    const std::string face = unique_face("fanout");
    std::vector<std::unique_ptr<ChildProcess>> subscribers;
    for (int i = 0; i < kSubscribers; ++i) {
        subscribers.push_back(std::make_unique<ChildProcess>(
                FAP_TRANSPORT_PEER,
                peer_args("subscribe", face,
                          {"--frames", std::to_string(kFrames), "--timeout-ms", "15000"})));
    }
    for (auto& s : subscribers) {
        ASSERT_EQ(s->read_line(10s), "ready");
    }
    ft::Participant participant(test_domain());
    // A burst to 8 processes on 2 cores (beside other ctest jobs) may starve a subscriber for
    // more than the live budget of 100 ms; a recorder's budget keeps every frame.
    ft::FapWriter writer(participant, face, {ft::Delivery::Reliable, 5000ms});
    ASSERT_TRUE(writer.wait_for_readers(kSubscribers, 10s)) << writer.matched_readers();
    for (std::uint32_t n = 0; n < kFrames; ++n) {
        ASSERT_TRUE(writer.publish(pattern_frame(n))) << "frame " << n;
    }
    for (auto& s : subscribers) {
        EXPECT_EQ(s->read_line(15s), "received=500 in_order=1 exact=1");
        EXPECT_EQ(s->wait(5s), 0);
    }
}

TEST_F(TransportLoopback, frames_from_another_process_round_trip_exactly) {
    const std::string face = unique_face("exact");
    ft::Participant participant(test_domain());
    ft::FapReader reader(participant, {ft::Delivery::Reliable, face});
    ChildProcess publisher(FAP_TRANSPORT_PEER,
                           peer_args("publish", face,
                                     {"--frames", "60", "--period-ms", "0", "--wait-readers", "1",
                                      "--hold-ms", "3000"}));
    ASSERT_EQ(publisher.read_line(10s), "ready");
    std::vector<ft::FapSample> got;
    const auto deadline = Clock::now() + 10s;
    while (got.size() < 60 && Clock::now() < deadline) {
        if (reader.wait_for(100ms)) {
            for (auto& s : reader.take()) {
                got.push_back(std::move(s));
            }
        }
    }
    ASSERT_EQ(got.size(), 60U);
    for (std::uint32_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].face_id, face);
        EXPECT_EQ(got[i].frame, pattern_frame(i)) << "frame " << i;
    }
    EXPECT_EQ(reader.malformed_samples(), 0U);
}

TEST_F(TransportLoopback, late_joiner_gets_the_face_description_within_100ms) {
    const std::string face = unique_face("late");
    ChildProcess publisher(FAP_TRANSPORT_PEER,
                           peer_args("publish", face, {"--describe", "--period-ms", "20"}));
    ASSERT_EQ(publisher.read_line(10s), "ready");
    std::this_thread::sleep_for(200ms);  // the description is old news by now

    ft::Participant participant(test_domain());
    const auto start = Clock::now();
    ft::FaceDescriptionReader reader(participant, {ft::Delivery::Reliable, face});
    std::vector<ft::FaceDescription> got;
    while (got.empty() && Clock::now() - start < 2s) {
        if (reader.wait_for(10ms)) {
            got = reader.take();
        }
    }
    const auto elapsed =
            std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start);
    RecordProperty("received_after_ms", static_cast<int>(elapsed.count()));
    ASSERT_EQ(got.size(), 1U);
    EXPECT_LT(elapsed, 100ms);
    const auto want = pattern_description(face);
    EXPECT_EQ(got[0].face_id, want.face_id);
    EXPECT_EQ(got[0].display_name, want.display_name);
    EXPECT_EQ(got[0].fps, want.fps);
    EXPECT_EQ(got[0].fapu.mw0, want.fapu.mw0);
    EXPECT_EQ(got[0].neutral.count(), want.neutral.count());
    EXPECT_EQ(got[0].neutral.get(fap::fp("11.6")), want.neutral.get(fap::fp("11.6")));
}

TEST_F(TransportLoopback, killed_publisher_is_noticed_within_1s) {
    const std::string face = unique_face("killed");
    ft::Participant participant(test_domain());
    ft::FapReader reader(participant, {ft::Delivery::Reliable, face});
    ft::FaceDescriptionReader descriptions(participant, {ft::Delivery::Reliable, face});
    ChildProcess publisher(FAP_TRANSPORT_PEER,
                           peer_args("publish", face, {"--describe", "--period-ms", "10"}));
    ASSERT_EQ(publisher.read_line(10s), "ready");
    // Wait until frames flow and the writer is known alive.
    int alive = 0;
    std::size_t frames = 0;
    const auto deadline = Clock::now() + 5s;
    while ((frames < 5 || alive < 1) && Clock::now() < deadline) {
        if (reader.wait_for(100ms)) {
            frames += reader.take().size();
            alive = reader.liveliness().alive;
        }
    }
    ASSERT_GE(frames, 5U);
    ASSERT_EQ(alive, 1);

    publisher.kill(SIGKILL);
    const auto killed = Clock::now();
    ASSERT_TRUE(publisher.wait(2s).has_value());
    bool lost = false;
    bool gone = false;
    while (!(lost && gone) && Clock::now() - killed < 3s) {
        if (reader.wait_for(50ms)) {
            (void)reader.take();
            const auto live = reader.liveliness();
            lost = lost || live.lost >= 1;
            for (const auto& f : reader.faces_gone()) {
                gone = gone || f == face;
            }
        }
    }
    const auto elapsed =
            std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - killed);
    RecordProperty("noticed_after_ms", static_cast<int>(elapsed.count()));
    EXPECT_TRUE(lost);
    EXPECT_TRUE(gone);
    EXPECT_LT(elapsed, 1000ms);
    EXPECT_EQ(reader.liveliness().alive, 0);
}

TEST_F(TransportLoopback, clean_writer_exit_reports_face_gone) {
    const std::string face = unique_face("exit");
    ft::Participant participant(test_domain());
    ft::FapReader reader(participant, {ft::Delivery::Reliable, face});
    ChildProcess publisher(FAP_TRANSPORT_PEER,
                           peer_args("publish", face, {"--frames", "20", "--period-ms", "10"}));
    ASSERT_EQ(publisher.read_line(10s), "ready");
    EXPECT_EQ(publisher.wait(5s), 0);
    bool gone = false;
    const auto deadline = Clock::now() + 2s;
    while (!gone && Clock::now() < deadline) {
        if (reader.wait_for(50ms)) {
            (void)reader.take();
            for (const auto& f : reader.faces_gone()) {
                gone = gone || f == face;
            }
        }
    }
    EXPECT_TRUE(gone);
}

TEST_F(TransportLoopback, face_filter_and_all_faces_readers) {
    const std::string a = unique_face("filter-a");
    const std::string b = unique_face("filter-b");
    ft::Participant participant(test_domain());
    ft::FapReader only_a(participant, {ft::Delivery::Reliable, a});
    ft::FapReader all(participant, {});
    ft::FapWriter writer_a(participant, a);
    ft::FapWriter writer_b(participant, b);
    ASSERT_TRUE(writer_a.wait_for_readers(2, 5s));
    ASSERT_TRUE(writer_b.wait_for_readers(2, 5s));
    for (std::uint32_t n = 0; n < 10; ++n) {
        ASSERT_TRUE(writer_a.publish(pattern_frame(n)));
        ASSERT_TRUE(writer_b.publish(pattern_frame(100 + n)));
    }
    std::vector<ft::FapSample> got_a;
    std::vector<ft::FapSample> got_all;
    const auto deadline = Clock::now() + 5s;
    while ((got_a.size() < 10 || got_all.size() < 20) && Clock::now() < deadline) {
        if (only_a.wait_for(20ms)) {
            for (auto& s : only_a.take()) {
                got_a.push_back(std::move(s));
            }
        }
        if (all.wait_for(20ms)) {
            for (auto& s : all.take()) {
                got_all.push_back(std::move(s));
            }
        }
    }
    ASSERT_EQ(got_a.size(), 10U);
    for (const auto& s : got_a) {
        EXPECT_EQ(s.face_id, a);
    }
    std::size_t from_b = 0;
    for (const auto& s : got_all) {
        from_b += s.face_id == b ? 1U : 0U;
    }
    EXPECT_EQ(got_all.size(), 20U);
    EXPECT_EQ(from_b, 10U);
    EXPECT_FALSE(only_a.wait_for(50ms)) << "b's frames must not wake a reader filtered on a";
}

TEST_F(TransportLoopback, coded_payloads_arrive_with_sequence_numbers) {
    const std::string face = unique_face("coded");
    ft::Participant participant(test_domain());
    ft::CodedReader reader(participant, {ft::Delivery::Reliable, face});
    ft::CodedWriter writer(participant, face);
    ASSERT_TRUE(writer.wait_for_readers(1, 5s));
    std::vector<std::vector<std::uint8_t>> sent;
    for (std::uint8_t n = 0; n < 30; ++n) {
        std::vector<std::uint8_t> payload(static_cast<std::size_t>(n) * 7U);
        for (std::size_t i = 0; i < payload.size(); ++i) {
            payload[i] = static_cast<std::uint8_t>(n * 31U + i);
        }
        ASSERT_TRUE(writer.publish(payload));
        sent.push_back(std::move(payload));
    }
    std::vector<ft::CodedSample> got;
    const auto deadline = Clock::now() + 5s;
    while (got.size() < sent.size() && Clock::now() < deadline) {
        if (reader.wait_for(50ms)) {
            for (auto& s : reader.take()) {
                got.push_back(std::move(s));
            }
        }
    }
    ASSERT_EQ(got.size(), sent.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].face_id, face);
        EXPECT_EQ(got[i].sequence, i);
        EXPECT_EQ(got[i].payload, sent[i]);
    }
}

TEST_F(TransportLoopback, a_stream_waitset_wakes_for_either_stream_and_counts_joins) {
    const std::string face = unique_face("either");
    ft::Participant participant(test_domain());
    ft::FapReader raw(participant, {ft::Delivery::Reliable, face});
    ft::CodedReader coded(participant, {ft::Delivery::Reliable, face});
    ft::StreamWaitSet waitset(participant, raw, coded);
    ft::FapWriter raw_writer(participant, face);
    ft::CodedWriter coded_writer(participant, face);
    ASSERT_TRUE(raw_writer.wait_for_readers(1, 5s) && coded_writer.wait_for_readers(1, 5s));
    EXPECT_GE(coded_writer.readers_matched_total(), 1U);
    // Nothing sent: a timeout. Liveliness events of the new writers may wake it first; drain them.
    while (waitset.wait_for(20ms)) {
        ASSERT_TRUE(raw.take().empty() && coded.take().empty());
    }
    const auto t0 = Clock::now();
    EXPECT_FALSE(waitset.wait_for(100ms));
    EXPECT_GE(Clock::now() - t0, 90ms);
    // Each stream alone wakes it, long before the timeout.
    for (int stream = 0; stream < 2; ++stream) {
        const auto sent = Clock::now();
        if (stream == 0) {
            ASSERT_TRUE(raw_writer.publish(pattern_frame(1)));
        } else {
            ASSERT_TRUE(coded_writer.publish(std::vector<std::uint8_t>{1, 2, 3}));
        }
        ASSERT_TRUE(waitset.wait_for(5s)) << "stream " << stream;
        EXPECT_LT(Clock::now() - sent, 1s) << "stream " << stream;
        EXPECT_EQ(raw.take().size(), stream == 0 ? 1U : 0U);
        EXPECT_EQ(coded.take().size(), stream == 1 ? 1U : 0U);
    }
    // A second coded reader is a join the writer's total counts, even after it left.
    const std::uint64_t before = coded_writer.readers_matched_total();
    {
        ft::CodedReader second(participant, {ft::Delivery::BestEffort, face});
        ASSERT_TRUE(coded_writer.wait_for_readers(2, 5s));
    }
    EXPECT_GE(coded_writer.readers_matched_total(), before + 1);
}

TEST_F(TransportLoopback, best_effort_reader_matches_reliable_writer) {
    const std::string face = unique_face("besteffort");
    ft::Participant participant(test_domain());
    ft::FapReader reader(participant, {ft::Delivery::BestEffort, face});
    ft::FapWriter writer(participant, face);  // Reliable by default
    ASSERT_TRUE(writer.wait_for_readers(1, 5s));
    ASSERT_TRUE(writer.publish(pattern_frame(5)));
    std::vector<ft::FapSample> got;
    const auto deadline = Clock::now() + 5s;
    while (got.empty() && Clock::now() < deadline) {
        if (reader.wait_for(50ms)) {
            got = reader.take();
        }
    }
    ASSERT_EQ(got.size(), 1U);
    EXPECT_EQ(got[0].frame, pattern_frame(5));
}

// Two trackers with one --face-id merge into one stream. Every reader tells a face
// whose samples come from two live writers at once, once; two faces with a writer each are not.
TEST_F(TransportLoopback, two_writers_of_one_face_are_reported_once_and_two_faces_are_not) {
    const std::string shared = unique_face("shared");
    const std::string a = unique_face("solo-a");
    const std::string b = unique_face("solo-b");
    ft::Participant viewer(test_domain());
    ft::FapReader frames(viewer, {});
    ft::CodedReader coded(viewer, {});
    // Two trackers: a participant each, one face id between them and one of their own.
    ft::Participant first(test_domain());
    ft::Participant second(test_domain());
    ft::FapWriter first_shared(first, shared);
    ft::FapWriter second_shared(second, shared);
    ft::FapWriter first_a(first, a);
    ft::FapWriter second_b(second, b);
    ft::CodedWriter first_coded(first, shared);
    ft::CodedWriter second_coded(second, shared);
    for (const ft::FapWriter* w : {&first_shared, &second_shared, &first_a, &second_b}) {
        ASSERT_TRUE(w->wait_for_readers(1, 5s));
    }
    ASSERT_TRUE(first_coded.wait_for_readers(1, 5s) && second_coded.wait_for_readers(1, 5s));
    for (std::uint32_t n = 0; n < 5; ++n) {
        for (ft::FapWriter* w : {&first_shared, &second_shared, &first_a, &second_b}) {
            ASSERT_TRUE(w->publish(pattern_frame(n)));
        }
        const std::vector<std::uint8_t> payload{1, 2, static_cast<std::uint8_t>(n)};
        ASSERT_TRUE(first_coded.publish(payload) && second_coded.publish(payload));
    }
    std::size_t got = 0;
    std::size_t got_coded = 0;
    const auto deadline = Clock::now() + 5s;
    while ((got < 20 || got_coded < 10) && Clock::now() < deadline) {
        if (frames.wait_for(20ms)) {
            got += frames.take().size();
        }
        if (coded.wait_for(20ms)) {
            got_coded += coded.take().size();
        }
    }
    ASSERT_EQ(got, 20U);
    ASSERT_EQ(got_coded, 10U);
    EXPECT_EQ(frames.faces_with_several_writers(), std::vector<std::string>{shared});
    EXPECT_EQ(coded.faces_with_several_writers(), std::vector<std::string>{shared});
    // Once per face: more frames from both are no news.
    ASSERT_TRUE(first_shared.publish(pattern_frame(9)) && second_shared.publish(pattern_frame(9)));
    for (int i = 0; i < 10 && got < 22; ++i) {
        (void)frames.wait_for(20ms);
        got += frames.take().size();
    }
    EXPECT_EQ(got, 22U);
    EXPECT_TRUE(frames.faces_with_several_writers().empty());
}

// The face description is how a tracker hears of another publisher of its face id: a reader
// created before both descriptions and one created after (transient-local) both report it.
TEST_F(TransportLoopback, two_description_writers_of_one_face_are_reported_to_early_and_late) {
    const std::string shared = unique_face("desc-shared");
    const std::string other = unique_face("desc-other");
    ft::Participant first(test_domain());
    ft::FaceDescriptionReader early(first, {ft::Delivery::Reliable, shared});
    ft::FaceDescriptionWriter first_writer(first);
    first_writer.publish(pattern_description(shared));
    first_writer.publish(pattern_description(other));
    ft::Participant second(test_domain());
    ft::FaceDescriptionWriter second_writer(second);
    second_writer.publish(pattern_description(shared));
    ft::Participant third(test_domain());
    ft::FaceDescriptionReader late(third, {});
    std::vector<std::string> early_seen;
    std::vector<std::string> late_seen;
    const auto deadline = Clock::now() + 5s;
    while ((early_seen.empty() || late_seen.empty()) && Clock::now() < deadline) {
        (void)early.wait_for(20ms);
        (void)early.take();
        (void)late.wait_for(20ms);
        (void)late.take();
        for (auto& f : early.faces_with_several_writers()) {
            early_seen.push_back(f);
        }
        for (auto& f : late.faces_with_several_writers()) {
            late_seen.push_back(f);
        }
    }
    EXPECT_EQ(early_seen, std::vector<std::string>{shared});
    EXPECT_EQ(late_seen, std::vector<std::string>{shared});
}

// A tracker that crashed (kill -9) and was started again, or was stopped and started again, is
// one publisher at a time, not two.
TEST_F(TransportLoopback, a_writer_replaced_after_it_went_away_is_not_reported) {
    const std::string face = unique_face("replaced");
    ft::Participant participant(test_domain());
    ft::FapReader reader(participant, {ft::Delivery::Reliable, face});
    const auto receive_then_lose = [&](const std::function<void()>& end_writer) {
        std::size_t frames = 0;
        const auto deadline = Clock::now() + 5s;
        while (frames < 3 && Clock::now() < deadline) {
            (void)reader.wait_for(20ms);
            frames += reader.take().size();
        }
        EXPECT_GE(frames, 3U);
        end_writer();
        int lost = 0;
        const auto lost_by = Clock::now() + 3s;
        while (lost == 0 && Clock::now() < lost_by) {
            (void)reader.wait_for(20ms);
            (void)reader.take();
            lost += reader.liveliness().lost;
        }
        EXPECT_EQ(lost, 1);
    };
    ChildProcess crashed(FAP_TRANSPORT_PEER,
                         peer_args("publish", face, {"--frames", "0", "--period-ms", "10"}));
    ASSERT_EQ(crashed.read_line(10s), "ready");
    receive_then_lose([&] {
        crashed.kill(SIGKILL);
        (void)crashed.wait(2s);
    });
    auto restarted = std::make_unique<ft::FapWriter>(participant, face);
    for (std::uint32_t n = 0; n < 3; ++n) {
        ASSERT_TRUE(restarted->publish(pattern_frame(n)));
    }
    receive_then_lose([&] { restarted.reset(); });
    ft::FapWriter again(participant, face);
    for (std::uint32_t n = 0; n < 3; ++n) {
        ASSERT_TRUE(again.publish(pattern_frame(n)));
    }
    std::size_t frames = 0;
    for (int i = 0; i < 50 && frames < 3; ++i) {
        (void)reader.wait_for(20ms);
        frames += reader.take().size();
    }
    EXPECT_EQ(frames, 3U);
    EXPECT_TRUE(reader.faces_with_several_writers().empty());
}

TEST_F(TransportLoopback, config_file_and_conflicting_config_in_one_process) {
    // A second domain, configured from the checked-in loopback file.
    const std::uint32_t domain = fap::testing::hold_new_domain();
    ft::Participant from_file(domain,
                              std::filesystem::path(FAP_TEST_DATA) / "cyclonedds_loopback.xml");
    EXPECT_EQ(from_file.config_source(), ft::ConfigSource::ConfigFile);
    ft::Participant same_file(domain,
                              std::filesystem::path(FAP_TEST_DATA) / "cyclonedds_loopback.xml");
    EXPECT_THROW(ft::Participant{domain}, ft::TransportError);  // built-in differs from the file
    ft::Participant builtin(test_domain());
    EXPECT_EQ(builtin.config_source(), ft::ConfigSource::BuiltinLoopback);
}

}  // namespace
