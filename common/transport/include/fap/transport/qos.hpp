// SPDX-License-Identifier: MIT
// Every DDS topic name and QoS choice of fapcast, named and explained in one place.
#pragma once

#include <chrono>
#include <optional>
#include <string>

namespace fap::transport {

// ---------------------------------------------------------------------------------------------
// Topics. The IDL types live in idl/*.idl; only common/transport sees the generated C code.
// ---------------------------------------------------------------------------------------------

/// Raw FAP frames (mask + int32 values + FAP 1/2 fields), keyed by face id. One instance per face.
inline constexpr const char* kFapStreamTopic = "fapcast_FapStream";
/// The static description of a face (FAPU, neutral feature points, frame rate, display name).
inline constexpr const char* kFaceDescriptionTopic = "fapcast_FaceDescription";
/// Coded FAP frames (opaque bytes from fap::FapEncoder), keyed by face id, for thin links.
inline constexpr const char* kCodedStreamTopic = "fapcast_CodedStream";

/// Face ids are DDS keys carried as bounded strings: 1..kMaxFaceIdLength printable ASCII chars.
inline constexpr std::size_t kMaxFaceIdLength = 64;
/// Display names are bounded too (bytes, UTF-8 allowed).
inline constexpr std::size_t kMaxDisplayNameLength = 256;

// ---------------------------------------------------------------------------------------------
// Stream QoS (FapStream and CodedStream). Durability is always VOLATILE: a frame is only worth
// something live; a late player starts from the next frame (and from the face description).
// ---------------------------------------------------------------------------------------------

/// How a stream writer/reader trades completeness against latency. A Reliable writer serves both
/// kinds of readers; a Reliable reader only matches Reliable writers (DDS request/offer rule).
enum class Delivery {
    /// RELIABLE + KEEP_ALL history on writer and reader: every frame arrives, in order, once.
    /// A reader that stops taking eventually holds the writer back (see kMaxBlockingTime).
    /// Use for recording, tests and coded streams (the codec predicts from the previous frame).
    Reliable,
    /// BEST_EFFORT + KEEP_LAST(kBestEffortDepth): the writer never waits; a lost or overwritten
    /// frame is simply skipped. Use for live playback where the newest pose is all that matters.
    BestEffort,
};

/// Samples a BestEffort reader keeps per face before the oldest is overwritten (~0.3 s at 25 fps).
inline constexpr int kBestEffortDepth = 8;

/// How long a Reliable write may block while a slow reader's unacknowledged data fills the
/// writer's history; after that publish() gives up on the frame and returns false.
inline constexpr std::chrono::milliseconds kMaxBlockingTime{100};

/// LIVELINESS AUTOMATIC with this lease on every writer: Cyclone asserts it for us while the
/// process lives. When a writer's process crashes or exits, its readers see the writer lost
/// within one lease (plus scheduling), so a player notices a dead tracker in well under 1 s.
/// Readers request the default (infinite) lease so they accept any writer.
inline constexpr std::chrono::milliseconds kLivelinessLease{500};

// ---------------------------------------------------------------------------------------------
// Face description QoS: RELIABLE + TRANSIENT_LOCAL, KEEP_LAST 1 on the writer. The writer keeps
// the latest description per face and hands it to every reader that matches later, so a player
// that starts after the tracker gets it right after discovery (~10 ms on lo). The reader keeps
// all (KEEP_ALL) until taken: two writers of one face id (two trackers) both reach it, which is
// how a tracker hears of the other. When the writer goes away (clean exit: disposed; crash:
// lease expiry) the face is gone.
// ---------------------------------------------------------------------------------------------

// ---------------------------------------------------------------------------------------------
// Options the endpoints take (plain values; the adapter turns them into dds_qos_t).
// ---------------------------------------------------------------------------------------------

/// Writer settings for FapWriter / CodedWriter.
struct WriterOptions {
    Delivery delivery = Delivery::Reliable;
    /// Reliable only: how long publish() may wait for a slow reader before it drops the frame.
    /// kMaxBlockingTime suits live use; a recorder that must not lose frames waits longer.
    std::chrono::milliseconds max_blocking_time = kMaxBlockingTime;
};

/// Reader settings for FapReader / CodedReader / FaceDescriptionReader (delivery is ignored by
/// the description reader, which is always reliable + transient-local).
struct ReaderOptions {
    Delivery delivery = Delivery::Reliable;
    /// Only this face (exact match); all faces when empty. Other faces' samples are dropped
    /// inside take() and never returned.
    std::optional<std::string> face_id;
};

/// What the LIVELINESS_CHANGED status of one reader says about the writers it is matched with:
/// every writer on the topic, of any face and in any process (this one included), because the
/// face filter applies to samples, not to matching. Per face, use faces_gone().
struct WriterLiveliness {
    int alive = 0;     ///< matched writers alive now
    int appeared = 0;  ///< writers that became alive since the previous liveliness() call
    int lost = 0;      ///< writers lost since the previous call (crash, exit, lease expiry)
};

}  // namespace fap::transport
