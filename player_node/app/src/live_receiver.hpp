// SPDX-License-Identifier: MIT
// LiveReceiver: the DDS side of a live player, raw and coded streams alike, decoded per face.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fap/fap_frame.hpp"
#include "fap/program/log.hpp"
#include "player/player_app.hpp"

namespace player::detail {

/// One frame of one face as it came off the wire (decoded, not clamped).
struct ArrivedFrame {
    std::string face_id;
    fap::FapFrame frame;
};

/// Subscribes to the raw FapStream, the coded CodedStream and the face descriptions (of --face-id,
/// or of every face), so a face comes from whichever stream it is sent on. Each face's coded
/// packets go through its own fap::CodedStreamReceiver: after a gap in the packet numbers (loss on
/// a best-effort link) or a late join nothing comes out of that face until its next intra packet,
/// and the caller holds the last pose. Use from one thread.
class LiveReceiver {
public:
    /// Joins the domain of `o` (--domain, --dds-config, --secure, --face-id, --reliable). Throws
    /// fap::InputError / fap::transport::TransportError when DDS refuses.
    LiveReceiver(const PlayerOptions& o, const fap::program::Log& log);
    ~LiveReceiver();
    LiveReceiver(const LiveReceiver&) = delete;
    LiveReceiver& operator=(const LiveReceiver&) = delete;

    /// "DDS domain N (config, security)" for the start-up line.
    [[nodiscard]] std::string describe() const;
    [[nodiscard]] bool secure() const;

    /// Blocks until either stream has something or a face went away, or `timeout` passes.
    void wait(std::chrono::milliseconds timeout);
    /// The frames that arrived since the previous call, in arrival order per face.
    [[nodiscard]] std::vector<ArrivedFrame> take();
    /// Faces whose writer went away since the previous call.
    [[nodiscard]] std::vector<std::string> faces_gone();
    /// Faces seen with two or more live publishers at once (one face id used by two trackers:
    /// their frames interleave), each reported once, on either stream.
    [[nodiscard]] std::vector<std::string> faces_with_several_writers();
    /// The frame rate the face's description announced, once it arrived.
    [[nodiscard]] std::optional<double> described_fps(const std::string& face_id) const;

    /// Per face: which stream, samples, losses, resyncs, packets skipped.
    [[nodiscard]] const std::map<std::string, FaceStreamCounts>& faces() const;
    [[nodiscard]] std::uint64_t samples_received() const;
    /// Raw samples the transport dropped (bad wire format) plus coded packets that failed to
    /// decode.
    [[nodiscard]] std::uint64_t samples_malformed() const;
    [[nodiscard]] std::uint64_t frames_decoded() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace player::detail
