// SPDX-License-Identifier: MIT
// Return-code translation, entity ownership, QoS construction and face-id rules of the adapter.
#include "dds_entity.hpp"

#include <chrono>
#include <thread>

#include "fap/error.hpp"

namespace fap::transport {

TransportError::TransportError(const std::string& what, int return_code)
    : std::runtime_error(what), return_code_(return_code) {}

namespace detail {

dds_return_t check(dds_return_t rc, std::string_view what) {
    if (rc < 0) {
        throw TransportError(std::string(what) + ": " + dds_strretcode(rc), rc);
    }
    return rc;
}

Entity& Entity::operator=(Entity&& other) noexcept {
    if (this != &other) {
        reset();
        handle_ = other.handle_;
        other.handle_ = 0;
    }
    return *this;
}

void Entity::reset() {
    if (handle_ > 0) {
        // A failure here means the parent already deleted it; nothing left to release.
        (void)dds_delete(handle_);
    }
    handle_ = 0;
}

namespace {

dds_duration_t to_dds(std::chrono::milliseconds d) { return DDS_MSECS(d.count()); }

Qos new_qos() {
    Qos qos(dds_create_qos());
    FAP_REQUIRE(qos != nullptr, "dds_create_qos returned null (out of memory)");
    return qos;
}

void set_delivery(dds_qos_t* qos, Delivery delivery, std::chrono::milliseconds max_blocking) {
    if (delivery == Delivery::Reliable) {
        dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, to_dds(max_blocking));
        dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    } else {
        dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
        dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, kBestEffortDepth);
    }
    dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
}

}  // namespace

Qos stream_writer_qos(const WriterOptions& options) {
    Qos qos = new_qos();
    set_delivery(qos.get(), options.delivery, options.max_blocking_time);
    dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC, to_dds(kLivelinessLease));
    return qos;
}

Qos stream_reader_qos(Delivery delivery) {
    Qos qos = new_qos();
    // A reader's max_blocking_time has no effect in DDS; the default keeps request/offer simple.
    set_delivery(qos.get(), delivery, kMaxBlockingTime);
    return qos;
}

Qos description_qos() {
    Qos qos = new_qos();
    dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, to_dds(kMaxBlockingTime));
    dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
    // On the writer: a crashed tracker's face disappears within a lease (the reader overrides it).
    dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC, to_dds(kLivelinessLease));
    return qos;
}

Qos description_reader_qos() {
    Qos qos = description_qos();
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
    // Request the default (infinite) lease, as the stream readers do, so that any writer matches:
    // another vendor's default writer offers an infinite lease, which a requested 500 ms refuses.
    // A writer's own offered lease still decides when its face is gone.
    dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
    return qos;
}

void validate_face_id(std::string_view face_id, std::string_view role) {
    bool printable = true;
    for (const char c : face_id) {
        printable = printable && c > ' ' && c <= '~';
    }
    if (face_id.empty() || face_id.size() > kMaxFaceIdLength || !printable) {
        throw InputError(std::string(role) + " '" + std::string(face_id) + "': expected 1.." +
                         std::to_string(kMaxFaceIdLength) +
                         " printable ASCII characters without spaces, got " +
                         std::to_string(face_id.size()) + " characters");
    }
}

int matched_readers(dds_entity_t writer) {
    dds_publication_matched_status_t status{};
    check(dds_get_publication_matched_status(writer, &status),
          "dds_get_publication_matched_status");
    return static_cast<int>(status.current_count);
}

std::uint64_t readers_matched_total(dds_entity_t writer) {
    dds_publication_matched_status_t status{};
    check(dds_get_publication_matched_status(writer, &status),
          "dds_get_publication_matched_status");
    return status.total_count;
}

bool wait_for_matched_readers(dds_entity_t writer, int count, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (matched_readers(writer) < count) {
        if (std::chrono::steady_clock::now() >= deadline) {
            return false;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
}

}  // namespace detail
}  // namespace fap::transport
