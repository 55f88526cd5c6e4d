// SPDX-License-Identifier: MIT
// DdsFaces / DdsFacePublisher on fap_transport; no dds_* type appears here.
#include "bridge_dds.hpp"

#include <cmath>
#include <map>
#include <variant>

#include "fap/error.hpp"
#include "fap/fapu.hpp"
#include "fap/loss_recovery.hpp"
#include "fap/transport/transport.hpp"

namespace bridge::detail {
namespace {

std::optional<std::filesystem::path> given(const std::filesystem::path& p) {
    return p.empty() ? std::nullopt : std::optional(p);
}

fap::transport::Participant join(const DdsSettings& d) {
    return fap::transport::Participant(static_cast<std::uint32_t>(d.domain), given(d.dds_config),
                                       given(d.secure_dir));
}

fap::transport::ReaderOptions reader_options(const std::string& face_id, bool reliable) {
    fap::transport::ReaderOptions ro;
    ro.delivery =
            reliable ? fap::transport::Delivery::Reliable : fap::transport::Delivery::BestEffort;
    if (!face_id.empty()) {
        ro.face_id = face_id;
    }
    return ro;
}

}  // namespace

struct DdsFaces::Impl {
    fap::transport::Participant participant;
    fap::transport::FapReader raw;
    fap::transport::CodedReader coded;
    // Read like a player does, so a tracker's --wait-readers counts the bridge as one.
    fap::transport::FaceDescriptionReader descriptions;
    fap::transport::StreamWaitSet waitset;
    std::map<std::string, fap::CodedStreamReceiver> decoders;
    std::map<std::string, fap::SequenceGaps> raw_numbers;

    Impl(const DdsSettings& d, const std::string& face_id, bool reliable)
        : participant(join(d)),
          raw(participant, reader_options(face_id, reliable)),
          coded(participant, reader_options(face_id, reliable)),
          descriptions(participant, reader_options(face_id, reliable)),
          waitset(participant, raw, coded) {}
};

DdsFaces::DdsFaces(const DdsSettings& dds, const std::string& face_id, bool reliable)
    : impl_(std::make_unique<Impl>(dds, face_id, reliable)) {}
DdsFaces::~DdsFaces() = default;

void DdsFaces::wait(std::chrono::milliseconds timeout) { (void)impl_->waitset.wait_for(timeout); }

std::vector<ArrivedFrame> DdsFaces::take() {
    std::vector<ArrivedFrame> out;
    try {
        (void)impl_->descriptions.take();  // VMC has no use for the FAPU: values are relative
    } catch (const fap::InputError&) {
        // a malformed description does not stop the frames
    }
    for (auto& s : impl_->coded.take()) {
        if (auto f = impl_->decoders[s.face_id].receive(s.sequence, s.payload)) {
            out.push_back({std::move(s.face_id), std::move(*f)});
        }
    }
    for (auto& s : impl_->raw.take()) {
        (void)impl_->raw_numbers[s.face_id].next(s.frame.frame_number);
        out.push_back({std::move(s.face_id), std::move(s.frame)});
    }
    return out;
}

std::vector<std::string> DdsFaces::faces_gone() {
    std::vector<std::string> gone = impl_->raw.faces_gone();
    for (auto& id : impl_->coded.faces_gone()) {
        gone.push_back(std::move(id));
        impl_->decoders.erase(gone.back());  // a new writer starts a new stream
    }
    return gone;
}

std::uint64_t DdsFaces::frames_lost() const {
    std::uint64_t n = 0;
    for (const auto& [id, d] : impl_->decoders) {
        n += d.counts().lost;
    }
    for (const auto& [id, g] : impl_->raw_numbers) {
        n += g.lost();
    }
    return n;
}

struct CodedWire {
    fap::transport::CodedWriter writer;
    fap::CodedStreamSender sender;
};

struct DdsFacePublisher::Impl {
    fap::transport::Participant participant;
    fap::transport::FaceDescriptionWriter description;
    std::variant<fap::transport::FapWriter, CodedWire> frames;

    Impl(const DdsSettings& d, const std::string& face_id, std::optional<fap::CodecConfig> c)
        : participant(join(d)),
          description(participant),
          frames(c ? decltype(frames)(CodedWire{fap::transport::CodedWriter(participant, face_id),
                                                fap::CodedStreamSender(*c)})
                   : decltype(frames)(fap::transport::FapWriter(participant, face_id))) {}
};

DdsFacePublisher::DdsFacePublisher(const DdsSettings& dds, const std::string& face_id, double fps,
                                   std::optional<fap::CodecConfig> coded) {
    if (coded) {
        coded->frame_interval_ns = std::llround(1e9 / fps);
    }
    impl_ = std::make_unique<Impl>(dds, face_id, coded);
    // VMC names no face: describe the stream with the face the player draws by default.
    const fap::FeaturePointSet& neutral = fap::reference_neutral_points();
    fap::transport::FaceDescription d;
    d.face_id = face_id;
    d.display_name = "fap_bridge " + face_id + " (from VMC)";
    d.fapu = fap::Fapu::from_neutral(neutral);
    d.neutral = neutral;
    d.fps = fps;
    impl_->description.publish(d);
}

DdsFacePublisher::~DdsFacePublisher() = default;

bool DdsFacePublisher::wait_for_readers(int count, std::chrono::milliseconds timeout) const {
    return std::visit(
            [&](const auto& w) {
                if constexpr (std::is_same_v<std::decay_t<decltype(w)>, CodedWire>) {
                    return w.writer.wait_for_readers(count, timeout);
                } else {
                    return w.wait_for_readers(count, timeout);
                }
            },
            impl_->frames);
}

bool DdsFacePublisher::publish(const fap::FapFrame& frame) {
    if (auto* c = std::get_if<CodedWire>(&impl_->frames)) {
        c->sender.note_readers_matched(c->writer.readers_matched_total());
        if (c->writer.publish(c->sender.encode(frame))) {
            return true;
        }
        c->sender.request_intra();
        return false;
    }
    return std::get<fap::transport::FapWriter>(impl_->frames).publish(frame);
}

}  // namespace bridge::detail
