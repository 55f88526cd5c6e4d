// SPDX-License-Identifier: MIT
// CodedWriter / CodedReader over the CodedStream topic (opaque bytes, stamped with a sequence).
#include "fap/transport/coded_stream.hpp"

#include <algorithm>
#include <deque>

#include "endpoint.hpp"
#include "sample_conversion.hpp"

namespace fap::transport {

struct CodedWriter::Impl {
    Impl(Participant& participant, std::string id, const WriterOptions& options)
        : face_id(std::move(id)),
          core(participant, fapcast_CodedStream_desc, kCodedStreamTopic,
               detail::stream_writer_qos(options)) {}
    std::string face_id;
    detail::WriterCore core;
    std::uint32_t next_sequence = 0;
};

CodedWriter::CodedWriter(Participant& participant, std::string face_id, WriterOptions options) {
    detail::validate_face_id(face_id, "coded stream face id");
    impl_ = std::make_unique<Impl>(participant, std::move(face_id), options);
}
CodedWriter::~CodedWriter() = default;
CodedWriter::CodedWriter(CodedWriter&&) noexcept = default;
CodedWriter& CodedWriter::operator=(CodedWriter&&) noexcept = default;

bool CodedWriter::publish(std::span<const std::uint8_t> payload) {
    fapcast_CodedStream sample{};
    const std::string& id = impl_->face_id;
    std::copy(id.begin(), id.end(), sample.face_id);  // validated: fits, rest stays NUL
    sample.sequence_number = impl_->next_sequence;
    // dds_write only reads the buffer (it serialises before returning), hence the const_cast.
    sample.payload._buffer = const_cast<std::uint8_t*>(payload.data());
    sample.payload._length = static_cast<std::uint32_t>(payload.size());
    sample.payload._maximum = sample.payload._length;
    sample.payload._release = false;
    const bool sent = impl_->core.write(&sample, "dds_write(CodedStream)");
    // A dropped payload still consumes its number, so the reader sees the gap.
    ++impl_->next_sequence;
    return sent;
}

int CodedWriter::matched_readers() const {
    return detail::matched_readers(impl_->core.writer.get());
}

std::uint64_t CodedWriter::readers_matched_total() const {
    return detail::readers_matched_total(impl_->core.writer.get());
}

bool CodedWriter::wait_for_readers(int count, std::chrono::milliseconds timeout) const {
    return detail::wait_for_matched_readers(impl_->core.writer.get(), count, timeout);
}

const std::string& CodedWriter::face_id() const { return impl_->face_id; }

struct CodedReader::Impl {
    Impl(Participant& participant, ReaderOptions options)
        : core(participant, fapcast_CodedStream_desc, kCodedStreamTopic,
               detail::stream_reader_qos(options.delivery), std::move(options),
               [](const void* s) {
                   return detail::face_id_of(static_cast<const fapcast_CodedStream*>(s)->face_id);
               }),
          on_sample([this](const void* s) {
              const auto& sample = *static_cast<const fapcast_CodedStream*>(s);
              const std::uint8_t* bytes = sample.payload._buffer;
              queue.push_back({std::string(detail::face_id_of(sample.face_id)),
                               sample.sequence_number,
                               std::vector<std::uint8_t>(bytes, bytes + sample.payload._length)});
          }) {}
    detail::ReaderCore core;
    detail::ReaderCore::OnSample on_sample;
    std::deque<CodedSample> queue;
};

CodedReader::CodedReader(Participant& participant, ReaderOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {}
CodedReader::~CodedReader() = default;
CodedReader::CodedReader(CodedReader&&) noexcept = default;
CodedReader& CodedReader::operator=(CodedReader&&) noexcept = default;

bool CodedReader::wait_for(std::chrono::milliseconds timeout) {
    return impl_->core.wait_for(timeout, impl_->on_sample,
                                [this] { return !impl_->queue.empty(); });
}

std::vector<CodedSample> CodedReader::take(std::size_t max_samples) {
    impl_->core.pump(impl_->on_sample);
    return detail::take_front(impl_->queue, max_samples);
}

std::vector<std::string> CodedReader::faces_gone() { return impl_->core.faces_gone(); }
WriterLiveliness CodedReader::liveliness() { return impl_->core.liveliness(); }
std::vector<std::string> CodedReader::faces_with_several_writers() {
    return impl_->core.faces_with_several_writers();
}

void detail::ReaderAccess::attach(CodedReader& reader, dds_entity_t waitset) {
    reader.impl_->core.attach(waitset);
}

bool detail::ReaderAccess::poll(CodedReader& reader) {
    CodedReader::Impl& impl = *reader.impl_;
    return impl.core.poll(impl.on_sample, [&impl] { return !impl.queue.empty(); });
}

}  // namespace fap::transport
