// SPDX-License-Identifier: MIT
// FaceDescriptionWriter / FaceDescriptionReader over the latched FaceDescription topic.
#include "fap/transport/face_description.hpp"

#include <deque>
#include <variant>

#include "endpoint.hpp"
#include "fap/error.hpp"
#include "sample_conversion.hpp"

namespace fap::transport {

struct FaceDescriptionWriter::Impl {
    explicit Impl(Participant& participant)
        : core(participant, fapcast_FaceDescription_desc, kFaceDescriptionTopic,
               detail::description_qos()) {}
    detail::WriterCore core;
    std::vector<fapcast_NeutralPoint> points;
};

FaceDescriptionWriter::FaceDescriptionWriter(Participant& participant)
    : impl_(std::make_unique<Impl>(participant)) {}
FaceDescriptionWriter::~FaceDescriptionWriter() = default;
FaceDescriptionWriter::FaceDescriptionWriter(FaceDescriptionWriter&&) noexcept = default;
FaceDescriptionWriter& FaceDescriptionWriter::operator=(FaceDescriptionWriter&&) noexcept = default;

void FaceDescriptionWriter::publish(const FaceDescription& description) {
    detail::validate(description);
    fapcast_FaceDescription sample{};
    detail::to_sample(description, sample, impl_->points);
    if (!impl_->core.write(&sample, "dds_write(FaceDescription)")) {
        throw TransportError("dds_write(FaceDescription) of face '" + description.face_id +
                                     "': a reader did not acknowledge in time",
                             DDS_RETCODE_TIMEOUT);
    }
}

int FaceDescriptionWriter::matched_readers() const {
    return detail::matched_readers(impl_->core.writer.get());
}

bool FaceDescriptionWriter::wait_for_readers(int count, std::chrono::milliseconds timeout) const {
    return detail::wait_for_matched_readers(impl_->core.writer.get(), count, timeout);
}

struct FaceDescriptionReader::Impl {
    Impl(Participant& participant, ReaderOptions options)
        : core(participant, fapcast_FaceDescription_desc, kFaceDescriptionTopic,
               detail::description_reader_qos(), std::move(options),
               [](const void* s) {
                   return detail::face_id_of(
                           static_cast<const fapcast_FaceDescription*>(s)->face_id);
               }),
          on_sample([this](const void* s) {
              try {
                  received.emplace_back(
                          detail::from_sample(*static_cast<const fapcast_FaceDescription*>(s)));
              } catch (const InputError& e) {
                  received.emplace_back(std::string(e.what()));
              }
          }) {}
    detail::ReaderCore core;
    detail::ReaderCore::OnSample on_sample;
    // Converted on arrival; a malformed one keeps its error message, thrown in order by take().
    std::deque<std::variant<FaceDescription, std::string>> received;
};

FaceDescriptionReader::FaceDescriptionReader(Participant& participant, ReaderOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {}
FaceDescriptionReader::~FaceDescriptionReader() = default;
FaceDescriptionReader::FaceDescriptionReader(FaceDescriptionReader&&) noexcept = default;
FaceDescriptionReader& FaceDescriptionReader::operator=(FaceDescriptionReader&&) noexcept = default;

bool FaceDescriptionReader::wait_for(std::chrono::milliseconds timeout) {
    return impl_->core.wait_for(timeout, impl_->on_sample,
                                [this] { return !impl_->received.empty(); });
}

std::vector<FaceDescription> FaceDescriptionReader::take() {
    impl_->core.pump(impl_->on_sample);
    std::vector<FaceDescription> out;
    auto& received = impl_->received;
    while (!received.empty()) {
        if (auto* error = std::get_if<std::string>(&received.front())) {
            if (!out.empty()) {
                break;  // return the good ones first; the next call throws
            }
            const std::string message = std::move(*error);
            received.pop_front();
            throw InputError(message);
        }
        out.push_back(std::move(std::get<FaceDescription>(received.front())));
        received.pop_front();
    }
    return out;
}

std::vector<std::string> FaceDescriptionReader::faces_gone() { return impl_->core.faces_gone(); }
std::vector<std::string> FaceDescriptionReader::faces_with_several_writers() {
    return impl_->core.faces_with_several_writers();
}

}  // namespace fap::transport
