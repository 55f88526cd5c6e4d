// SPDX-License-Identifier: MIT
// FaceDescription and its writer/reader: the latched, per-face static data a player needs first.
#pragma once

#include <cstddef>
#include <limits>
#include <string>

#include "fap/fapu.hpp"
#include "fap/feature_points.hpp"
#include "fap/transport/topic.hpp"

namespace fap::transport {

/// What a player must know about a face before it can animate its FAPs.
struct FaceDescription {
    std::string face_id;       ///< the DDS key; same rules as FapWriter's face id
    std::string display_name;  ///< free text, at most kMaxDisplayNameLength bytes
    Fapu fapu;                 ///< the five neutral distances, all > 0
    FeaturePointSet neutral;   ///< neutral positions of the feature points that are known
    double fps = 0;            ///< nominal frame rate of the FAP stream, > 0
};

/// The FaceDescription topic (kFaceDescriptionTopic), latched: RELIABLE + TRANSIENT_LOCAL +
/// KEEP_LAST 1 on the writer, so the latest description per face stays available to late
/// readers while its writer lives, and readers receive those published before they existed.
/// One writer publishes any number of faces; publish() throws InputError naming the field for a
/// bad face id, display name, FAPU or fps. The reader is always reliable
/// (ReaderOptions::delivery is ignored); take() returns every description by default and
/// throws InputError naming the face and field for a malformed one (bad FAPU, unknown feature
/// point id, fps <= 0).
struct FaceDescriptionTopic {
    using Published = FaceDescription;
    using Received = FaceDescription;
    static constexpr bool kWriterPerFace = false;
    static constexpr bool kDropsWhenBlocked = false;
    static constexpr bool kThrowsOnMalformed = true;
    static constexpr std::size_t kTakeBatch = std::numeric_limits<std::size_t>::max();
};

extern template class TopicWriter<FaceDescriptionTopic>;
extern template class TopicReader<FaceDescriptionTopic>;
using FaceDescriptionWriter = TopicWriter<FaceDescriptionTopic>;
using FaceDescriptionReader = TopicReader<FaceDescriptionTopic>;

}  // namespace fap::transport
