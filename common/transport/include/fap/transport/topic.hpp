// SPDX-License-Identifier: MIT
// TopicWriter / TopicReader: the one writer and reader of every fapcast topic; a traits struct per
// topic (FapTopic, CodedTopic, FaceDescriptionTopic) says what it carries and where it differs.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fap/transport/participant.hpp"
#include "fap/transport/qos.hpp"

namespace fap::transport {

namespace detail {
class ReaderCore;
struct ReaderAccess;
}  // namespace detail

// A topic's traits give:
//   Published           what TopicWriter::publish() takes
//   Received            what TopicReader::take() returns, one per sample
//   kWriterPerFace      true: a writer publishes one face, named when it is created (the
//                       streams); false: one writer publishes any face, each value names its own
//   kDropsWhenBlocked   true: publish() returns false when a Reliable reader held the writer back
//                       longer than its max_blocking_time, and the value is dropped; false:
//                       publish() throws TransportError then
//   kThrowsOnMalformed  true: take() throws InputError for a malformed sample (the good ones
//                       before it first); false: it drops and counts it (malformed_samples())
//   kTakeBatch          take()'s default maximum
// The wire (DDS type, topic name, QoS, key) lives with each topic's conversions inside the
// library; the templates are instantiated there for the three topics only.

/// Publishes on one topic. Destroying the writer (or the process ending) tells every reader that
/// its faces are gone.
template <class Topic>
class TopicWriter {
public:
    using Published = typename Topic::Published;

    /// Throws InputError for a face id that is empty, longer than kMaxFaceIdLength or not
    /// printable ASCII; TransportError if DDS cannot create the writer.
    TopicWriter(Participant& participant, std::string face_id,
                WriterOptions options = {}) requires Topic::kWriterPerFace;
    /// Throws TransportError if DDS cannot create the writer.
    explicit TopicWriter(Participant& participant) requires(!Topic::kWriterPerFace);
    ~TopicWriter();
    TopicWriter(TopicWriter&&) noexcept;
    TopicWriter& operator=(TopicWriter&&) noexcept;

    /// Sends `value`. Returns false when a Reliable reader held the writer back longer than
    /// max_blocking_time and the value was dropped; throws TransportError on any other DDS
    /// failure.
    [[nodiscard]] bool publish(const Published& value) requires Topic::kDropsWhenBlocked;
    /// Sends (or replaces) the value of its face. Throws InputError naming the field for a value
    /// the wire cannot carry; TransportError on DDS failure, a reader that did not acknowledge
    /// in time included.
    void publish(const Published& value) requires(!Topic::kDropsWhenBlocked);

    /// Readers currently matched with this writer: every reader of the topic (all faces, this
    /// process included), since face filters act on samples.
    [[nodiscard]] int matched_readers() const;
    /// Readers matched since the writer was created, those gone included: it rises with every
    /// reader that joins (feed it to fap::CodedStreamSender::note_readers_matched).
    [[nodiscard]] std::uint64_t readers_matched_total() const;
    /// Blocks until at least `count` readers are matched or `timeout` passes; true if matched.
    [[nodiscard]] bool wait_for_readers(int count, std::chrono::milliseconds timeout) const;

    /// The face this writer publishes.
    [[nodiscard]] const std::string& face_id() const requires Topic::kWriterPerFace;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Receives the samples of one topic, of one face or of all faces (ReaderOptions::face_id). Use
/// from one thread.
template <class Topic>
class TopicReader {
public:
    using Received = typename Topic::Received;

    /// Throws InputError for a bad face filter, TransportError if DDS cannot create the reader.
    explicit TopicReader(Participant& participant, ReaderOptions options = {});
    ~TopicReader();
    TopicReader(TopicReader&&) noexcept;
    TopicReader& operator=(TopicReader&&) noexcept;

    /// Blocks until samples are ready, or a face went away or writer liveliness changed since
    /// the previous wait_for (each such event wakes it once; read it with faces_gone() /
    /// liveliness()), or until `timeout` passes. False on timeout.
    [[nodiscard]] bool wait_for(std::chrono::milliseconds timeout);

    /// Removes and returns up to `max_samples` received samples, oldest first per face. Never
    /// blocks; empty when nothing arrived. A malformed sample is dropped and counted, or thrown
    /// as InputError naming the face and field (see the topic's kThrowsOnMalformed).
    [[nodiscard]] std::vector<Received> take(std::size_t max_samples = Topic::kTakeBatch);

    /// Faces whose every writer has gone (disposed, exited or crashed) since the previous call.
    [[nodiscard]] std::vector<std::string> faces_gone();
    /// Alive writers now, and those that appeared / were lost since the previous call.
    [[nodiscard]] WriterLiveliness liveliness();
    /// Faces whose samples came from two or more live writers at once (two publishers with
    /// one face id: their streams merge into one face) since the previous call; each face at
    /// most once per reader. A writer replaced after it went away does not count. Reflects the
    /// samples taken so far (take() / wait_for()).
    [[nodiscard]] std::vector<std::string> faces_with_several_writers();
    /// Samples dropped because they violated the wire format (e.g. mask bits beyond FAP 68).
    [[nodiscard]] std::uint64_t malformed_samples() const requires(!Topic::kThrowsOnMalformed);

private:
    friend struct detail::ReaderAccess;
    struct Impl;
    [[nodiscard]] detail::ReaderCore& core();
    std::unique_ptr<Impl> impl_;
};

}  // namespace fap::transport
