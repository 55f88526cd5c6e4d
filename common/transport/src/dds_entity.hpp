// SPDX-License-Identifier: MIT
// Internal helpers of the DDS adapter: return-code checks, an owning entity handle, face ids.
#pragma once

#include <dds/dds.h>

#include <memory>
#include <string>
#include <string_view>

#include "fap/transport/participant.hpp"
#include "fap/transport/qos.hpp"

namespace fap::transport::detail {

/// Throws TransportError("<what>: <dds_strretcode>") when `rc` is negative; returns it otherwise.
dds_return_t check(dds_return_t rc, std::string_view what);

/// Owns one DDS entity; dds_delete on destruction (which also deletes its children).
class Entity {
public:
    Entity() = default;
    explicit Entity(dds_entity_t handle) : handle_(handle) {}
    ~Entity() { reset(); }
    Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }
    Entity& operator=(Entity&& other) noexcept;
    Entity(const Entity&) = delete;
    Entity& operator=(const Entity&) = delete;

    [[nodiscard]] dds_entity_t get() const { return handle_; }
    void reset();

private:
    dds_entity_t handle_ = 0;
};

/// Owns a dds_qos_t.
struct QosDeleter {
    void operator()(dds_qos_t* qos) const { dds_delete_qos(qos); }
};
using Qos = std::unique_ptr<dds_qos_t, QosDeleter>;

/// QoS of the stream writers/readers and of the face description (see qos.hpp for the why).
[[nodiscard]] Qos stream_writer_qos(const WriterOptions& options);
[[nodiscard]] Qos stream_reader_qos(Delivery delivery);
[[nodiscard]] Qos description_qos();
/// The description reader's: description_qos() but KEEP_ALL, so a description from a second
/// writer of one face is never overwritten by the first's before it is taken.
[[nodiscard]] Qos description_reader_qos();

/// Throws InputError unless `face_id` is 1..kMaxFaceIdLength printable ASCII characters.
void validate_face_id(std::string_view face_id, std::string_view role);

/// Gives the adapter's classes the participant's DDS state without exposing it publicly.
struct ParticipantAccess {
    static std::shared_ptr<ParticipantState> state(Participant& participant);
};

/// What every writer/reader keeps alive: the participant handle (and its domain).
struct ParticipantState {
    ParticipantState(std::uint32_t domain, ConfigSource source, bool is_secure,
                     Entity participant_handle);
    ~ParticipantState();
    ParticipantState(const ParticipantState&) = delete;
    ParticipantState& operator=(const ParticipantState&) = delete;

    std::uint32_t domain_id;
    ConfigSource config_source;
    bool secure;
    Entity participant;
};

/// Blocks until `writer` has `count` matched readers or `timeout` passes (startup only).
[[nodiscard]] bool wait_for_matched_readers(dds_entity_t writer, int count,
                                            std::chrono::milliseconds timeout);
[[nodiscard]] int matched_readers(dds_entity_t writer);
/// Readers ever matched with `writer` (publication-matched total_count).
[[nodiscard]] std::uint64_t readers_matched_total(dds_entity_t writer);

}  // namespace fap::transport::detail
