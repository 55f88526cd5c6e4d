// SPDX-License-Identifier: MIT
// Pong side of bench_transport: echoes FAP frames or coded payloads back, or acks whole batches.
#include <chrono>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

#include "fap/error.hpp"
#include "fap/transport/transport.hpp"

namespace {

using namespace std::chrono_literals;
namespace ft = fap::transport;

struct Args {
    std::string mode;  // echo | sink | coded-echo
    std::uint32_t domain = 0;
    std::string face_in;
    std::string face_out;
    std::uint32_t batch = 1000;
};

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string key = argv[i];
        const std::string value = argv[i + 1];
        if (key == "--mode") {
            a.mode = value;
        } else if (key == "--domain") {
            a.domain = static_cast<std::uint32_t>(std::stoul(value));
        } else if (key == "--in") {
            a.face_in = value;
        } else if (key == "--out") {
            a.face_out = value;
        } else if (key == "--batch") {
            a.batch = static_cast<std::uint32_t>(std::stoul(value));
        } else {
            throw fap::InputError("unknown flag " + key);
        }
    }
    return a;
}

// Runs until the ping side's writer is gone (or 10 min, as a safety net).
template <class Reader, class Writer, class OnSample>
void serve(Reader& reader, const Writer& writer, const std::string& face_in, OnSample&& on_sample) {
    // The ping side must see our writer before it pings, or the first pongs go nowhere. Two
    // readers: our own (same topic, other face) and the ping side's.
    if (!writer.wait_for_readers(2, 10s)) {
        throw fap::InputError("no ping reader matched within 10 s");
    }
    std::cout << "ready" << std::endl;
    const auto give_up = std::chrono::steady_clock::now() + 10min;
    bool seen_writer = false;
    while (std::chrono::steady_clock::now() < give_up) {
        if (!reader.wait_for(1s)) {
            continue;
        }
        for (const auto& s : reader.take()) {
            on_sample(s);
        }
        seen_writer = seen_writer || reader.liveliness().alive > 0;
        for (const auto& f : reader.faces_gone()) {
            if (seen_writer && f == face_in) {
                return;
            }
        }
    }
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const Args a = parse(argc, argv);
        ft::Participant participant(a.domain);
        if (a.mode == "coded-echo") {
            ft::CodedReader reader(participant, {ft::Delivery::Reliable, a.face_in});
            ft::CodedWriter writer(participant, a.face_out);
            serve(reader, writer, a.face_in, [&](const ft::CodedSample& s) {
                if (!writer.publish(s.payload)) {
                    throw fap::InputError("pong write timed out");
                }
            });
            return 0;
        }
        ft::FapReader reader(participant, {ft::Delivery::Reliable, a.face_in});
        ft::FapWriter writer(participant, a.face_out);
        const bool sink = a.mode == "sink";
        if (!sink && a.mode != "echo") {
            throw fap::InputError("--mode '" + a.mode + "': expected echo, sink or coded-echo");
        }
        serve(reader, writer, a.face_in, [&](const ft::FapSample& s) {
            if ((!sink || s.frame.frame_number % a.batch == a.batch - 1) &&
                !writer.publish(s.frame)) {
                throw fap::InputError("pong write timed out");
            }
        });
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "bench_transport_peer: error: " << e.what() << '\n';
        return 1;
    }
}
