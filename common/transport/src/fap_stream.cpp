// SPDX-License-Identifier: MIT
// FapWriter / FapReader over the FapStream topic.
#include "fap/transport/fap_stream.hpp"

#include <algorithm>
#include <deque>

#include "endpoint.hpp"
#include "sample_conversion.hpp"

namespace fap::transport {

struct FapWriter::Impl {
    Impl(Participant& participant, std::string id, const WriterOptions& options)
        : face_id(std::move(id)),
          core(participant, fapcast_FapStream_desc, kFapStreamTopic,
               detail::stream_writer_qos(options)) {}
    std::string face_id;
    detail::WriterCore core;
    fapcast_FapStream sample{};
};

FapWriter::FapWriter(Participant& participant, std::string face_id, WriterOptions options) {
    detail::validate_face_id(face_id, "FAP stream face id");
    impl_ = std::make_unique<Impl>(participant, std::move(face_id), options);
}
FapWriter::~FapWriter() = default;
FapWriter::FapWriter(FapWriter&&) noexcept = default;
FapWriter& FapWriter::operator=(FapWriter&&) noexcept = default;

bool FapWriter::publish(const FapFrame& frame) {
    detail::to_sample(impl_->face_id, frame, impl_->sample);
    return impl_->core.write(&impl_->sample, "dds_write(FapStream)");
}

int FapWriter::matched_readers() const { return detail::matched_readers(impl_->core.writer.get()); }

bool FapWriter::wait_for_readers(int count, std::chrono::milliseconds timeout) const {
    return detail::wait_for_matched_readers(impl_->core.writer.get(), count, timeout);
}

const std::string& FapWriter::face_id() const { return impl_->face_id; }

struct FapReader::Impl {
    Impl(Participant& participant, ReaderOptions options)
        : core(participant, fapcast_FapStream_desc, kFapStreamTopic,
               detail::stream_reader_qos(options.delivery), std::move(options),
               [](const void* s) {
                   return detail::face_id_of(static_cast<const fapcast_FapStream*>(s)->face_id);
               }),
          on_sample([this](const void* s) {
              const auto& sample = *static_cast<const fapcast_FapStream*>(s);
              if (auto frame = detail::from_sample(sample)) {
                  queue.push_back({std::string(detail::face_id_of(sample.face_id)), *frame});
              } else {
                  ++malformed;
              }
          }) {}
    detail::ReaderCore core;
    detail::ReaderCore::OnSample on_sample;
    std::deque<FapSample> queue;
    std::uint64_t malformed = 0;
};

FapReader::FapReader(Participant& participant, ReaderOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {}
FapReader::~FapReader() = default;
FapReader::FapReader(FapReader&&) noexcept = default;
FapReader& FapReader::operator=(FapReader&&) noexcept = default;

bool FapReader::wait_for(std::chrono::milliseconds timeout) {
    return impl_->core.wait_for(timeout, impl_->on_sample,
                                [this] { return !impl_->queue.empty(); });
}

std::vector<FapSample> FapReader::take(std::size_t max_samples) {
    impl_->core.pump(impl_->on_sample);
    return detail::take_front(impl_->queue, max_samples);
}

std::vector<std::string> FapReader::faces_gone() { return impl_->core.faces_gone(); }
WriterLiveliness FapReader::liveliness() { return impl_->core.liveliness(); }
std::vector<std::string> FapReader::faces_with_several_writers() {
    return impl_->core.faces_with_several_writers();
}
std::uint64_t FapReader::malformed_samples() const { return impl_->malformed; }

void detail::ReaderAccess::attach(FapReader& reader, dds_entity_t waitset) {
    reader.impl_->core.attach(waitset);
}

bool detail::ReaderAccess::poll(FapReader& reader) {
    FapReader::Impl& impl = *reader.impl_;
    return impl.core.poll(impl.on_sample, [&impl] { return !impl.queue.empty(); });
}

}  // namespace fap::transport
