// SPDX-License-Identifier: MIT
// LiveReceiver over fap_transport: two stream readers, one waitset, a CodedStreamReceiver per face.
#include "live_receiver.hpp"

#include <algorithm>
#include <set>

#include "fap/error.hpp"
#include "fap/loss_recovery.hpp"
#include "fap/transport/transport.hpp"

namespace player::detail {
namespace {

const char* config_name(fap::transport::ConfigSource c) {
    switch (c) {
        case fap::transport::ConfigSource::BuiltinLoopback:
            return "built-in loopback-only config";
        case fap::transport::ConfigSource::ConfigFile:
            return "--dds-config";
        case fap::transport::ConfigSource::Environment:
            return "CYCLONEDDS_URI";
    }
    return "?";
}

fap::transport::ReaderOptions reader_options(const PlayerOptions& o) {
    fap::transport::ReaderOptions ro;
    ro.delivery =
            o.reliable ? fap::transport::Delivery::Reliable : fap::transport::Delivery::BestEffort;
    if (!o.face_id.empty()) {
        ro.face_id = o.face_id;
    }
    return ro;
}

}  // namespace

struct LiveReceiver::Impl {
    const PlayerOptions& options;
    const fap::program::Log& log;
    fap::transport::Participant participant;
    fap::transport::FapReader raw;
    fap::transport::CodedReader coded;
    fap::transport::FaceDescriptionReader descriptions;
    fap::transport::StreamWaitSet waitset;

    std::map<std::string, FaceStreamCounts> counts;
    std::map<std::string, fap::SequenceGaps> raw_numbers;
    std::map<std::string, fap::CodedStreamReceiver> decoders;
    std::map<std::string, double> fps;
    std::set<std::string> several_writers_reported;  // a face on both streams is told once
    std::uint64_t samples = 0;
    std::uint64_t corrupt = 0;
    std::uint64_t decoded = 0;

    Impl(const PlayerOptions& o, const fap::program::Log& l)
        : options(o),
          log(l),
          participant(static_cast<std::uint32_t>(o.domain),
                      o.dds_config.empty() ? std::nullopt : std::optional(o.dds_config),
                      o.secure_dir.empty() ? std::nullopt : std::optional(o.secure_dir)),
          raw(participant, reader_options(o)),
          coded(participant, reader_options(o)),
          descriptions(participant, reader_options(o)),
          waitset(participant, raw, coded) {}

    void take_descriptions() {
        try {
            for (const auto& d : descriptions.take()) {
                fps[d.face_id] = d.fps;
            }
        } catch (const fap::InputError& e) {
            // One bad description must not end a player that shows the others.
            FAP_LOG(log, Warn, "ignoring a face description: " << e.what());
        }
    }

    void take_coded(std::vector<ArrivedFrame>& out) {
        for (auto& sample : coded.take()) {
            ++samples;
            FaceStreamCounts& c = counts[sample.face_id];
            c.coded = true;
            fap::CodedStreamReceiver& rx = decoders[sample.face_id];
            const auto before = rx.counts();
            std::optional<fap::FapFrame> frame = rx.receive(sample.sequence, sample.payload);
            const auto& after = rx.counts();
            if (after.lost > before.lost) {
                FAP_LOG(log, Debug,
                        "face '" << sample.face_id << "': " << after.lost - before.lost
                                 << " packet(s) lost; holding the pose until an intra packet");
            }
            if (after.corrupt > before.corrupt) {
                ++corrupt;
                if (after.corrupt == 1) {
                    FAP_LOG(log, Warn,
                            "face '" << sample.face_id << "': a corrupt packet (" << rx.last_error()
                                     << "); holding the pose until an intra packet");
                }
            }
            c.received = after.received;
            c.lost = after.lost;
            c.resyncs = after.resyncs;
            c.skipped = after.skipped;
            if (frame) {
                ++decoded;
                out.push_back({std::move(sample.face_id), std::move(*frame)});
            }
        }
    }

    void take_raw(std::vector<ArrivedFrame>& out) {
        for (auto& sample : raw.take()) {
            ++samples;
            FaceStreamCounts& c = counts[sample.face_id];
            fap::SequenceGaps& numbers = raw_numbers[sample.face_id];
            (void)numbers.next(sample.frame.frame_number);
            ++c.received;
            c.lost = numbers.lost();
            ++decoded;
            out.push_back({std::move(sample.face_id), sample.frame});
        }
    }
};

LiveReceiver::LiveReceiver(const PlayerOptions& o, const fap::program::Log& log)
    : impl_(std::make_unique<Impl>(o, log)) {}
LiveReceiver::~LiveReceiver() = default;

std::string LiveReceiver::describe() const {
    const PlayerOptions& o = impl_->options;
    return "DDS domain " + std::to_string(o.domain) + " (" +
           config_name(impl_->participant.config_source()) +
           (impl_->participant.secure()
                    ? ", DDS Security on: --secure '" + o.secure_dir.string() + "'"
                    : std::string(", DDS Security off")) +
           "), raw and coded streams, " +
           (o.face_id.empty() ? std::string("all faces") : "face '" + o.face_id + "'");
}

bool LiveReceiver::secure() const { return impl_->participant.secure(); }

void LiveReceiver::wait(std::chrono::milliseconds timeout) {
    (void)impl_->waitset.wait_for(timeout);
}

std::vector<ArrivedFrame> LiveReceiver::take() {
    impl_->take_descriptions();
    std::vector<ArrivedFrame> out;
    impl_->take_coded(out);
    impl_->take_raw(out);
    return out;
}

namespace {

// The faces of `b` not already in `a`, appended to it.
std::vector<std::string> merged(std::vector<std::string> a, std::vector<std::string> b) {
    for (auto& id : b) {
        if (std::find(a.begin(), a.end(), id) == a.end()) {
            a.push_back(std::move(id));
        }
    }
    return a;
}

}  // namespace

std::vector<std::string> LiveReceiver::faces_gone() {
    return merged(impl_->raw.faces_gone(), impl_->coded.faces_gone());
}

std::vector<std::string> LiveReceiver::faces_with_several_writers() {
    std::vector<std::string> faces = merged(impl_->raw.faces_with_several_writers(),
                                            impl_->coded.faces_with_several_writers());
    std::erase_if(faces, [&](const std::string& id) {
        return !impl_->several_writers_reported.insert(id).second;
    });
    return faces;
}

std::optional<double> LiveReceiver::described_fps(const std::string& face_id) const {
    if (const auto it = impl_->fps.find(face_id); it != impl_->fps.end()) {
        return it->second;
    }
    return std::nullopt;
}

const std::map<std::string, FaceStreamCounts>& LiveReceiver::faces() const { return impl_->counts; }
std::uint64_t LiveReceiver::samples_received() const { return impl_->samples; }
std::uint64_t LiveReceiver::samples_malformed() const {
    return impl_->raw.malformed_samples() + impl_->corrupt;
}
std::uint64_t LiveReceiver::frames_decoded() const { return impl_->decoded; }

}  // namespace player::detail
