// SPDX-License-Identifier: MIT
// The latched FaceDescription topic's wire, and its writer and reader.
#include "fap/transport/face_description.hpp"

#include <vector>

#include "sample_conversion.hpp"
#include "topic.hpp"

namespace fap::transport {
namespace detail {

template <>
struct Wire<FaceDescriptionTopic> {
    using Sample = fapcast_FaceDescription;
    using WriterState = std::vector<fapcast_NeutralPoint>;  // the last sample's neutral points
    static constexpr const char* kName = kFaceDescriptionTopic;
    static constexpr const char* kFaceIdRole = "face description face id";  // as validate() says
    static const dds_topic_descriptor_t& descriptor() { return fapcast_FaceDescription_desc; }
    static Qos writer_qos(const WriterOptions& /*options*/) { return description_qos(); }
    static Qos reader_qos(Delivery /*delivery*/) { return description_reader_qos(); }

    static bool write(const WriterCore& core, const std::string& /*face_id*/,
                      std::vector<fapcast_NeutralPoint>& points,
                      const FaceDescription& description) {
        validate(description);
        Sample sample{};
        to_sample(description, sample, points);
        if (!core.write(&sample, "dds_write(FaceDescription)")) {
            throw TransportError("dds_write(FaceDescription) of face '" + description.face_id +
                                         "': a reader did not acknowledge in time",
                                 DDS_RETCODE_TIMEOUT);
        }
        return true;
    }

    static FaceDescription from_sample(const Sample& sample) { return detail::from_sample(sample); }
};

}  // namespace detail

template class TopicWriter<FaceDescriptionTopic>;
template class TopicReader<FaceDescriptionTopic>;

}  // namespace fap::transport
