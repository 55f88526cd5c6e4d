// SPDX-License-Identifier: MIT
// The DDS plumbing shared by every fapcast writer and reader (topic, entity, waitset, liveliness).
#pragma once

#include <algorithm>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dds_entity.hpp"
#include "fap/transport/topic.hpp"

namespace fap::transport::detail {

/// A topic plus one writer on it.
struct WriterCore {
    WriterCore(Participant& participant, const dds_topic_descriptor_t& type, const char* topic_name,
               const Qos& qos);

    std::shared_ptr<ParticipantState> state;
    Entity topic;
    Entity writer;  // declared last: deleted before the topic

    /// dds_write; false on DDS_RETCODE_TIMEOUT (a reliable reader held us back), throws otherwise.
    [[nodiscard]] bool write(const void* sample, const char* what) const;
};

/// A topic plus one reader on it, a waitset for blocking waits and a liveliness listener.
/// take() drains DDS into the caller's queue, so wait_for() can answer exactly even when the
/// face filter drops most samples.
class ReaderCore {
public:
    /// Called once per valid sample of a matching face.
    using OnSample = std::function<void(const void* sample)>;
    /// Whether the caller's queue holds samples for its take().
    using Ready = std::function<bool()>;
    /// The face id (key) of a sample of this topic.
    using FaceIdOf = std::string_view (*)(const void* sample);

    ReaderCore(Participant& participant, const dds_topic_descriptor_t& type, const char* topic_name,
               const Qos& qos, ReaderOptions options, FaceIdOf face_id_of, OnSample on_sample,
               Ready ready);
    ~ReaderCore();
    ReaderCore(const ReaderCore&) = delete;
    ReaderCore& operator=(const ReaderCore&) = delete;

    /// Takes everything DDS holds: valid samples of matching faces go to `on_sample`,
    /// instances that became not-alive go to the faces_gone() list.
    void pump();
    /// Pumps until `ready()`, a new event (face gone, liveliness change) or the timeout.
    [[nodiscard]] bool wait_for(std::chrono::milliseconds timeout);

    [[nodiscard]] std::vector<std::string> faces_gone();
    [[nodiscard]] WriterLiveliness liveliness();
    /// Faces whose samples (taken so far) came from two or more live writers at once since the
    /// previous call; each face at most once per reader.
    [[nodiscard]] std::vector<std::string> faces_with_several_writers();

    /// For one wait over several readers: attaches a read condition of this reader and its event
    /// guard to `waitset`.
    void attach(dds_entity_t waitset);
    /// One pass of such a wait: clears the event guard, pumps, and says whether `ready()` or an
    /// event is pending (as wait_for would return true).
    [[nodiscard]] bool poll();

private:
    static void on_liveliness_changed(dds_entity_t reader, dds_liveliness_changed_status_t status,
                                      void* self);
    [[nodiscard]] bool take_new_events();
    /// Records that a sample of `face` came from `writer` (its publication handle).
    void note_writer(std::string_view face, dds_instance_handle_t writer);
    /// Drops the writers whose liveliness was lost from every face, then reports the faces that
    /// still have several.
    void update_writers_of_faces();

    std::shared_ptr<ParticipantState> state_;
    ReaderOptions options_;
    FaceIdOf face_id_of_;
    OnSample on_sample_;
    Ready ready_;
    std::mutex mutex_;  // guards liveliness_ / liveliness_dirty_ (written by Cyclone's thread)
    WriterLiveliness liveliness_;
    bool liveliness_dirty_ = false;                    // changed since wait_for() last reported it
    std::vector<dds_instance_handle_t> writers_lost_;  // by the listener, until the next pump
    // The live writers each face's samples came from (publication handles), for telling two
    // publishers of one face id apart from one that was replaced.
    std::map<std::string, std::vector<dds_instance_handle_t>, std::less<>> writers_of_face_;
    std::vector<std::string> several_writers_reported_;
    std::vector<std::string> several_writers_new_;
    std::vector<std::string> gone_;
    bool gone_unreported_ = false;  // gone_ grew since wait_for() last reported it
    Entity topic_;
    Entity guard_;
    Entity waitset_;
    Entity reader_;  // declared last: deleted first, which also stops the listener
};

/// What StreamWaitSet needs of a reader: its private core.
struct ReaderAccess {
    template <class Topic>
    [[nodiscard]] static ReaderCore& core(TopicReader<Topic>& reader) {
        return reader.core();
    }
};

/// Moves up to `max` elements off the front of `queue`.
template <class T>
[[nodiscard]] std::vector<T> take_front(std::deque<T>& queue, std::size_t max) {
    const auto n = static_cast<std::ptrdiff_t>(std::min(max, queue.size()));
    std::vector<T> out(std::make_move_iterator(queue.begin()),
                       std::make_move_iterator(queue.begin() + n));
    queue.erase(queue.begin(), queue.begin() + n);
    return out;
}

}  // namespace fap::transport::detail
