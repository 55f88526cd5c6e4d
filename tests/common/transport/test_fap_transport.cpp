// SPDX-License-Identifier: MIT
// Unit tests: FapFrame / FaceDescription <-> IDL sample conversion, validation, participant config.
#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>

#include "dds_entity.hpp"
#include "fap/error.hpp"
#include "fap/transport/participant.hpp"
#include "frame_pattern.hpp"
#include "sample_conversion.hpp"

namespace {

namespace ft = fap::transport;
namespace detail = fap::transport::detail;
using fap::transport::testing::pattern_description;
using fap::transport::testing::pattern_frame;

TEST(TransportConversion, frame_round_trips_exactly) {
    for (std::uint32_t n = 0; n < 40; ++n) {
        const fap::FapFrame in = pattern_frame(n);
        fapcast_FapStream sample{};
        detail::to_sample("alice", in, sample);
        EXPECT_EQ(detail::face_id_of(sample.face_id), "alice");
        const auto out = detail::from_sample(sample);
        ASSERT_TRUE(out.has_value()) << "frame " << n;
        EXPECT_EQ(*out, in) << "frame " << n;
    }
}

TEST(TransportConversion, mask_bits_map_to_wire_words) {
    fap::FapFrame f;
    f.set(3, 7);
    f.set(64, -1);
    f.set(65, 65);
    f.set(68, 68);
    f.set_viseme({1, 2, 3, true});
    fapcast_FapStream sample{};
    detail::to_sample("a", f, sample);
    EXPECT_EQ(sample.mask_lo, (1ULL << 0) | (1ULL << 2) | (1ULL << 63));
    EXPECT_EQ(sample.mask_hi, 0b1001);
    EXPECT_EQ(sample.values[0], 7);    // FAP 3
    EXPECT_EQ(sample.values[61], -1);  // FAP 64
    EXPECT_EQ(sample.values[65], 68);  // FAP 68
    EXPECT_EQ(sample.fap1.select2, 2);
    EXPECT_TRUE(sample.fap1.viseme_def);
}

TEST(TransportConversion, extreme_values_survive) {
    fap::FapFrame f;
    f.set(48, std::numeric_limits<std::int32_t>::min());
    f.set(49, std::numeric_limits<std::int32_t>::max());
    f.set(50, 60000);
    f.timestamp_ns = std::numeric_limits<std::int64_t>::max();
    f.frame_number = std::numeric_limits<std::uint32_t>::max();
    fapcast_FapStream sample{};
    detail::to_sample("a", f, sample);
    EXPECT_EQ(detail::from_sample(sample), f);
}

TEST(TransportConversion, rejects_mask_bits_beyond_fap_68) {
    fapcast_FapStream sample{};
    detail::to_sample("a", pattern_frame(3), sample);
    sample.mask_hi = 0x10;
    EXPECT_FALSE(detail::from_sample(sample).has_value());
}

TEST(TransportConversion, zeroes_values_of_unmasked_faps) {
    fapcast_FapStream sample{};
    detail::to_sample("a", fap::FapFrame{}, sample);
    sample.values[10] = 99;  // FAP 13, mask bit clear
    const auto out = detail::from_sample(sample);
    ASSERT_TRUE(out.has_value());
    EXPECT_EQ(out->value(13), 0);
    EXPECT_EQ(*out, fap::FapFrame{});
}

void expect_same(const ft::FaceDescription& a, const ft::FaceDescription& b) {
    EXPECT_EQ(a.face_id, b.face_id);
    EXPECT_EQ(a.display_name, b.display_name);
    EXPECT_EQ(a.fps, b.fps);
    EXPECT_EQ(a.fapu.irisd0, b.fapu.irisd0);
    EXPECT_EQ(a.fapu.es0, b.fapu.es0);
    EXPECT_EQ(a.fapu.ens0, b.fapu.ens0);
    EXPECT_EQ(a.fapu.mns0, b.fapu.mns0);
    EXPECT_EQ(a.fapu.mw0, b.fapu.mw0);
    EXPECT_EQ(a.neutral.count(), b.neutral.count());
    for (const auto& info : fap::feature_points()) {
        EXPECT_EQ(a.neutral.get(info.id), b.neutral.get(info.id)) << info.id.str();
    }
}

TEST(TransportConversion, description_round_trips) {
    const auto in = pattern_description("bob");
    fapcast_FaceDescription sample{};
    std::vector<fapcast_NeutralPoint> points;
    detail::to_sample(in, sample, points);
    EXPECT_EQ(sample.neutral._length, 5U);
    expect_same(detail::from_sample(sample), in);
}

TEST(TransportConversion, description_with_all_84_points_round_trips) {
    auto in = pattern_description("full");
    double k = 0;
    for (const auto& info : fap::feature_points()) {
        in.neutral.set(info.id, {k, -k, k * 0.5});
        k += 1.25;
    }
    fapcast_FaceDescription sample{};
    std::vector<fapcast_NeutralPoint> points;
    detail::to_sample(in, sample, points);
    EXPECT_EQ(sample.neutral._length, 84U);
    expect_same(detail::from_sample(sample), in);
}

TEST(TransportConversion, malformed_descriptions_name_the_field) {
    const auto good = pattern_description("carol");
    fapcast_FaceDescription sample{};
    std::vector<fapcast_NeutralPoint> points;
    detail::to_sample(good, sample, points);

    auto bad_point = points;
    bad_point[0].fp_group = 42;
    sample.neutral._buffer = bad_point.data();
    try {
        (void)detail::from_sample(sample);
        FAIL() << "expected InputError";
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("42."), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("carol"), std::string::npos) << e.what();
    }

    auto twice = points;
    twice[1] = twice[0];
    sample.neutral._buffer = twice.data();
    EXPECT_THROW((void)detail::from_sample(sample), fap::InputError);

    sample.neutral._buffer = points.data();
    sample.fps = 0;
    EXPECT_THROW((void)detail::from_sample(sample), fap::InputError);
    sample.fps = 25;
    sample.mw0 = -1;
    EXPECT_THROW((void)detail::from_sample(sample), fap::InputError);
}

TEST(TransportValidation, face_ids) {
    EXPECT_NO_THROW(detail::validate_face_id("tracker-1.alice_2", "face"));
    EXPECT_THROW(detail::validate_face_id("", "face"), fap::InputError);
    EXPECT_THROW(detail::validate_face_id("has space", "face"), fap::InputError);
    EXPECT_THROW(detail::validate_face_id(std::string(65, 'x'), "face"), fap::InputError);
    EXPECT_NO_THROW(detail::validate_face_id(std::string(64, 'x'), "face"));
}

TEST(TransportValidation, description_fields) {
    auto d = pattern_description("dave");
    EXPECT_NO_THROW(detail::validate(d));
    d.display_name = std::string(300, 'n');
    EXPECT_THROW(detail::validate(d), fap::InputError);
    d = pattern_description("dave");
    d.fapu = {};
    EXPECT_THROW(detail::validate(d), fap::InputError);
    d = pattern_description("dave");
    d.fps = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(detail::validate(d), fap::InputError);
}

// Another vendor's writer offers whatever lease it likes (Fast DDS: infinite by default), and a
// reader's requested lease shorter than the offer refuses the match; so every reader requests an
// infinite lease, and every writer offers AUTOMATIC 500 ms (docs/wire.md).
TEST(TransportQos, readers_accept_any_liveliness_and_writers_offer_500_ms) {
    const auto lease_of = [](const detail::Qos& qos) {
        dds_liveliness_kind_t kind{};
        dds_duration_t lease = 0;
        EXPECT_TRUE(dds_qget_liveliness(qos.get(), &kind, &lease));
        EXPECT_EQ(kind, DDS_LIVELINESS_AUTOMATIC);
        return lease;
    };
    for (const auto delivery : {ft::Delivery::Reliable, ft::Delivery::BestEffort}) {
        dds_liveliness_kind_t kind{};
        dds_duration_t lease = 0;
        // Unset is the DDS default: AUTOMATIC, infinite.
        if (dds_qget_liveliness(detail::stream_reader_qos(delivery).get(), &kind, &lease)) {
            EXPECT_EQ(kind, DDS_LIVELINESS_AUTOMATIC);
            EXPECT_EQ(lease, DDS_INFINITY);
        }
        EXPECT_EQ(lease_of(detail::stream_writer_qos({delivery})), DDS_MSECS(500));
    }
    EXPECT_EQ(lease_of(detail::description_reader_qos()), DDS_INFINITY);
    EXPECT_EQ(lease_of(detail::description_qos()), DDS_MSECS(500));
}

TEST(TransportParticipant, default_config_is_loopback_unicast) {
    const std::string& xml = ft::default_loopback_config();
    EXPECT_NE(xml.find("<NetworkInterface name=\"lo\"/>"), std::string::npos);
    EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
    EXPECT_NE(xml.find("<Peer address=\"127.0.0.1\"/>"), std::string::npos);
    EXPECT_NE(xml.find("<MaxAutoParticipantIndex>99</MaxAutoParticipantIndex>"), std::string::npos);
}

TEST(TransportParticipant, bad_inputs_are_input_errors) {
    EXPECT_THROW(ft::Participant{231}, fap::InputError);
    try {
        ft::Participant p(0, std::filesystem::path("/nonexistent/cyclone.xml"));
        FAIL() << "expected InputError";
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/cyclone.xml"), std::string::npos);
    }
}

TEST(TransportParticipant, dds_errors_become_transport_errors) {
    try {
        detail::check(DDS_RETCODE_BAD_PARAMETER, "dds_frobnicate");
        FAIL() << "expected TransportError";
    } catch (const ft::TransportError& e) {
        EXPECT_EQ(e.return_code(), DDS_RETCODE_BAD_PARAMETER);
        EXPECT_NE(std::string(e.what()).find("dds_frobnicate: "), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("Bad Parameter"), std::string::npos) << e.what();
    }
    EXPECT_EQ(detail::check(3, "ok"), 3);
}

}  // namespace
