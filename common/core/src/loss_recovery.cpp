// SPDX-License-Identifier: MIT
// SequenceGaps, CodedStreamSender and CodedStreamReceiver.
#include "fap/loss_recovery.hpp"

#include <utility>

#include "fap/error.hpp"

namespace fap {

std::int64_t SequenceGaps::next(std::uint32_t number) {
    const std::optional<std::uint32_t> last = std::exchange(last_, number);
    if (!last) {
        return 0;
    }
    // Modulo 2^32: a stream may run past 4 billion packets. A step of 2^31 or more is backwards.
    const std::uint32_t step = number - *last;
    if (step == 0 || step >= (std::uint32_t{1} << 31)) {
        return -1;
    }
    lost_ += step - 1;
    return step - 1;
}

CodedStreamSender::CodedStreamSender(CodecConfig config) : encoder_(config) {}

void CodedStreamSender::note_readers_matched(std::uint64_t total_matched) {
    if (total_matched > readers_matched_) {
        request_intra();
        repeat_countdown_ = kRepeatIntraAfter;
    }
    readers_matched_ = total_matched;
}

void CodedStreamSender::request_intra() {
    intra_requested_ = true;
    encoder_.force_intra();
}

std::vector<std::uint8_t> CodedStreamSender::encode(const FapFrame& frame) {
    std::vector<std::uint8_t> packet = encoder_.encode(frame);
    ++counts_.packets;
    counts_.bytes += packet.size();
    if (FapDecoder::is_intra_packet(packet)) {
        ++counts_.intra;
        counts_.forced_intra += intra_requested_ ? 1U : 0U;
    }
    intra_requested_ = false;
    if (repeat_countdown_ > 0 && --repeat_countdown_ == 0) {
        request_intra();
    }
    return packet;
}

const FapFrame& CodedStreamSender::last_reconstruction() const {
    return encoder_.last_reconstruction();
}

std::optional<FapFrame> CodedStreamReceiver::receive(std::uint32_t sequence,
                                                     std::span<const std::uint8_t> payload) {
    ++counts_.received;
    const std::int64_t missing = gaps_.next(sequence);
    counts_.lost = gaps_.lost();
    if (missing != 0) {
        // Loss: the next predicted packet refers to a frame we never had. A new run (a restarted
        // sender) starts with an intra packet of its own, like a first join.
        decoder_.reset();
        lost_sync_ = missing > 0;
    }
    if (!decoder_.has_reference() && !FapDecoder::is_intra_packet(payload)) {
        ++counts_.skipped;
        return std::nullopt;
    }
    const bool resync = lost_sync_ && !decoder_.has_reference();
    try {
        FapFrame frame = decoder_.decode(payload);
        ++counts_.decoded;
        counts_.resyncs += resync ? 1U : 0U;
        lost_sync_ = false;
        return frame;
    } catch (const InputError& e) {
        // The decoder has dropped its reference: wait for the next intra packet.
        ++counts_.corrupt;
        last_error_ = e.what();
        lost_sync_ = true;
        return std::nullopt;
    }
}

}  // namespace fap
