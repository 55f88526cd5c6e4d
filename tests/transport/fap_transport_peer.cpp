// SPDX-License-Identifier: MIT
// Peer process for the transport tests: subscribes and checks pattern frames, or publishes them,
// optionally with DDS Security (--secure DIR). An endpoint that security refuses prints
// "refused: <why>" and exits 3.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <thread>

#include "fap/error.hpp"
#include "fap/transport/transport.hpp"
#include "frame_pattern.hpp"

namespace {

// DDS_RETCODE_NOT_ALLOWED_BY_SECURITY (dds/ddsrt/retcode.h); this peer sees no dds_* header.
constexpr int kNotAllowedBySecurity = -13;

using namespace std::chrono_literals;
namespace ft = fap::transport;

struct Args {
    std::string mode;
    std::uint32_t domain = 0;
    std::string face;
    std::string secure;        // --secure DIR; empty: plain
    std::uint32_t frames = 0;  // publish: 0 = until killed
    int period_ms = 10;
    int timeout_ms = 10000;
    int hold_ms = 0;
    int wait_readers = 0;
    bool describe = false;
};

Args parse(int argc, char** argv) {
    Args a;
    if (argc < 2) {
        throw fap::UsageError("expected a mode: subscribe | publish");
    }
    a.mode = argv[1];
    for (int i = 2; i < argc; ++i) {
        const std::string key = argv[i];
        if (key == "--describe") {
            a.describe = true;
            continue;
        }
        if (i + 1 >= argc) {
            throw fap::UsageError(key + " needs a value");
        }
        const std::string value = argv[++i];
        if (key == "--domain") {
            a.domain = static_cast<std::uint32_t>(std::stoul(value));
        } else if (key == "--secure") {
            a.secure = value;
        } else if (key == "--face") {
            a.face = value;
        } else if (key == "--frames") {
            a.frames = static_cast<std::uint32_t>(std::stoul(value));
        } else if (key == "--period-ms") {
            a.period_ms = std::stoi(value);
        } else if (key == "--timeout-ms") {
            a.timeout_ms = std::stoi(value);
        } else if (key == "--wait-readers") {
            a.wait_readers = std::stoi(value);
        } else if (key == "--hold-ms") {
            a.hold_ms = std::stoi(value);
        } else {
            throw fap::UsageError("unknown flag " + key);
        }
    }
    return a;
}

ft::Participant join(const Args& a) {
    return ft::Participant(a.domain, std::nullopt,
                           a.secure.empty() ? std::nullopt : std::optional(a.secure));
}

// Prints what it received; exit 0 only for all frames, in order, bit-exact.
int subscribe(const Args& a) {
    ft::Participant participant = join(a);
    ft::FapReader reader(participant, {ft::Delivery::Reliable, a.face});
    std::cout << "ready" << std::endl;
    std::uint32_t received = 0;
    bool in_order = true;
    bool exact = true;
    const auto deadline =
            std::chrono::steady_clock::now() + std::chrono::milliseconds(a.timeout_ms);
    while (received < a.frames && std::chrono::steady_clock::now() < deadline) {
        if (!reader.wait_for(100ms)) {
            continue;
        }
        for (const auto& s : reader.take()) {
            in_order = in_order && s.frame.frame_number == received;
            exact = exact && s.face_id == a.face &&
                    s.frame == fap::transport::testing::pattern_frame(s.frame.frame_number);
            ++received;
        }
    }
    std::cout << "received=" << received << " in_order=" << in_order << " exact=" << exact
              << std::endl;
    std::cout << "rejected_participants=" << ft::security_rejections().participants << std::endl;
    return received == a.frames && in_order && exact ? 0 : 1;
}

// Prints what it sent and the most readers it reached ("published=N max_matched_readers=M").
int publish(const Args& a) {
    ft::Participant participant = join(a);
    ft::FaceDescriptionWriter describer(participant);
    if (a.describe) {
        describer.publish(fap::transport::testing::pattern_description(a.face));
    }
    ft::FapWriter writer(participant, a.face);
    std::cout << "ready" << std::endl;
    if (a.wait_readers > 0 && !writer.wait_for_readers(a.wait_readers, 10s)) {
        std::cerr << "fap_transport_peer: no " << a.wait_readers << " readers within 10 s\n";
        return 1;
    }
    int max_matched = 0;  // readers come and go; the most this writer ever reached
    for (std::uint32_t n = 0; a.frames == 0 || n < a.frames; ++n) {
        max_matched = std::max(max_matched, writer.matched_readers());
        if (!writer.publish(fap::transport::testing::pattern_frame(n))) {
            std::cerr << "fap_transport_peer: frame " << n << " timed out\n";
            return 1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(a.period_ms));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(a.hold_ms));
    std::cout << "published=" << a.frames << " max_matched_readers=" << max_matched << std::endl;
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const Args a = parse(argc, argv);
        if (a.mode == "subscribe") {
            return subscribe(a);
        }
        if (a.mode == "publish") {
            return publish(a);
        }
        throw fap::UsageError("unknown mode '" + a.mode + "', expected subscribe | publish");
    } catch (const ft::TransportError& e) {
        if (e.return_code() == kNotAllowedBySecurity) {
            std::cout << "refused: " << e.what() << std::endl;
            return 3;
        }
        std::cerr << "fap_transport_peer: error: " << e.what() << '\n';
        return 1;
    } catch (const fap::UsageError& e) {
        std::cerr << "fap_transport_peer: error: " << e.what() << '\n';
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "fap_transport_peer: error: " << e.what() << '\n';
        return 1;
    }
}
