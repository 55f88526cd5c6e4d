// SPDX-License-Identifier: MIT
// --publish: the face description once, then one frame per tracked frame (coded or raw), over DDS.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "fap/fap_codec.hpp"
#include "fap/fap_frame.hpp"
#include "fap/fapu.hpp"
#include "fap/feature_points.hpp"
#include "fap/loss_recovery.hpp"
#include "fap/program/log.hpp"

namespace tracker::app {

/// Owns the DDS participant and writers of one face (fap_transport; the built-in loopback-only
/// config unless `dds_config` is given; DDS Security when `secure_dir` is).
class FapPublisher {
public:
    /// Joins `domain`, publishes the face description (transient-local, so late players get it)
    /// and creates the reliable stream writer: CodedStream packets coded with `coded`, or the raw
    /// FapStream when `coded` is nullopt. Then waits up to 10 s for `wait_readers` readers.
    /// Throws fap::InputError / fap::transport::TransportError when DDS refuses.
    FapPublisher(std::uint32_t domain, const std::filesystem::path& dds_config,
                 const std::filesystem::path& secure_dir, const std::string& face_id,
                 const fap::Fapu& fapu, const fap::FeaturePointSet& neutral, double fps,
                 std::optional<fap::CodecConfig> coded, int wait_readers,
                 const fap::program::Log& log);
    ~FapPublisher();
    FapPublisher(const FapPublisher&) = delete;
    FapPublisher& operator=(const FapPublisher&) = delete;

    /// Checks the files of a --secure DIR before any work is done (the participant is only
    /// created after the init). Throws fap::InputError naming the file and what was expected.
    static void check_secure_dir(const std::filesystem::path& secure_dir);

    /// Sends one frame; false when a reliable reader held it back too long and it was dropped.
    /// Coded: the packet is intra when a reader joined since the previous frame, or when the
    /// previous packet was dropped (its readers wait for an intra packet).
    bool publish(const fap::FapFrame& frame);
    [[nodiscard]] int matched_readers() const;
    /// True once, with a warning in the log: the first time a description of this face id from
    /// another live publisher (a second tracker_node with the same --face-id) has arrived. Never
    /// blocks; call it once per frame.
    [[nodiscard]] bool warn_if_face_id_shared(const fap::program::Log& log);
    /// The coder's counts (packets, intra, forced intra, bytes); nullopt on the raw wire.
    [[nodiscard]] std::optional<fap::CodedStreamSender::Counts> coded_counts() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace tracker::app
