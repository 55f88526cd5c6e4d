// SPDX-License-Identifier: MIT
// VmcListener: a loopback UDP socket, liblo's dispatcher, fap::avatar's inverse table.
#include "vmc_listener.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

#include "fap/avatar/vmc_mapping.hpp"
#include "fap/error.hpp"
#include "fap/latency.hpp"

namespace bridge::detail {

VmcListener::VmcListener(const std::string& address, int port) {
    const std::string where = "--from-vmc " + std::to_string(port) + " on '" + address + "'";
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(static_cast<std::uint16_t>(port));
    if (inet_pton(AF_INET, address.c_str(), &sa.sin_addr) != 1) {
        throw fap::UsageError("--listen '" + address +
                              "': expected an IPv4 address such as 127.0.0.1");
    }
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0) {
        const std::string why = std::strerror(errno);
        if (fd_ >= 0) {
            ::close(fd_);
        }
        throw fap::InputError(where + ": cannot bind the UDP port: " + why);
    }
    // liblo's dispatcher needs a server; a Unix socket of our own keeps it off the network.
    unix_path_ = std::filesystem::temp_directory_path() /
                 ("fap_bridge-" + std::to_string(::getpid()) + "-" + std::to_string(port) + ".osc");
    std::error_code ec;
    std::filesystem::remove(unix_path_, ec);
    server_ = lo_server_new_with_proto(unix_path_.c_str(), LO_UNIX, nullptr);
    if (!server_) {
        ::close(fd_);
        throw fap::InputError(where + ": liblo cannot create its dispatcher at '" +
                              unix_path_.string() + "'");
    }
    lo_server_add_method(server_, "/VMC/Ext/Blend/Val", "sf", &VmcListener::on_val, this);
    lo_server_add_method(server_, "/VMC/Ext/Blend/Apply", nullptr, &VmcListener::on_apply, this);
    lo_server_add_method(server_, "/VMC/Ext/Bone/Pos", "sfffffff", &VmcListener::on_bone, this);
}

VmcListener::~VmcListener() {
    lo_server_free(server_);
    std::error_code ec;
    std::filesystem::remove(unix_path_, ec);
    ::close(fd_);
}

int VmcListener::on_val(const char*, const char*, lo_arg** argv, int, lo_message, void* self) {
    auto* l = static_cast<VmcListener*>(self);
    // One name in any spelling: the latest value wins ("JawOpen" after "jawOpen").
    l->blend_[fap::avatar::normalise_name(&argv[0]->s)] = argv[1]->f;
    ++l->values_;
    return 0;
}

int VmcListener::on_bone(const char*, const char*, lo_arg** argv, int, lo_message, void* self) {
    auto* l = static_cast<VmcListener*>(self);
    const std::string_view name = &argv[0]->s;
    const fap::avatar::Quaternion q{argv[4]->f, argv[5]->f, argv[6]->f, argv[7]->f};
    if (name == "Head") {
        l->head_ = q;
        l->head_seen_ = true;
    } else if (name == "LeftEye") {
        l->left_eye_ = q;
        l->eyes_seen_ = true;
    } else if (name == "RightEye") {
        l->right_eye_ = q;
        l->eyes_seen_ = true;
    }
    return 0;
}

int VmcListener::on_apply(const char*, const char*, lo_arg**, int, lo_message, void* self) {
    auto* l = static_cast<VmcListener*>(self);
    fap::FapFrame f = fap::avatar::from_blend(l->blend_);
    if (l->head_seen_) {
        const auto a = fap::avatar::head_angles(l->head_);
        f.set(48, a.pitch);
        f.set(49, a.yaw);
        f.set(50, a.roll);
    }
    if (l->eyes_seen_) {
        const auto le = fap::avatar::eye_angles(l->left_eye_);
        const auto re = fap::avatar::eye_angles(l->right_eye_);
        f.set(23, le.yaw);
        f.set(25, le.pitch);
        f.set(24, re.yaw);
        f.set(26, re.pitch);
    }
    f.timestamp_ns = fap::source_time_now_ns();
    l->ready_.push_back(f);
    return 0;
}

std::vector<fap::FapFrame> VmcListener::poll(std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) > 0) {
        std::array<std::uint8_t, 65536> buf{};
        for (;;) {
            const ssize_t n = ::recv(fd_, buf.data(), buf.size(), MSG_DONTWAIT);
            if (n <= 0) {
                break;
            }
            ++datagrams_;
            // Time tags are the sender's: dispatch now, whatever they say (a clock ahead of ours
            // would otherwise hold the bundle in liblo's queue).
            if (n >= 16 && std::memcmp(buf.data(), "#bundle", 8) == 0) {
                std::memset(buf.data() + 8, 0, 7);
                buf[15] = 1;  // OSC "immediately"
            }
            // A malformed datagram is dropped by liblo (a negative return): VMC says ignore it.
            (void)lo_server_dispatch_data(server_, buf.data(), static_cast<std::size_t>(n));
        }
    }
    std::vector<fap::FapFrame> out;
    out.swap(ready_);
    return out;
}

}  // namespace bridge::detail
