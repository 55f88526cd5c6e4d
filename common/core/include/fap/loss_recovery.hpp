// SPDX-License-Identifier: MIT
// The two ends of a coded FAP stream on a link that may lose packets: a sender that sends an intra
// packet when asked (a new reader joined), and a per-face receiver that notices gaps in the packet
// numbers and waits for the next intra packet. No transport here: the nodes feed them.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fap/fap_codec.hpp"
#include "fap/fap_frame.hpp"

namespace fap {

/// Follows a stream's 32-bit numbers (a coded stream's packet numbers, a raw stream's frame
/// numbers) and counts the ones that never came.
class SequenceGaps {
public:
    /// Feeds the next number; returns how many numbers are missing just before it (0 when it
    /// follows the previous one, and for the first). A number at or before the previous one
    /// starts a new run (a restarted sender counts from 0 again; a duplicate) and returns -1:
    /// that is not loss.
    std::int64_t next(std::uint32_t number);
    /// Numbers missing so far, over all runs.
    [[nodiscard]] std::uint64_t lost() const { return lost_; }

private:
    std::optional<std::uint32_t> last_;
    std::uint64_t lost_ = 0;
};

/// The sending end: a FapEncoder that makes the next packet intra when a reader joins (so the new
/// reader shows the face at once instead of after up to an intra period) or when a packet could
/// not be sent (its readers see a gap and wait for an intra packet).
///
/// A writer can see a new reader before that reader knows the writer, and DDS drops what reaches a
/// reader before then: the intra packet sent at the match may never arrive (it happens on loopback
/// when both start together). So a join also makes the packet kRepeatIntraAfter packets later
/// intra.
///
///     fap::CodedStreamSender sender({.fap_quant = 1, .intra_period = 25});
///     sender.note_readers_matched(writer.readers_matched_total());
///     if (!writer.publish(sender.encode(frame))) sender.request_intra();
class CodedStreamSender {
public:
    /// Throws std::logic_error for a bad config (as FapEncoder).
    explicit CodedStreamSender(CodecConfig config = {});

    /// The writer's count of readers matched since it was created (cumulative, so a reader that
    /// replaced one that left still counts). When it rose since the previous call, the next packet
    /// is intra, and so is the kRepeatIntraAfter-th after it.
    void note_readers_matched(std::uint64_t total_matched);
    static constexpr int kRepeatIntraAfter = 3;
    /// Makes the next packet intra.
    void request_intra();
    /// The packet for `frame`.
    [[nodiscard]] std::vector<std::uint8_t> encode(const FapFrame& frame);
    /// What every receiver decodes from the last packet.
    [[nodiscard]] const FapFrame& last_reconstruction() const;

    struct Counts {
        std::uint64_t packets = 0;
        std::uint64_t intra = 0;         ///< intra packets, whatever the reason
        std::uint64_t forced_intra = 0;  ///< intra packets sent because one was requested
        std::uint64_t bytes = 0;         ///< payload bytes of every packet
    };
    [[nodiscard]] const Counts& counts() const { return counts_; }

private:
    FapEncoder encoder_;
    std::uint64_t readers_matched_ = 0;
    bool intra_requested_ = false;
    int repeat_countdown_ = 0;  // packets until the second intra packet of a join
    Counts counts_;
};

/// The receiving end for one face: decodes packets in order and, after a gap in their numbers
/// (packets lost on a best-effort link), a corrupt packet or a late join, returns nothing until the
/// next intra packet, so the caller holds its last pose and never shows a frame predicted from a
/// reference it does not have.
class CodedStreamReceiver {
public:
    /// Feeds packet number `sequence` (the writer's count) with its `payload`. Returns the frame it
    /// codes, or nullopt while waiting for an intra packet.
    [[nodiscard]] std::optional<FapFrame> receive(std::uint32_t sequence,
                                                  std::span<const std::uint8_t> payload);
    /// True until the first intra packet, and from a gap or a corrupt packet to the next intra.
    [[nodiscard]] bool waiting_for_intra() const { return !decoder_.has_reference(); }

    struct Counts {
        std::uint64_t received = 0;  ///< packets fed
        std::uint64_t decoded = 0;   ///< frames returned
        std::uint64_t lost = 0;      ///< packet numbers that never came
        std::uint64_t skipped = 0;   ///< packets dropped while waiting for an intra packet
        std::uint64_t corrupt = 0;   ///< packets the decoder rejected
        std::uint64_t resyncs = 0;   ///< intra packets that ended a wait after loss or corruption
    };
    [[nodiscard]] const Counts& counts() const { return counts_; }
    /// Why the last corrupt packet was rejected ("" when none was).
    [[nodiscard]] const std::string& last_error() const { return last_error_; }

private:
    FapDecoder decoder_;
    SequenceGaps gaps_;
    bool lost_sync_ = false;  // the current wait was caused by loss or corruption
    Counts counts_;
    std::string last_error_;
};

}  // namespace fap
