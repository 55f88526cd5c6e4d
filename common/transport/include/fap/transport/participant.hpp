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
/// `secure_dir` (the nodes' `--secure DIR`, see security.hpp) turns on DDS Security for this
/// participant through its QoS: Cyclone's authentication (dds_security_auth), access control
/// (dds_security_ac) and cryptography (dds_security_crypto) plugins, with the network config
/// unchanged (loopback by default). It then talks only to participants that authenticate with
/// the same identity CA and whose permissions the same permissions CA signed.
///
///     fap::transport::Participant participant;  // domain 0, loopback only
///     fap::transport::FapWriter writer(participant, "alice");
///     writer.publish(frame);
class Participant {
public:
    /// Joins `domain_id` (0..230). Throws InputError for an unreadable config file, a bad
    /// domain id or a bad `secure_dir` (naming the file), TransportError when Cyclone refuses
    /// (e.g. no free participant index, a certificate or document its plugins reject).
    explicit Participant(std::uint32_t domain_id = 0,
                         std::optional<std::filesystem::path> config_file = std::nullopt,
                         std::optional<std::filesystem::path> secure_dir = std::nullopt);
    ~Participant();
    Participant(Participant&&) noexcept;
    Participant& operator=(Participant&&) noexcept;
    Participant(const Participant&) = delete;
    Participant& operator=(const Participant&) = delete;

    [[nodiscard]] std::uint32_t domain_id() const;
    [[nodiscard]] ConfigSource config_source() const;
    /// True when created with a `secure_dir` (DDS Security on).
    [[nodiscard]] bool secure() const;

private:
    friend struct detail::ParticipantAccess;
    std::shared_ptr<detail::ParticipantState> state_;
};

}  // namespace fap::transport
