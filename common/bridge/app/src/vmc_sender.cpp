// SPDX-License-Identifier: MIT
// VMC bundles through liblo's message and bundle builders; no OSC byte is written by hand.
#include "vmc_sender.hpp"

#include <lo/lo.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string_view>

#include "fap/avatar/unity_pose.hpp"
#include "fap/error.hpp"

namespace bridge::detail {
namespace {

// Nominal local positions (metres, Unity axes) of the bones VMC names, for receivers that apply
// positions too: the head above the neck, the eyes in front of and beside the head's origin.
constexpr float kHeadPos[3] = {0.0f, 0.1f, 0.0f};
constexpr float kLeftEyePos[3] = {-0.03f, 0.06f, 0.08f};  // the avatar's own left is -X
constexpr float kRightEyePos[3] = {0.03f, 0.06f, 0.08f};

struct Message {
    std::string path;
    lo_message m;
};

lo_message bone(const char* name, const float* p, const fap::avatar::Quaternion& q) {
    lo_message m = lo_message_new();
    lo_message_add_string(m, name);
    for (int i = 0; i < 3; ++i) {
        lo_message_add_float(m, p[i]);
    }
    lo_message_add_float(m, static_cast<float>(q.x));
    lo_message_add_float(m, static_cast<float>(q.y));
    lo_message_add_float(m, static_cast<float>(q.z));
    lo_message_add_float(m, static_cast<float>(q.w));
    return m;
}

lo_timetag timetag(std::int64_t ns) {
    lo_timetag t;
    const std::int64_t s = ns / 1'000'000'000;
    const std::int64_t rest = ns % 1'000'000'000;
    t.sec = static_cast<std::uint32_t>(s + 2'208'988'800LL);  // NTP epoch 1900
    t.frac =
            static_cast<std::uint32_t>((static_cast<std::uint64_t>(rest) << 32) / 1'000'000'000ULL);
    return t;
}

}  // namespace

FrameBundles::~FrameBundles() = default;

std::vector<std::uint8_t> FrameBundles::serialised(std::size_t i) const {
    std::size_t n = 0;
    void* data = lo_bundle_serialise(bundles_.at(i).get(), nullptr, &n);
    if (!data) {
        throw std::logic_error("lo_bundle_serialise failed");
    }
    std::vector<std::uint8_t> out(static_cast<std::uint8_t*>(data),
                                  static_cast<std::uint8_t*>(data) + n);
    std::free(data);
    return out;
}

std::size_t FrameBundles::bytes() const {
    std::size_t n = 0;
    for (const auto& b : bundles_) {
        n += lo_bundle_length(b.get());
    }
    return n;
}

FrameBundles vmc_bundles(const fap::FapFrame& frame, fap::avatar::NameSet names, bool tracking_ok,
                         double seconds, std::int64_t source_ns) {
    std::vector<Message> messages;
    {
        // loaded, calibration state 3 (done), mode 0 (normal), tracking status (V2.7)
        lo_message ok = lo_message_new();
        lo_message_add_int32(ok, 1);
        lo_message_add_int32(ok, 3);
        lo_message_add_int32(ok, 0);
        lo_message_add_int32(ok, tracking_ok ? 1 : 0);
        messages.push_back({"/VMC/Ext/OK", ok});
        lo_message t = lo_message_new();
        lo_message_add_float(t, static_cast<float>(seconds));
        messages.push_back({"/VMC/Ext/T", t});
    }
    messages.push_back(
            {"/VMC/Ext/Bone/Pos", bone("Head", kHeadPos, fap::avatar::head_rotation(frame))});
    if (frame.has(23) || frame.has(24) || frame.has(25) || frame.has(26)) {
        messages.push_back({"/VMC/Ext/Bone/Pos",
                            bone("LeftEye", kLeftEyePos, fap::avatar::eye_rotation(frame, true))});
        messages.push_back({"/VMC/Ext/Bone/Pos", bone("RightEye", kRightEyePos,
                                                      fap::avatar::eye_rotation(frame, false))});
    }
    for (const auto& v : fap::avatar::to_blend(frame, names)) {
        lo_message m = lo_message_new();
        lo_message_add_string(m, std::string(v.name).c_str());
        lo_message_add_float(m, v.value);
        messages.push_back({"/VMC/Ext/Blend/Val", m});
    }
    messages.push_back({"/VMC/Ext/Blend/Apply", lo_message_new()});

    const lo_timetag tag = timetag(source_ns);
    FrameBundles out;
    out.bundles_.emplace_back(lo_bundle_new(tag));
    for (const Message& m : messages) {
        // An element is its 4-byte size and the message.
        lo_bundle current = out.bundles_.back().get();
        const std::size_t add = 4 + lo_message_length(m.m, m.path.c_str());
        if (lo_bundle_count(current) > 0 && lo_bundle_length(current) + add > kMaxBundleBytes) {
            out.bundles_.emplace_back(lo_bundle_new(tag));
            current = out.bundles_.back().get();
        }
        lo_bundle_add_message(current, m.path.c_str(), m.m);
    }
    return out;
}

VmcSender::VmcSender(const std::string& host, int port)
    : address_(lo_address_new_with_proto(LO_UDP, host.c_str(), std::to_string(port).c_str())),
      where_(host + ":" + std::to_string(port)) {
    if (!address_) {
        throw fap::InputError("--to '" + host + "' --vmc-port " + std::to_string(port) +
                              ": not an address liblo can send UDP to");
    }
}

VmcSender::~VmcSender() { lo_address_free(address_); }

void VmcSender::send(const FrameBundles& frame) {
    for (const auto& b : frame.bundles_) {
        if (lo_send_bundle(address_, b.get()) < 0 && lo_address_errno(address_) != ECONNREFUSED) {
            throw fap::InputError("sending VMC to " + where_ + ": " + lo_address_errstr(address_));
        }
    }
}

}  // namespace bridge::detail
