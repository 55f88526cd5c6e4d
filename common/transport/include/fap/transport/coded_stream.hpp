// SPDX-License-Identifier: MIT
// CodedWriter / CodedReader: opaque coded FAP frames (bytes from fap::FapEncoder) per face.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "fap/transport/participant.hpp"
#include "fap/transport/qos.hpp"

namespace fap::transport {

/// One coded payload. `sequence` counts the writer's publish() calls from 0, so a decoder can
/// tell a gap (lost payloads on a BestEffort link) from a continuation and resynchronise.
struct CodedSample {
    std::string face_id;
    std::uint32_t sequence = 0;
    std::vector<std::uint8_t> payload;
};

/// Publishes the coded stream of one face. The transport never looks inside the bytes.
class CodedWriter {
public:
    /// Throws InputError for a bad face id, TransportError on DDS failure.
    CodedWriter(Participant& participant, std::string face_id, WriterOptions options = {});
    ~CodedWriter();
    CodedWriter(CodedWriter&&) noexcept;
    CodedWriter& operator=(CodedWriter&&) noexcept;

    /// Sends `payload` (any size, typically 10..200 bytes). Same outcome rules as
    /// FapWriter::publish: false when a Reliable reader blocked longer than kMaxBlockingTime.
    [[nodiscard]] bool publish(std::span<const std::uint8_t> payload);
    /// Readers matched now: every reader of the topic (all faces, this process included).
    [[nodiscard]] int matched_readers() const;
    /// Readers matched since the writer was created, those gone included: it rises with every
    /// reader that joins (feed it to fap::CodedStreamSender::note_readers_matched).
    [[nodiscard]] std::uint64_t readers_matched_total() const;
    [[nodiscard]] bool wait_for_readers(int count, std::chrono::milliseconds timeout) const;
    [[nodiscard]] const std::string& face_id() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

namespace detail {
struct ReaderAccess;
}  // namespace detail

/// Receives coded payloads of one face or all faces. Use from one thread.
class CodedReader {
public:
    explicit CodedReader(Participant& participant, ReaderOptions options = {});
    ~CodedReader();
    CodedReader(CodedReader&&) noexcept;
    CodedReader& operator=(CodedReader&&) noexcept;

    /// As FapReader::wait_for.
    [[nodiscard]] bool wait_for(std::chrono::milliseconds timeout);
    /// Removes and returns up to `max_samples` payloads, oldest first per face; never blocks.
    [[nodiscard]] std::vector<CodedSample> take(std::size_t max_samples = 256);
    [[nodiscard]] std::vector<std::string> faces_gone();
    [[nodiscard]] WriterLiveliness liveliness();
    /// Faces whose samples came from two or more live writers at once (two publishers with
    /// one face id: their streams merge into one face) since the previous call; each face at
    /// most once per reader. A writer replaced after it went away does not count. Reflects the
    /// samples taken so far (take() / wait_for()).
    [[nodiscard]] std::vector<std::string> faces_with_several_writers();

private:
    friend struct detail::ReaderAccess;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace fap::transport
