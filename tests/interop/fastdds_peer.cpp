// SPDX-License-Identifier: MIT
// Another vendor's DDS on fapcast's topics: an eProsima Fast DDS 2.x program built from
// idl/fapcast.idl by fastddsgen, with no Cyclone code in it. It reads what tracker_node
// publishes (raw or coded, the latter decoded with fap_core's decoder), publishes frames a
// player records, and watches a face as a late joiner until its writer's liveliness ends.
//
//   fastdds_peer read  --domain D --face F --wire raw|coded --frames N --out OUT.fap [--timeout S]
//   fastdds_peer write --domain D --face F --input IN.fap [--wire raw|coded] [--drop A-B]
//                      [--fps DESCRIBED] [--timeout S]
//   fastdds_peer watch --domain D --face F [--timeout S]
// Every mode takes --profile XML (the Fast DDS participant profile; loopback only). It prints
// "subscribed" / "matched" lines while it runs and one JSON object as its last line.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "fap/fap_file.hpp"
#include "fap/latency.hpp"
#include "fap/loss_recovery.hpp"
#include "fapcastPubSubTypes.h"

namespace {
namespace dds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// The topic names of fap/transport/qos.hpp, written down in docs/wire.md.
constexpr const char* kFapStreamTopic = "fapcast_FapStream";
constexpr const char* kCodedStreamTopic = "fapcast_CodedStream";
constexpr const char* kFaceDescriptionTopic = "fapcast_FaceDescription";
constexpr int kNumFaps = 68;
constexpr int kFirstWireFap = 3;  // values[0] is FAP 3

struct Options {
    std::string mode;
    std::string profile;
    int domain = 0;
    std::string face;
    std::string wire = "raw";
    std::size_t frames = 0;
    std::string out;
    std::string input;
    std::optional<double> fps;
    std::optional<std::pair<std::uint32_t, std::uint32_t>> drop;  // packet numbers not sent
    double timeout_s = 20;
};

Options parse(int argc, char** argv) {
    if (argc < 2) {
        throw std::invalid_argument("expected a mode: read, write or watch");
    }
    Options o;
    o.mode = argv[1];
    for (int i = 2; i < argc; ++i) {
        const std::string flag = argv[i];
        if (i + 1 >= argc) {
            throw std::invalid_argument(flag + ": expected a value");
        }
        const std::string value = argv[++i];
        if (flag == "--profile") {
            o.profile = value;
        } else if (flag == "--domain") {
            o.domain = std::stoi(value);
        } else if (flag == "--face") {
            o.face = value;
        } else if (flag == "--wire") {
            o.wire = value;
        } else if (flag == "--frames") {
            o.frames = std::stoul(value);
        } else if (flag == "--out") {
            o.out = value;
        } else if (flag == "--input") {
            o.input = value;
        } else if (flag == "--drop") {
            const auto dash = value.find('-');
            o.drop = {static_cast<std::uint32_t>(std::stoul(value.substr(0, dash))),
                      static_cast<std::uint32_t>(std::stoul(value.substr(dash + 1)))};
        } else if (flag == "--fps") {
            o.fps = std::stod(value);
        } else if (flag == "--timeout") {
            o.timeout_s = std::stod(value);
        } else {
            throw std::invalid_argument("unknown flag " + flag);
        }
    }
    if (o.profile.empty() || o.face.empty()) {
        throw std::invalid_argument("--profile and --face are required");
    }
    return o;
}

void say(const std::string& line) {
    std::cout << line << std::endl;  // flushed: the test reads it while we run
}

// One participant of the profile, with its topics; everything is deleted with it.
class Peer {
public:
    explicit Peer(const Options& o) {
        auto* factory = dds::DomainParticipantFactory::get_instance();
        if (factory->load_XML_profiles_file(o.profile) != ReturnCode_t::RETCODE_OK) {
            throw std::runtime_error("cannot load Fast DDS profile " + o.profile);
        }
        participant_ = factory->create_participant_with_profile(o.domain, "fapcast_loopback");
        if (participant_ == nullptr) {
            throw std::runtime_error("create_participant_with_profile failed");
        }
        publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
        subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    }
    ~Peer() {
        participant_->delete_contained_entities();
        dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
    Peer(const Peer&) = delete;
    Peer& operator=(const Peer&) = delete;

    dds::Topic* topic(const char* name, dds::TopicDataType* type) {
        dds::TypeSupport support(type);
        support.register_type(participant_);
        dds::Topic* t =
                participant_->create_topic(name, support.get_type_name(), dds::TOPIC_QOS_DEFAULT);
        if (t == nullptr) {
            throw std::runtime_error(std::string("create_topic ") + name);
        }
        return t;
    }

    // RELIABLE + KEEP_ALL, durability as asked; nothing else set (Fast DDS's defaults).
    // With `lease`, the reader tracks its writers' liveliness: Fast DDS only does for a reader
    // whose requested lease is finite (and it must not be below fapcast's offered 500 ms).
    dds::DataReader* reader(dds::Topic* t, dds::DurabilityQosPolicyKind durability,
                            std::optional<eprosima::fastrtps::Duration_t> lease = std::nullopt) {
        dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
        qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
        qos.history().kind = dds::KEEP_ALL_HISTORY_QOS;
        qos.durability().kind = durability;
        if (lease) {
            qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
            qos.liveliness().lease_duration = *lease;
        }
        dds::DataReader* r = subscriber_->create_datareader(t, qos);
        if (r == nullptr) {
            throw std::runtime_error("create_datareader " + t->get_name());
        }
        return r;
    }

    // Fast DDS's default writer QoS (RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1, AUTOMATIC
    // liveliness with an infinite lease), with KEEP_ALL where every sample must arrive.
    dds::DataWriter* writer(dds::Topic* t, bool keep_all) {
        dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
        if (keep_all) {
            qos.history().kind = dds::KEEP_ALL_HISTORY_QOS;
        }
        // Fast DDS heartbeats every 3 s by default, and a Cyclone reader that matched us after our
        // first heartbeat asks for nothing until the next one (docs/wire.md): 100 ms, as Cyclone's.
        qos.reliable_writer_qos().times.heartbeatPeriod =
                eprosima::fastrtps::Duration_t(0, 100'000'000);
        dds::DataWriter* w = publisher_->create_datawriter(t, qos);
        if (w == nullptr) {
            throw std::runtime_error("create_datawriter " + t->get_name());
        }
        return w;
    }

private:
    dds::DomainParticipant* participant_ = nullptr;
    dds::Publisher* publisher_ = nullptr;
    dds::Subscriber* subscriber_ = nullptr;
};

fap::FapFrame to_frame(const fapcast::FapStream& s) {
    fap::FapFrame f;
    f.frame_number = s.frame_number();
    f.timestamp_ns = s.timestamp_ns();
    for (int bit = 0; bit < kNumFaps; ++bit) {
        const bool set = bit < 64 ? ((s.mask_lo() >> bit) & 1U) != 0U
                                  : ((s.mask_hi() >> (bit - 64)) & 1U) != 0U;
        f.mask.set(static_cast<std::size_t>(bit), set);
    }
    for (int k = 0; k < kNumFaps - 2; ++k) {
        const auto i = static_cast<std::size_t>(k + kFirstWireFap - 1);
        f.values[i] = f.mask.test(i) ? s.values()[static_cast<std::size_t>(k)] : 0;
    }
    f.viseme = {s.fap1().select1(), s.fap1().select2(), s.fap1().blend(), s.fap1().viseme_def()};
    f.expression = {s.fap2().select1(),    s.fap2().intensity1(), s.fap2().select2(),
                    s.fap2().intensity2(), s.fap2().init_face(),  s.fap2().expression_def()};
    return f;
}

fapcast::FapStream to_sample(const std::string& face, const fap::FapFrame& f) {
    fapcast::FapStream s;
    s.face_id(face);
    s.frame_number(f.frame_number);
    s.timestamp_ns(f.timestamp_ns);
    std::uint64_t lo = 0;
    std::uint8_t hi = 0;
    for (int bit = 0; bit < kNumFaps; ++bit) {
        if (f.mask.test(static_cast<std::size_t>(bit))) {
            if (bit < 64) {
                lo |= std::uint64_t{1} << bit;
            } else {
                hi = static_cast<std::uint8_t>(hi | (1U << (bit - 64)));
            }
        }
    }
    s.mask_lo(lo);
    s.mask_hi(hi);
    for (int k = 0; k < kNumFaps - 2; ++k) {
        s.values()[static_cast<std::size_t>(k)] =
                f.values[static_cast<std::size_t>(k + kFirstWireFap - 1)];
    }
    s.fap1().select1(f.viseme.select1);
    s.fap1().select2(f.viseme.select2);
    s.fap1().blend(f.viseme.blend);
    s.fap1().viseme_def(f.viseme.def);
    s.fap2().select1(f.expression.select1);
    s.fap2().intensity1(f.expression.intensity1);
    s.fap2().select2(f.expression.select2);
    s.fap2().intensity2(f.expression.intensity2);
    s.fap2().init_face(f.expression.init_face);
    s.fap2().expression_def(f.expression.def);
    return s;
}

std::string description_json(const fapcast::FaceDescription& d) {
    std::ostringstream out;
    out.precision(17);
    out << "{\"face_id\":\"" << d.face_id().to_string() << "\",\"display_name\":\""
        << d.display_name().to_string() << "\",\"fps\":" << d.fps() << ",\"irisd0\":" << d.irisd0()
        << ",\"es0\":" << d.es0() << ",\"ens0\":" << d.ens0() << ",\"mns0\":" << d.mns0()
        << ",\"mw0\":" << d.mw0() << ",\"neutral_points\":" << d.neutral().size() << "}";
    return out.str();
}

// The newest description of `face`, if one has arrived.
std::optional<fapcast::FaceDescription> take_description(dds::DataReader* r,
                                                         const std::string& face) {
    std::optional<fapcast::FaceDescription> found;
    fapcast::FaceDescription d;
    dds::SampleInfo info;
    while (r->take_next_sample(&d, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data && d.face_id().to_string() == face) {
            found = d;
        }
    }
    return found;
}

double median(std::vector<double> v) {
    if (v.empty()) {
        return -1;
    }
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

int run_read(const Options& o) {
    Peer peer(o);
    const bool coded = o.wire == "coded";
    dds::Topic* description_topic =
            peer.topic(kFaceDescriptionTopic, new fapcast::FaceDescriptionPubSubType());
    dds::Topic* stream_topic =
            coded ? peer.topic(kCodedStreamTopic, new fapcast::CodedStreamPubSubType())
                  : peer.topic(kFapStreamTopic, new fapcast::FapStreamPubSubType());
    dds::DataReader* descriptions =
            peer.reader(description_topic, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
    dds::DataReader* stream = peer.reader(stream_topic, dds::VOLATILE_DURABILITY_QOS);
    say("subscribed");

    fap::FapAnimation got;
    got.name = o.face;
    std::optional<fapcast::FaceDescription> description;
    fap::CodedStreamReceiver receiver;
    std::vector<double> latency_ms;
    std::uint64_t samples = 0;
    const auto deadline = Clock::now() + std::chrono::duration<double>(o.timeout_s);
    while (got.frames.size() < o.frames && Clock::now() < deadline) {
        (void)stream->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100'000'000));
        if (auto d = take_description(descriptions, o.face)) {
            description = d;
        }
        dds::SampleInfo info;
        if (coded) {
            fapcast::CodedStream s;
            while (stream->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
                if (!info.valid_data || s.face_id().to_string() != o.face) {
                    continue;
                }
                ++samples;
                if (auto frame = receiver.receive(s.sequence_number(), s.payload())) {
                    if (auto ms = fap::ms_since_source(frame->timestamp_ns)) {
                        latency_ms.push_back(*ms);
                    }
                    got.frames.push_back(*frame);
                }
            }
        } else {
            fapcast::FapStream s;
            while (stream->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
                if (!info.valid_data || s.face_id().to_string() != o.face) {
                    continue;
                }
                ++samples;
                const fap::FapFrame frame = to_frame(s);
                if (auto ms = fap::ms_since_source(frame.timestamp_ns)) {
                    latency_ms.push_back(*ms);
                }
                got.frames.push_back(frame);
            }
        }
    }
    if (auto d = take_description(descriptions, o.face)) {
        description = d;
    }
    if (description) {
        got.fps = description->fps();
    }
    if (!o.out.empty()) {
        fap::write_fap_file(o.out, got);
    }
    const auto& c = receiver.counts();
    std::ostringstream json;
    json << "{\"wire\":\"" << o.wire << "\",\"samples\":" << samples
         << ",\"frames\":" << got.frames.size() << ",\"lost\":" << c.lost
         << ",\"skipped\":" << c.skipped << ",\"corrupt\":" << c.corrupt
         << ",\"latency_ms_median\":" << median(latency_ms)
         << ",\"latency_count\":" << latency_ms.size() << ",\"description\":"
         << (description ? description_json(*description) : std::string("null")) << "}";
    say(json.str());
    return got.frames.size() == o.frames ? 0 : 1;
}

int run_write(const Options& o) {
    const fap::FapAnimation anim = fap::read_fap_file(o.input);
    Peer peer(o);
    dds::Topic* description_topic =
            peer.topic(kFaceDescriptionTopic, new fapcast::FaceDescriptionPubSubType());
    const bool coded = o.wire == "coded";
    dds::Topic* stream_topic =
            coded ? peer.topic(kCodedStreamTopic, new fapcast::CodedStreamPubSubType())
                  : peer.topic(kFapStreamTopic, new fapcast::FapStreamPubSubType());
    dds::DataWriter* description = peer.writer(description_topic, false);
    dds::DataWriter* stream = peer.writer(stream_topic, true);

    fapcast::FaceDescription d;
    d.face_id(o.face);
    d.display_name("Fast DDS " + o.face);
    // Any positive FAPU distances (model units) do here.
    d.irisd0(1.0);
    d.es0(3.0);
    d.ens0(2.0);
    d.mns0(1.5);
    d.mw0(2.5);
    d.fps(o.fps.value_or(anim.fps));
    description->write(&d);

    // A reader that has matched us (Fast DDS's view) may not have matched our writer yet (its
    // view), and then drops what we send: wait until it has acknowledged the description.
    const auto deadline = Clock::now() + std::chrono::duration<double>(o.timeout_s);
    dds::PublicationMatchedStatus matched;
    dds::PublicationMatchedStatus description_matched;
    for (;;) {
        stream->get_publication_matched_status(matched);
        description->get_publication_matched_status(description_matched);
        if ((matched.current_count > 0 && description_matched.current_count > 0) ||
            Clock::now() >= deadline) {
            break;
        }
        std::this_thread::sleep_for(10ms);
    }
    if (matched.current_count == 0 || description_matched.current_count == 0) {
        say("{\"error\":\"no reader matched the FapStream and FaceDescription writers\"}");
        return 1;
    }
    const auto t0 = Clock::now();
    const ReturnCode_t description_acked =
            description->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
    const double description_ack_ms =
            std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    say("matched");
    std::size_t written = 0;
    // Coded: fapcast's encoder (fap_quant 1, an intra packet every 25), and a sequence number
    // per packet, as fapcast's writer numbers them; packets --drop-first..--drop-last are never
    // sent but use their numbers (a gap the reader must notice).
    fap::CodecConfig config;
    config.frame_interval_ns = std::llround(1e9 / anim.fps);
    fap::CodedStreamSender sender(config);
    std::uint32_t sequence = 0;
    for (const auto& frame : anim.frames) {
        fap::FapFrame f = frame;
        f.timestamp_ns = fap::source_time_now_ns();
        bool sent = false;
        if (coded) {
            fapcast::CodedStream s;
            s.face_id(o.face);
            s.sequence_number(sequence);
            s.payload(sender.encode(f));
            const bool dropped = o.drop && sequence >= o.drop->first && sequence <= o.drop->second;
            sent = !dropped && stream->write(&s);
            ++sequence;
        } else {
            fapcast::FapStream s = to_sample(o.face, f);
            sent = stream->write(&s);
        }
        written += sent ? 1 : 0;
        std::this_thread::sleep_for(2ms);
    }
    // Until the reader has acknowledged every frame, or has gone (a player that recorded its
    // --frames exits at once).
    const auto t1 = Clock::now();
    ReturnCode_t stream_acked = ReturnCode_t::RETCODE_TIMEOUT;
    while (Clock::now() - t1 < 10s) {
        stream_acked =
                stream->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 50'000'000));
        stream->get_publication_matched_status(matched);
        if (stream_acked == ReturnCode_t::RETCODE_OK || matched.current_count == 0) {
            break;
        }
    }
    const bool acked = stream_acked == ReturnCode_t::RETCODE_OK &&
                       description_acked == ReturnCode_t::RETCODE_OK;
    std::ostringstream json;
    json << "{\"written\":" << written << ",\"acked\":" << (acked ? "true" : "false")
         << ",\"description_ack_rc\":" << description_acked()
         << ",\"description_ack_ms\":" << description_ack_ms
         << ",\"stream_ack_rc\":" << stream_acked() << ",\"readers_left\":" << matched.current_count
         << ",\"stream_ack_ms\":"
         << std::chrono::duration<double, std::milli>(Clock::now() - t1).count() << "}";
    say(json.str());
    const std::size_t expected =
            anim.frames.size() - (o.drop ? o.drop->second - o.drop->first + 1 : 0);
    return written == expected && acked ? 0 : 1;
}

int run_watch(const Options& o) {
    Peer peer(o);
    dds::Topic* description_topic =
            peer.topic(kFaceDescriptionTopic, new fapcast::FaceDescriptionPubSubType());
    dds::Topic* coded_topic = peer.topic(kCodedStreamTopic, new fapcast::CodedStreamPubSubType());
    const auto created = Clock::now();
    dds::DataReader* descriptions =
            peer.reader(description_topic, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
    dds::DataReader* stream = peer.reader(coded_topic, dds::VOLATILE_DURABILITY_QOS,
                                          eprosima::fastrtps::Duration_t(0, 500'000'000));
    say("subscribed");
    const auto deadline = created + std::chrono::duration<double>(o.timeout_s);
    std::optional<fapcast::FaceDescription> description;
    double description_ms = -1;
    while (!description && Clock::now() < deadline) {
        (void)descriptions->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50'000'000));
        description = take_description(descriptions, o.face);
        description_ms = std::chrono::duration<double, std::milli>(Clock::now() - created).count();
    }
    if (!description) {
        say("{\"error\":\"no face description\"}");
        return 1;
    }
    say("description " + description_json(*description));
    // The tracker's stream writer: alive once matched, then lost when its lease expires.
    dds::LivelinessChangedStatus status;
    bool alive = false;
    std::int64_t lost_at_ns = 0;
    while (Clock::now() < deadline) {
        fapcast::CodedStream s;
        dds::SampleInfo info;
        while (stream->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
        }
        stream->get_liveliness_changed_status(status);
        if (!alive && status.alive_count > 0) {
            alive = true;
            say("alive");
        } else if (alive && status.alive_count == 0) {
            lost_at_ns = fap::source_time_now_ns();
            break;
        }
        std::this_thread::sleep_for(2ms);
    }
    std::ostringstream json;
    json << "{\"description_ms\":" << description_ms
         << ",\"description\":" << description_json(*description)
         << ",\"lost_at_ns\":" << lost_at_ns << ",\"not_alive_count\":" << status.not_alive_count
         << "}";
    say(json.str());
    return lost_at_ns != 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const Options o = parse(argc, argv);
        if (o.mode == "read") {
            return run_read(o);
        }
        if (o.mode == "write") {
            return run_write(o);
        }
        if (o.mode == "watch") {
            return run_watch(o);
        }
        throw std::invalid_argument("unknown mode " + o.mode);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fastdds_peer: error: %s\n", e.what());
        return 2;
    }
}
