// SPDX-License-Identifier: MIT
// The bridge's DDS ends: the faces it follows (raw and coded streams, as a live player takes
// them) and the face it publishes (as a tracker does: description, coded or raw stream).
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fap/fap_codec.hpp"
#include "fap/fap_frame.hpp"

namespace bridge::detail {

struct DdsSettings {
    int domain = 0;
    std::filesystem::path dds_config;
    std::filesystem::path secure_dir;
};

struct ArrivedFrame {
    std::string face_id;
    fap::FapFrame frame;
};

/// Subscribes to FapStream and CodedStream (of `face_id`, or of every face when empty). Each
/// face's coded packets go through its own fap::CodedStreamReceiver, so after a late join or a
/// loss nothing comes out of that face until its next intra packet.
class DdsFaces {
public:
    DdsFaces(const DdsSettings& dds, const std::string& face_id, bool reliable);
    ~DdsFaces();
    DdsFaces(const DdsFaces&) = delete;
    DdsFaces& operator=(const DdsFaces&) = delete;

    void wait(std::chrono::milliseconds timeout);
    [[nodiscard]] std::vector<ArrivedFrame> take();
    /// Faces whose every writer went away since the previous call (liveliness lost, exited).
    [[nodiscard]] std::vector<std::string> faces_gone();
    [[nodiscard]] std::uint64_t frames_lost() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Publishes one face: its description (transient-local: late players get it) with the
/// reference head's FAPU, then frames on the coded stream (`coded`) or the raw one.
class DdsFacePublisher {
public:
    DdsFacePublisher(const DdsSettings& dds, const std::string& face_id, double fps,
                     std::optional<fap::CodecConfig> coded);
    ~DdsFacePublisher();
    DdsFacePublisher(const DdsFacePublisher&) = delete;
    DdsFacePublisher& operator=(const DdsFacePublisher&) = delete;

    /// Waits up to `timeout` for `count` stream readers; true if they matched.
    [[nodiscard]] bool wait_for_readers(int count, std::chrono::milliseconds timeout) const;
    /// False when a reliable reader held it back too long and the frame was dropped.
    bool publish(const fap::FapFrame& frame);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace bridge::detail
