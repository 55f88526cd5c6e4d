// SPDX-License-Identifier: MIT
// The FapStream topic's wire: FapFrame <-> fapcast_FapStream, and its writer and reader.
#include "fap/transport/fap_stream.hpp"

#include <optional>

#include "sample_conversion.hpp"
#include "topic.hpp"

namespace fap::transport {
namespace detail {

template <>
struct Wire<FapTopic> {
    using Sample = fapcast_FapStream;
    using WriterState = fapcast_FapStream;  // one sample, refilled by every publish
    static constexpr const char* kName = kFapStreamTopic;
    static constexpr const char* kFaceIdRole = "FAP stream face id";
    static const dds_topic_descriptor_t& descriptor() { return fapcast_FapStream_desc; }
    static Qos writer_qos(const WriterOptions& options) { return stream_writer_qos(options); }
    static Qos reader_qos(Delivery delivery) { return stream_reader_qos(delivery); }

    static bool write(const WriterCore& core, const std::string& face_id, Sample& sample,
                      const FapFrame& frame) {
        to_sample(face_id, frame, sample);
        return core.write(&sample, "dds_write(FapStream)");
    }

    static std::optional<FapSample> from_sample(const Sample& sample) {
        if (auto frame = detail::from_sample(sample)) {
            return FapSample{std::string(face_id_of(sample.face_id)), *frame};
        }
        return std::nullopt;
    }
};

}  // namespace detail

template class TopicWriter<FapTopic>;
template class TopicReader<FapTopic>;

}  // namespace fap::transport
