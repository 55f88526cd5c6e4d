// SPDX-License-Identifier: MIT
// FapPublisher on top of fap_transport; no dds_* type appears here.
#include "node/fap_publisher.hpp"

#include <chrono>
#include <optional>

#include "fap/error.hpp"
#include "fap/transport/transport.hpp"

namespace tracker::node {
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

}  // namespace

struct FapPublisher::Impl {
    fap::transport::Participant participant;
    fap::transport::FaceDescriptionWriter description;
    fap::transport::FapWriter frames;
    // Transient-local: a publisher of our face id started before us is heard of at once.
    fap::transport::FaceDescriptionReader own_face;

    Impl(std::uint32_t domain, const std::optional<std::filesystem::path>& config,
         const std::optional<std::filesystem::path>& secure, const std::string& face_id)
        : participant(domain, config, secure),
          description(participant),
          frames(participant, face_id),
          own_face(watch_face_id(participant, face_id)) {}
};

FapPublisher::FapPublisher(std::uint32_t domain, const std::filesystem::path& dds_config,
                           const std::filesystem::path& secure_dir, const std::string& face_id,
                           const fap::Fapu& fapu, const fap::FeaturePointSet& neutral, double fps,
                           int wait_readers, const fap::node::Log& log) {
    std::optional<std::filesystem::path> config;
    if (!dds_config.empty()) {
        config = dds_config;
    }
    std::optional<std::filesystem::path> secure;
    if (!secure_dir.empty()) {
        secure = secure_dir;
    }
    impl_ = std::make_unique<Impl>(domain, config, secure, face_id);
    const auto source = impl_->participant.config_source();
    FAP_NODE_LOG(
            log, Info,
            "DDS domain " << domain << ", config "
                          << (source == fap::transport::ConfigSource::BuiltinLoopback
                                      ? "built-in loopback-only"
                              : source == fap::transport::ConfigSource::ConfigFile
                                      ? "file '" + dds_config.string() + "'"
                                      : std::string("CYCLONEDDS_URI"))
                          << (secure ? ", DDS Security on (--secure '" + secure_dir.string() + "')"
                                     : std::string(", DDS Security off")));
    fap::transport::FaceDescription d;
    d.face_id = face_id;
    d.display_name = "tracker_node " + face_id;
    d.fapu = fapu;
    d.neutral = neutral;
    d.fps = fps;
    impl_->description.publish(d);
    if (wait_readers > 0) {
        FAP_NODE_LOG(log, Info, "waiting up to 10 s for " << wait_readers << " FAP reader(s)");
        if (!impl_->frames.wait_for_readers(wait_readers, std::chrono::seconds(10))) {
            FAP_NODE_LOG(log, Warn,
                         "only " << impl_->frames.matched_readers() << " of " << wait_readers
                                 << " FAP readers matched after 10 s; going on");
        }
    }
}

FapPublisher::~FapPublisher() = default;

void FapPublisher::check_secure_dir(const std::filesystem::path& secure_dir) {
    (void)fap::transport::security_files(secure_dir);
}

bool FapPublisher::publish(const fap::FapFrame& frame) { return impl_->frames.publish(frame); }

int FapPublisher::matched_readers() const { return impl_->frames.matched_readers(); }

bool FapPublisher::another_publisher_of_face_id() {
    for (;;) {
        try {
            (void)impl_->own_face.take();  // only who sent them matters here
            break;
        } catch (const fap::InputError&) {
            // A malformed description of our face id is not ours either: its writer counts.
        }
    }
    // Our writer and another: the reader reports the face once.
    return !impl_->own_face.faces_with_several_writers().empty();
}

}  // namespace tracker::node
