// SPDX-License-Identifier: MIT
// StreamWaitSet: one blocking wait over a raw and a coded stream reader (a player takes either).
#pragma once

#include <chrono>
#include <memory>

#include "fap/transport/coded_stream.hpp"
#include "fap/transport/fap_stream.hpp"
#include "fap/transport/participant.hpp"

namespace fap::transport {

/// Waits on a FapReader and a CodedReader at once, so a player that takes each face from whichever
/// stream it is sent on (raw or coded) wakes as soon as either has something. Both readers must
/// outlive it; use it from their thread.
class StreamWaitSet {
public:
    /// Throws TransportError if DDS cannot create the waitset.
    StreamWaitSet(Participant& participant, FapReader& raw, CodedReader& coded);
    ~StreamWaitSet();
    StreamWaitSet(const StreamWaitSet&) = delete;
    StreamWaitSet& operator=(const StreamWaitSet&) = delete;

    /// As FapReader::wait_for, over both readers: true as soon as either has samples for its
    /// take(), or a face went away or writer liveliness changed on either; false on timeout.
    [[nodiscard]] bool wait_for(std::chrono::milliseconds timeout);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace fap::transport
