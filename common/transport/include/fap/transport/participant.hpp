// SPDX-License-Identifier: MIT
// Participant: one process's membership in a DDS domain, loopback-only unless told otherwise.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace fap::transport {

/// A DDS call failed. what() names the operation and Cyclone's text for the return code
/// (dds_strretcode); return_code() keeps the raw DDS_RETCODE_* value (negative).
class TransportError : public std::runtime_error {
public:
    TransportError(const std::string& what, int return_code);
    [[nodiscard]] int return_code() const { return return_code_; }

private:
    int return_code_;
};

/// Where a participant's Cyclone configuration came from (for the startup log line).
enum class ConfigSource {
    BuiltinLoopback,  ///< default_loopback_config(): lo only, unicast, peers 127.0.0.1
    ConfigFile,       ///< the config_file given to the constructor (e.g. --dds-config FILE)
    Environment,      ///< CYCLONEDDS_URI was set (non-empty) and no config_file was given
};

/// The built-in Cyclone XML: interface lo, no multicast, unicast discovery to 127.0.0.1 with
/// room for 100 participants on the host (MaxAutoParticipantIndex 99). Nothing leaves lo.
[[nodiscard]] const std::string& default_loopback_config();

namespace detail {
struct ParticipantState;
struct ParticipantAccess;
}  // namespace detail

/// A DDS domain participant (RAII). Writers and readers created from it share its state, so it
/// may be destroyed before them. Move-only.
///
/// Configuration, first match wins: `config_file` (a Cyclone XML file; InputError if it cannot
/// be read), then the CYCLONEDDS_URI environment variable, then default_loopback_config().
/// All participants of one process share one configuration per domain id: asking for a
/// different one while another participant of that domain lives throws TransportError.
///
///     fap::transport::Participant participant;  // domain 0, loopback only
///     fap::transport::FapWriter writer(participant, "alice");
///     writer.publish(frame);
class Participant {
public:
    /// Joins `domain_id` (0..230). Throws InputError for an unreadable config file or a bad
    /// domain id, TransportError when Cyclone refuses (e.g. no free participant index).
    explicit Participant(std::uint32_t domain_id = 0,
                         std::optional<std::filesystem::path> config_file = std::nullopt);
    ~Participant();
    Participant(Participant&&) noexcept;
    Participant& operator=(Participant&&) noexcept;
    Participant(const Participant&) = delete;
    Participant& operator=(const Participant&) = delete;

    [[nodiscard]] std::uint32_t domain_id() const;
    [[nodiscard]] ConfigSource config_source() const;

private:
    friend struct detail::ParticipantAccess;
    std::shared_ptr<detail::ParticipantState> state_;
};

}  // namespace fap::transport
