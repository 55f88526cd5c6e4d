// SPDX-License-Identifier: MIT
// VmcSender: one FAP frame -> VMC over OSC (liblo): the bundles of one frame, split under 1200 B.
#pragma once

#include <lo/lo.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fap/avatar/vmc_mapping.hpp"
#include "fap/fap_frame.hpp"

namespace bridge::detail {

/// The largest bundle sent, as Virtual Motion Capture splits its bundles (a datagram that fits an
/// Ethernet MTU with room for IP and UDP headers).
inline constexpr std::size_t kMaxBundleBytes = 1200;

/// One frame's OSC bundles, serialised. In order: /VMC/Ext/OK, /VMC/Ext/T, /VMC/Ext/Bone/Pos for
/// Head (and LeftEye / RightEye when FAPs 23-26 are sent), every /VMC/Ext/Blend/Val of the set,
/// and /VMC/Ext/Blend/Apply last, once ("after all have been sent"). A bundle that would pass
/// kMaxBundleBytes is closed and the next one goes on; all carry the same time tag.
class FrameBundles {
public:
    FrameBundles() = default;
    ~FrameBundles();
    FrameBundles(FrameBundles&&) noexcept = default;
    FrameBundles& operator=(FrameBundles&&) noexcept = default;

    [[nodiscard]] std::size_t count() const { return bundles_.size(); }
    /// The datagram bundle `i` is (lo_bundle_serialise).
    [[nodiscard]] std::vector<std::uint8_t> serialised(std::size_t i) const;
    /// All datagrams' bytes (OSC; UDP and IP headers not counted).
    [[nodiscard]] std::size_t bytes() const;

private:
    friend FrameBundles vmc_bundles(const fap::FapFrame&, fap::avatar::NameSet, bool, double,
                                    std::int64_t);
    friend class VmcSender;
    struct Free {
        void operator()(lo_bundle b) const { lo_bundle_free_recursive(b); }
    };
    std::vector<std::unique_ptr<std::remove_pointer_t<lo_bundle>, Free>> bundles_;
};

/// `tracking_ok`: the V2.7 tracking status of /VMC/Ext/OK (1 = a face is tracked, 0 = lost).
/// `seconds`: /VMC/Ext/T, the sender's time since it started. `source_ns`: the bundle time tag
/// (a source time, CLOCK_REALTIME ns).
[[nodiscard]] FrameBundles vmc_bundles(const fap::FapFrame& frame, fap::avatar::NameSet names,
                                       bool tracking_ok, double seconds, std::int64_t source_ns);

/// Sends bundles to a UDP host:port through liblo.
class VmcSender {
public:
    /// Throws fap::InputError naming --to / --vmc-port when liblo cannot make the address.
    VmcSender(const std::string& host, int port);
    ~VmcSender();
    VmcSender(const VmcSender&) = delete;
    VmcSender& operator=(const VmcSender&) = delete;

    /// Sends each bundle as one datagram; throws fap::InputError with liblo's message when the
    /// kernel refuses (an unreachable network). A receiver that is not there is not an error
    /// (UDP).
    void send(const FrameBundles& frame);

private:
    lo_address address_;
    std::string where_;
};

}  // namespace bridge::detail
