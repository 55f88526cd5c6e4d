// SPDX-License-Identifier: MIT
// FapWriter / FapReader: raw fap::FapFrame samples on the FapStream topic, keyed by face id.
#pragma once

#include <cstddef>
#include <string>

#include "fap/fap_frame.hpp"
#include "fap/transport/topic.hpp"

namespace fap::transport {

/// One received frame and the face it belongs to.
struct FapSample {
    std::string face_id;
    FapFrame frame;
};

/// The FapStream topic (kFapStreamTopic): each writer sends the frames of one face (all 68 mask
/// bits, values of FAPs 3..68, FAP 1/2 fields). A frame whose mask has bits beyond FAP 68 is
/// malformed: readers drop and count it.
struct FapTopic {
    using Published = FapFrame;
    using Received = FapSample;
    static constexpr bool kWriterPerFace = true;
    static constexpr bool kDropsWhenBlocked = true;
    static constexpr bool kThrowsOnMalformed = false;
    static constexpr std::size_t kTakeBatch = 256;
};

extern template class TopicWriter<FapTopic>;
extern template class TopicReader<FapTopic>;
using FapWriter = TopicWriter<FapTopic>;
using FapReader = TopicReader<FapTopic>;

}  // namespace fap::transport
