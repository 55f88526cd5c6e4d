// SPDX-License-Identifier: MIT
// The CodedStream topic's wire (opaque bytes, stamped with a sequence), and its writer and reader.
#include "fap/transport/coded_stream.hpp"

#include <algorithm>
#include <optional>

#include "sample_conversion.hpp"
#include "topic.hpp"

namespace fap::transport {
namespace detail {

template <>
struct Wire<CodedTopic> {
    using Sample = fapcast_CodedStream;
    using WriterState = std::uint32_t;  // the next sequence number
    static constexpr const char* kName = kCodedStreamTopic;
    static constexpr const char* kFaceIdRole = "coded stream face id";
    static const dds_topic_descriptor_t& descriptor() { return fapcast_CodedStream_desc; }
    static Qos writer_qos(const WriterOptions& options) { return stream_writer_qos(options); }
    static Qos reader_qos(Delivery delivery) { return stream_reader_qos(delivery); }

    static bool write(const WriterCore& core, const std::string& face_id,
                      std::uint32_t& next_sequence, std::span<const std::uint8_t> payload) {
        Sample sample{};
        std::copy(face_id.begin(), face_id.end(), sample.face_id);  // validated: fits, rest NUL
        sample.sequence_number = next_sequence;
        // dds_write only reads the buffer (it serialises before returning), hence the const_cast.
        sample.payload._buffer = const_cast<std::uint8_t*>(payload.data());
        sample.payload._length = static_cast<std::uint32_t>(payload.size());
        sample.payload._maximum = sample.payload._length;
        sample.payload._release = false;
        const bool sent = core.write(&sample, "dds_write(CodedStream)");
        // A dropped payload still consumes its number, so the reader sees the gap.
        ++next_sequence;
        return sent;
    }

    static std::optional<CodedSample> from_sample(const Sample& sample) {
        const std::uint8_t* bytes = sample.payload._buffer;
        return CodedSample{std::string(face_id_of(sample.face_id)), sample.sequence_number,
                           std::vector<std::uint8_t>(bytes, bytes + sample.payload._length)};
    }
};

}  // namespace detail

template class TopicWriter<CodedTopic>;
template class TopicReader<CodedTopic>;

}  // namespace fap::transport
