// SPDX-License-Identifier: MIT
// CodedWriter / CodedReader: opaque coded FAP frames (bytes from fap::FapEncoder) per face.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fap/transport/topic.hpp"

namespace fap::transport {

/// One coded payload. `sequence` counts the writer's publish() calls from 0, so a decoder can
/// tell a gap (lost payloads on a BestEffort link) from a continuation and resynchronise.
struct CodedSample {
    std::string face_id;
    std::uint32_t sequence = 0;
    std::vector<std::uint8_t> payload;
};

/// The CodedStream topic (kCodedStreamTopic): each writer sends the coded stream of one face,
/// payloads of any size (typically 10..200 bytes) that the transport never looks inside. A
/// payload dropped by publish() still consumes its sequence number, so the reader sees the gap.
/// Nothing on this topic is malformed (malformed_samples() stays 0).
struct CodedTopic {
    using Published = std::span<const std::uint8_t>;
    using Received = CodedSample;
    static constexpr bool kWriterPerFace = true;
    static constexpr bool kDropsWhenBlocked = true;
    static constexpr bool kThrowsOnMalformed = false;
    static constexpr std::size_t kTakeBatch = 256;
};

extern template class TopicWriter<CodedTopic>;
extern template class TopicReader<CodedTopic>;
using CodedWriter = TopicWriter<CodedTopic>;
using CodedReader = TopicReader<CodedTopic>;

}  // namespace fap::transport
