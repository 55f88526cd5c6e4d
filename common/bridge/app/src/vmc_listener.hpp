// SPDX-License-Identifier: MIT
// VmcListener: VMC over OSC from a UDP port -> FAP frames, one per /VMC/Ext/Blend/Apply.
#pragma once

#include <lo/lo.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "fap/avatar/unity_pose.hpp"
#include "fap/fap_frame.hpp"

namespace bridge::detail {

/// Binds a UDP socket of its own to `address`:`port` (127.0.0.1 unless told), and hands every
/// datagram to liblo's dispatcher (a liblo server on a private Unix socket, which never listens
/// on the network), so bundles, nested bundles and type checks are liblo's. The Blend/Val values
/// and the Head / eye bones accumulate; each Blend/Apply yields a frame (fap::avatar::from_blend
/// of every value so far, the head and eyes from the last bones).
class VmcListener {
public:
    /// Throws fap::InputError naming --from-vmc / --listen when the socket cannot be bound.
    VmcListener(const std::string& address, int port);
    ~VmcListener();
    VmcListener(const VmcListener&) = delete;
    VmcListener& operator=(const VmcListener&) = delete;

    /// Waits up to `timeout` for datagrams and dispatches all that are there; returns the frames
    /// the Applies among them made (timestamp = the receive time, CLOCK_REALTIME).
    [[nodiscard]] std::vector<fap::FapFrame> poll(std::chrono::milliseconds timeout);

    [[nodiscard]] std::uint64_t datagrams() const { return datagrams_; }
    [[nodiscard]] std::uint64_t values() const { return values_; }
    /// Every Blend/Val value received so far, by normalised name (fap::avatar::normalise_name).
    [[nodiscard]] const std::map<std::string, float, std::less<>>& blend() const { return blend_; }

private:
    static int on_val(const char*, const char*, lo_arg**, int, lo_message, void*);
    static int on_apply(const char*, const char*, lo_arg**, int, lo_message, void*);
    static int on_bone(const char*, const char*, lo_arg**, int, lo_message, void*);

    int fd_ = -1;
    std::filesystem::path unix_path_;
    lo_server server_ = nullptr;
    std::map<std::string, float, std::less<>> blend_;
    bool head_seen_ = false;
    fap::avatar::Quaternion head_;
    bool eyes_seen_ = false;
    fap::avatar::Quaternion left_eye_, right_eye_;
    std::vector<fap::FapFrame> ready_;
    std::uint64_t datagrams_ = 0;
    std::uint64_t values_ = 0;
};

}  // namespace bridge::detail
