// SPDX-License-Identifier: MIT
// FapWriter / FapReader: raw fap::FapFrame samples on the FapStream topic, keyed by face id.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fap/fap_frame.hpp"
#include "fap/transport/participant.hpp"
#include "fap/transport/qos.hpp"

namespace fap::transport {

/// One received frame and the face it belongs to.
struct FapSample {
    std::string face_id;
    FapFrame frame;
};

/// Publishes the frames of one face. Destroying the writer (or the process ending) tells every
/// reader that this face is gone.
class FapWriter {
public:
    /// Throws InputError for a face id that is empty, longer than kMaxFaceIdLength or not
    /// printable ASCII; TransportError if DDS cannot create the writer.
    FapWriter(Participant& participant, std::string face_id, WriterOptions options = {});
    ~FapWriter();
    FapWriter(FapWriter&&) noexcept;
    FapWriter& operator=(FapWriter&&) noexcept;

    /// Sends `frame` (all 68 mask bits, values of FAPs 3..68, FAP 1/2 fields). Returns false
    /// when a Reliable reader held the writer back longer than kMaxBlockingTime and the frame
    /// was dropped; throws TransportError on any other DDS failure.
    [[nodiscard]] bool publish(const FapFrame& frame);

    /// Readers currently matched with this writer: every reader of the topic (all faces,
    /// this process included), since face filters act on samples.
    [[nodiscard]] int matched_readers() const;
    /// Blocks until at least `count` readers are matched or `timeout` passes; true if matched.
    [[nodiscard]] bool wait_for_readers(int count, std::chrono::milliseconds timeout) const;

    [[nodiscard]] const std::string& face_id() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

namespace detail {
struct ReaderAccess;
}  // namespace detail

/// Receives frames of one face or of all faces (ReaderOptions::face_id). Use from one thread.
class FapReader {
public:
    /// Throws InputError for a bad face filter, TransportError if DDS cannot create the reader.
    explicit FapReader(Participant& participant, ReaderOptions options = {});
    ~FapReader();
    FapReader(FapReader&&) noexcept;
    FapReader& operator=(FapReader&&) noexcept;

    /// Blocks until frames are ready, or a face went away or writer liveliness changed since
    /// the previous wait_for (each such event wakes it once; read it with faces_gone() /
    /// liveliness()), or until `timeout` passes. False on timeout.
    [[nodiscard]] bool wait_for(std::chrono::milliseconds timeout);

    /// Removes and returns up to `max_samples` received frames, oldest first per face. Never
    /// blocks; empty when nothing arrived. Malformed samples are dropped and counted.
    [[nodiscard]] std::vector<FapSample> take(std::size_t max_samples = 256);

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
    [[nodiscard]] std::uint64_t malformed_samples() const;

private:
    friend struct detail::ReaderAccess;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace fap::transport
