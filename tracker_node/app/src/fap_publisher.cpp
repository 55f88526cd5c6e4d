// SPDX-License-Identifier: MIT
// FapPublisher on top of fap_transport; no dds_* type appears here.
#include "fap_publisher.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <variant>

#include "fap/error.hpp"
#include "fap/transport/transport.hpp"

namespace tracker::app {
namespace {

// Our own description and any other publisher's of our face id.
fap::transport::FaceDescriptionReader watch_face_id(fap::transport::Participant& participant,
                                                    const std::string& face_id) {
    try {
        return fap::transport::FaceDescriptionReader(participant,
                                                     {fap::transport::Delivery::Reliable, face_id});
    } catch (const fap::transport::TransportError& e) {
        if (!participant.secure()) {
            throw;
        }
        throw fap::InputError(std::string(e.what()) +
                              " (--secure: the tracker's permissions must also allow subscribing "
                              "to fapcast_FaceDescription; scripts/make_security.sh grants it)");
    }
}

/// The coded wire: the sender's encoder in front of a CodedWriter.
struct CodedWire {
    fap::transport::CodedWriter writer;
    fap::CodedStreamSender sender;

    bool publish(const fap::FapFrame& frame) {
        sender.note_readers_matched(writer.readers_matched_total());
        if (writer.publish(sender.encode(frame))) {
            return true;
        }
        sender.request_intra();  // the readers see a gap in the packet numbers and wait for one
        return false;
    }
};

using Frames = std::variant<fap::transport::FapWriter, CodedWire>;

const fap::transport::FapWriter& stream_writer(const fap::transport::FapWriter& w) { return w; }
const fap::transport::CodedWriter& stream_writer(const CodedWire& w) { return w.writer; }

Frames make_frames(fap::transport::Participant& participant, const std::string& face_id,
                   const std::optional<fap::CodecConfig>& coded) {
    if (coded) {
        return CodedWire{fap::transport::CodedWriter(participant, face_id),
                         fap::CodedStreamSender(*coded)};
    }
    return fap::transport::FapWriter(participant, face_id);
}

}  // namespace

struct FapPublisher::Impl {
    std::string own_face_id;
    fap::transport::Participant participant;
    fap::transport::FaceDescriptionWriter description;
    Frames frames;
    // Transient-local: a publisher of our face id started before us is heard of at once.
    fap::transport::FaceDescriptionReader own_face;

    Impl(std::uint32_t domain, const std::optional<std::filesystem::path>& config,
         const std::optional<std::filesystem::path>& secure, const std::string& face_id,
         const std::optional<fap::CodecConfig>& coded)
        : own_face_id(face_id),
          participant(domain, config, secure),
          description(participant),
          frames(make_frames(participant, face_id, coded)),
          own_face(watch_face_id(participant, face_id)) {}

    [[nodiscard]] int matched() const {
        return std::visit([](const auto& w) { return stream_writer(w).matched_readers(); }, frames);
    }
    /// `count` readers of the stream, and as many of the description besides our own: the
    /// description is transient-local, so a reader that matches only after a short run's writer
    /// has gone never gets it (the frames it already holds).
    [[nodiscard]] bool wait_for_readers(int count, std::chrono::milliseconds timeout) const {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        const bool stream = std::visit(
                [&](const auto& w) { return stream_writer(w).wait_for_readers(count, timeout); },
                frames);
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                deadline - std::chrono::steady_clock::now());
        return stream && description.wait_for_readers(count + 1,
                                                      std::max(left, std::chrono::milliseconds(0)));
    }
};

FapPublisher::FapPublisher(std::uint32_t domain, const std::filesystem::path& dds_config,
                           const std::filesystem::path& secure_dir, const std::string& face_id,
                           const fap::Fapu& fapu, const fap::FeaturePointSet& neutral, double fps,
                           std::optional<fap::CodecConfig> coded, int wait_readers,
                           const fap::program::Log& log) {
    std::optional<std::filesystem::path> config;
    if (!dds_config.empty()) {
        config = dds_config;
    }
    std::optional<std::filesystem::path> secure;
    if (!secure_dir.empty()) {
        secure = secure_dir;
    }
    if (coded) {
        coded->frame_interval_ns = std::llround(1e9 / fps);
    }
    impl_ = std::make_unique<Impl>(domain, config, secure, face_id, coded);
    const auto source = impl_->participant.config_source();
    FAP_LOG(log, Info,
            "DDS domain " << domain << ", config "
                          << (source == fap::transport::ConfigSource::BuiltinLoopback
                                      ? "built-in loopback-only"
                              : source == fap::transport::ConfigSource::ConfigFile
                                      ? "file '" + dds_config.string() + "'"
                                      : std::string("CYCLONEDDS_URI"))
                          << (secure ? ", DDS Security on (--secure '" + secure_dir.string() + "')"
                                     : std::string(", DDS Security off"))
                          << (coded ? ", coded wire (fap_quant " +
                                              std::to_string(coded->fap_quant) +
                                              ", an intra packet every " +
                                              std::to_string(coded->intra_period) + " frames)"
                                    : std::string(", raw wire")));
    fap::transport::FaceDescription d;
    d.face_id = face_id;
    d.display_name = "tracker_node " + face_id;
    d.fapu = fapu;
    d.neutral = neutral;
    d.fps = fps;
    impl_->description.publish(d);
    if (wait_readers > 0) {
        FAP_LOG(log, Info,
                "waiting up to 10 s for " << wait_readers
                                          << " reader(s) of the stream and its description");
        if (!impl_->wait_for_readers(wait_readers, std::chrono::seconds(10))) {
            FAP_LOG(log, Warn,
                    "only " << impl_->matched() << " of " << wait_readers << " stream readers (and "
                            << impl_->description.matched_readers() - 1
                            << " description readers) matched after 10 s; going on");
        }
    }
}

FapPublisher::~FapPublisher() = default;

void FapPublisher::check_secure_dir(const std::filesystem::path& secure_dir) {
    (void)fap::transport::security_files(secure_dir);
}

bool FapPublisher::publish(const fap::FapFrame& frame) {
    if (auto* coded = std::get_if<CodedWire>(&impl_->frames)) {
        return coded->publish(frame);
    }
    return std::get<fap::transport::FapWriter>(impl_->frames).publish(frame);
}

int FapPublisher::matched_readers() const { return impl_->matched(); }

std::optional<fap::CodedStreamSender::Counts> FapPublisher::coded_counts() const {
    if (const auto* coded = std::get_if<CodedWire>(&impl_->frames)) {
        return coded->sender.counts();
    }
    return std::nullopt;
}

bool FapPublisher::warn_if_face_id_shared(const fap::program::Log& log) {
    for (;;) {
        try {
            (void)impl_->own_face.take();  // only who sent them matters here
            break;
        } catch (const fap::InputError&) {
            // A malformed description of our face id is not ours either: its writer counts.
        }
    }
    // Our writer and another: the reader reports the face once.
    if (impl_->own_face.faces_with_several_writers().empty()) {
        return false;
    }
    FAP_LOG(log, Warn,
            "another publisher is sending face '"
                    << impl_->own_face_id
                    << "' too: players merge the two streams into one face "
                       "(give each tracker its own --face-id)");
    return true;
}

}  // namespace tracker::app
