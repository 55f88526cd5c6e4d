// SPDX-License-Identifier: MIT
// FaceDescription and its writer/reader: the latched, per-face static data a player needs first.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "fap/fapu.hpp"
#include "fap/feature_points.hpp"
#include "fap/transport/participant.hpp"
#include "fap/transport/qos.hpp"

namespace fap::transport {

/// What a player must know about a face before it can animate its FAPs.
struct FaceDescription {
    std::string face_id;       ///< the DDS key; same rules as FapWriter's face id
    std::string display_name;  ///< free text, at most kMaxDisplayNameLength bytes
    Fapu fapu;                 ///< the five neutral distances, all > 0
    FeaturePointSet neutral;   ///< neutral positions of the feature points that are known
    double fps = 0;            ///< nominal frame rate of the FAP stream, > 0
};

/// Publishes face descriptions (RELIABLE + TRANSIENT_LOCAL + KEEP_LAST 1). The latest
/// description per face stays available to late readers while this writer lives.
class FaceDescriptionWriter {
public:
    explicit FaceDescriptionWriter(Participant& participant);
    ~FaceDescriptionWriter();
    FaceDescriptionWriter(FaceDescriptionWriter&&) noexcept;
    FaceDescriptionWriter& operator=(FaceDescriptionWriter&&) noexcept;

    /// Publishes (or replaces) the description of `description.face_id`. Throws InputError
    /// naming the field for a bad face id, display name, FAPU or fps; TransportError on DDS
    /// failure.
    void publish(const FaceDescription& description);
    /// Matched readers of the topic (of every face id, this process's own included).
    [[nodiscard]] int matched_readers() const;
    /// Blocks until at least `count` readers are matched or `timeout` passes; true if matched.
    [[nodiscard]] bool wait_for_readers(int count, std::chrono::milliseconds timeout) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Receives face descriptions, including those published before the reader existed.
class FaceDescriptionReader {
public:
    /// `options.delivery` is ignored (always reliable); `options.face_id` filters.
    explicit FaceDescriptionReader(Participant& participant, ReaderOptions options = {});
    ~FaceDescriptionReader();
    FaceDescriptionReader(FaceDescriptionReader&&) noexcept;
    FaceDescriptionReader& operator=(FaceDescriptionReader&&) noexcept;

    /// Blocks until a description arrives or a face goes away, or `timeout` passes.
    [[nodiscard]] bool wait_for(std::chrono::milliseconds timeout);
    /// New descriptions since the previous call, oldest first. Throws InputError naming the
    /// face and field for a malformed description (bad FAPU, unknown feature point id, fps <= 0).
    [[nodiscard]] std::vector<FaceDescription> take();
    /// Faces whose description writer has gone since the previous call.
    [[nodiscard]] std::vector<std::string> faces_gone();
    /// Faces whose samples came from two or more live writers at once (two publishers with
    /// one face id: their streams merge into one face) since the previous call; each face at
    /// most once per reader. A writer replaced after it went away does not count. Reflects the
    /// samples taken so far (take() / wait_for()).
    [[nodiscard]] std::vector<std::string> faces_with_several_writers();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace fap::transport
