// SPDX-License-Identifier: MIT
// WriterCore / ReaderCore: entity creation, loaned takes, waitset waits and liveliness accounting.
#include "endpoint.hpp"

#include <algorithm>
#include <array>
#include <utility>

namespace fap::transport::detail {
namespace {

Entity make_topic(const ParticipantState& state, const dds_topic_descriptor_t& type,
                  const char* topic_name) {
    return Entity(
            check(dds_create_topic(state.participant.get(), &type, topic_name, nullptr, nullptr),
                  std::string("dds_create_topic(") + topic_name + ")"));
}

struct ListenerDeleter {
    void operator()(dds_listener_t* l) const { dds_delete_listener(l); }
};

}  // namespace

WriterCore::WriterCore(Participant& participant, const dds_topic_descriptor_t& type,
                       const char* topic_name, const Qos& qos)
    : state(ParticipantAccess::state(participant)), topic(make_topic(*state, type, topic_name)) {
    writer = Entity(
            check(dds_create_writer(state->participant.get(), topic.get(), qos.get(), nullptr),
                  std::string("dds_create_writer(") + topic_name + ")"));
}

bool WriterCore::write(const void* sample, const char* what) const {
    const dds_return_t rc = dds_write(writer.get(), sample);
    if (rc == DDS_RETCODE_TIMEOUT) {
        return false;
    }
    check(rc, what);
    return true;
}

ReaderCore::ReaderCore(Participant& participant, const dds_topic_descriptor_t& type,
                       const char* topic_name, const Qos& qos, ReaderOptions options,
                       FaceIdOf face_id_of, OnSample on_sample, Ready ready)
    : state_(ParticipantAccess::state(participant)),
      options_(std::move(options)),
      face_id_of_(face_id_of),
      on_sample_(std::move(on_sample)),
      ready_(std::move(ready)) {
    if (options_.face_id) {
        validate_face_id(*options_.face_id, "reader face filter");
    }
    const dds_entity_t pp = state_->participant.get();
    topic_ = make_topic(*state_, type, topic_name);
    guard_ = Entity(check(dds_create_guardcondition(pp), "dds_create_guardcondition"));
    waitset_ = Entity(check(dds_create_waitset(pp), "dds_create_waitset"));
    const std::unique_ptr<dds_listener_t, ListenerDeleter> listener(dds_create_listener(this));
    dds_lset_liveliness_changed(listener.get(), &ReaderCore::on_liveliness_changed);
    reader_ = Entity(check(dds_create_reader(pp, topic_.get(), qos.get(), listener.get()),
                           std::string("dds_create_reader(") + topic_name + ")"));
    // The read condition (owned by the reader) fires for data and for instance-state changes.
    const dds_entity_t readcond = check(dds_create_readcondition(reader_.get(), DDS_ANY_STATE),
                                        "dds_create_readcondition");
    check(dds_waitset_attach(waitset_.get(), readcond, 0), "dds_waitset_attach(readcondition)");
    check(dds_waitset_attach(waitset_.get(), guard_.get(), 0), "dds_waitset_attach(guard)");
}

ReaderCore::~ReaderCore() {
    // Stop the listener before the members it touches go away.
    reader_.reset();
}

void ReaderCore::on_liveliness_changed(dds_entity_t /*reader*/,
                                       const dds_liveliness_changed_status_t status, void* self) {
    auto* core = static_cast<ReaderCore*>(self);
    {
        const std::lock_guard lock(core->mutex_);
        core->liveliness_.alive = static_cast<int>(status.alive_count);
        if (status.alive_count_change > 0) {
            core->liveliness_.appeared += status.alive_count_change;
        } else {
            core->liveliness_.lost -= status.alive_count_change;
        }
        // Cyclone calls this once per writer's change, naming that writer.
        if (status.alive_count_change < 0) {
            core->writers_lost_.push_back(status.last_publication_handle);
        }
        core->liveliness_dirty_ = true;
    }
    (void)dds_set_guardcondition(core->guard_.get(), true);
}

void ReaderCore::pump() {
    constexpr std::size_t kBatch = 64;
    std::array<void*, kBatch> samples{};
    std::array<dds_sample_info_t, kBatch> infos{};
    for (;;) {
        samples.fill(nullptr);  // null first entry: Cyclone lends its own buffers
        const dds_return_t n = check(
                dds_take(reader_.get(), samples.data(), infos.data(), kBatch, kBatch), "dds_take");
        for (dds_return_t i = 0; i < n; ++i) {
            const auto& info = infos[static_cast<std::size_t>(i)];
            const void* sample = samples[static_cast<std::size_t>(i)];
            const std::string_view face = face_id_of_(sample);
            if (options_.face_id && face != *options_.face_id) {
                continue;
            }
            if (info.valid_data) {
                note_writer(face, info.publication_handle);
                on_sample_(sample);
            }
            if (info.instance_state != DDS_IST_ALIVE &&
                std::find(gone_.begin(), gone_.end(), face) == gone_.end()) {
                gone_.emplace_back(face);
                gone_unreported_ = true;
            }
        }
        if (n > 0) {
            check(dds_return_loan(reader_.get(), samples.data(), n), "dds_return_loan");
        }
        if (static_cast<std::size_t>(n) < kBatch) {
            break;
        }
    }
    update_writers_of_faces();
}

void ReaderCore::note_writer(std::string_view face, dds_instance_handle_t writer) {
    auto it = writers_of_face_.find(face);
    if (it == writers_of_face_.end()) {
        it = writers_of_face_.try_emplace(std::string(face)).first;
    }
    if (std::find(it->second.begin(), it->second.end(), writer) == it->second.end()) {
        it->second.push_back(writer);
    }
}

void ReaderCore::update_writers_of_faces() {
    // After the take: a writer lost since its last sample was taken is no longer counted, so
    // a tracker replaced by a new one (crash and restart) is not two publishers.
    std::vector<dds_instance_handle_t> lost;
    {
        const std::lock_guard lock(mutex_);
        lost.swap(writers_lost_);
    }
    for (auto it = writers_of_face_.begin(); it != writers_of_face_.end();) {
        std::erase_if(it->second, [&](dds_instance_handle_t w) {
            return std::find(lost.begin(), lost.end(), w) != lost.end();
        });
        it = it->second.empty() ? writers_of_face_.erase(it) : std::next(it);
    }
    for (const auto& [face, writers] : writers_of_face_) {
        if (writers.size() >= 2 &&
            std::find(several_writers_reported_.begin(), several_writers_reported_.end(), face) ==
                    several_writers_reported_.end()) {
            several_writers_reported_.push_back(face);
            several_writers_new_.push_back(face);
        }
    }
}

bool ReaderCore::take_new_events() {
    // Edge-triggered: each event wakes wait_for() once, so a caller that ignores liveliness
    // does not spin; the counts and faces stay queued for liveliness() / faces_gone().
    const bool gone = std::exchange(gone_unreported_, false);
    const std::lock_guard lock(mutex_);
    return std::exchange(liveliness_dirty_, false) || gone;
}

bool ReaderCore::wait_for(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
        pump();
        if (take_new_events() || ready_()) {
            return true;
        }
        const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(
                deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) {
            return false;
        }
        check(dds_waitset_wait(waitset_.get(), nullptr, 0, left.count()), "dds_waitset_wait");
        bool triggered = false;
        (void)dds_take_guardcondition(guard_.get(), &triggered);
    }
}

void ReaderCore::attach(dds_entity_t waitset) {
    const dds_entity_t readcond = check(dds_create_readcondition(reader_.get(), DDS_ANY_STATE),
                                        "dds_create_readcondition");
    check(dds_waitset_attach(waitset, readcond, 0), "dds_waitset_attach(readcondition)");
    check(dds_waitset_attach(waitset, guard_.get(), 0), "dds_waitset_attach(guard)");
}

bool ReaderCore::poll() {
    bool triggered = false;
    (void)dds_take_guardcondition(guard_.get(), &triggered);
    pump();
    return take_new_events() || ready_();
}

std::vector<std::string> ReaderCore::faces_gone() { return std::exchange(gone_, {}); }

std::vector<std::string> ReaderCore::faces_with_several_writers() {
    return std::exchange(several_writers_new_, {});
}

WriterLiveliness ReaderCore::liveliness() {
    const std::lock_guard lock(mutex_);
    WriterLiveliness result = liveliness_;
    liveliness_.appeared = 0;
    liveliness_.lost = 0;
    return result;
}

}  // namespace fap::transport::detail
