// SPDX-License-Identifier: MIT
// Peer process for the transport tests and the system scripts: publishes frames (the test
// pattern or a .fap file, raw or coded) or subscribes, checks and counts them per face,
// optionally with DDS Security (--secure DIR). An endpoint that security refuses prints
// "refused: <why>" and exits 3. Run without arguments for the flags.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fap/error.hpp"
#include "fap/fap_codec.hpp"
#include "fap/fap_file.hpp"
#include "fap/transport/transport.hpp"
#include "frame_pattern.hpp"

namespace {

// DDS_RETCODE_NOT_ALLOWED_BY_SECURITY (dds/ddsrt/retcode.h); this peer sees no dds_* header.
constexpr int kNotAllowedBySecurity = -13;

using namespace std::chrono_literals;
namespace ft = fap::transport;
using Clock = std::chrono::steady_clock;  // CLOCK_MONOTONIC: one clock for every namespace

constexpr const char* kUsage = R"(usage: fap_transport_peer publish|subscribe [flags]
 both:      --domain N  --dds-config FILE  --secure DIR  --delivery reliable|best-effort
            --coded (CodedStream through FapEncoder/FapDecoder; default the raw FapStream)
            --fap FILE (frames of this .fap, looped; default the test pattern)
            --send-time (timestamps are the publisher's clock: the subscriber measures latency)
 publish:   --face ID  --frames N (0: until killed)  --period-ms MS  --wait-readers N
            --timeout-ms MS (for the readers)  --idle-ms MS (after they match)  --hold-ms MS
            --describe  --fap-quant Q  --intra-period N  --count-interface IF  --summary-json F
            --verbose (stderr: "streaming" when the first frame goes, "sent N" after the last)
 subscribe: --face ID (only that face) | --faces A,B,... (every face; these are expected)
            --frames N (per face)  --until-gone (stop when the faces have gone, not at N)
            --timeout-ms MS  --summary-json FILE
)";

struct Args {
    std::string mode;
    std::uint32_t domain = 0;
    std::string dds_config;
    std::string secure;  // --secure DIR; empty: plain
    ft::Delivery delivery = ft::Delivery::Reliable;
    bool coded = false;
    std::string fap_file;
    bool send_time = false;
    std::string face;
    std::vector<std::string> faces;  // subscribe --faces
    std::uint32_t frames = 0;        // publish: 0 = until killed; subscribe: per face
    int period_ms = 10;
    int timeout_ms = 10000;
    int idle_ms = 0;
    int hold_ms = 0;
    int wait_readers = 0;
    bool describe = false;
    int fap_quant = 1;
    int intra_period = 25;
    std::string count_interface;
    std::string summary_json;
    bool until_gone = false;
    bool verbose = false;
};

std::vector<std::string> split_commas(const std::string& list) {
    std::vector<std::string> out;
    std::stringstream s(list);
    for (std::string item; std::getline(s, item, ',');) {
        if (!item.empty()) {
            out.push_back(item);
        }
    }
    return out;
}

int to_int(const std::string& key, const std::string& value, int lo, int hi) {
    try {
        std::size_t used = 0;
        const long v = std::stol(value, &used);
        if (used == value.size() && v >= lo && v <= hi) {
            return static_cast<int>(v);
        }
    } catch (const std::exception&) {
    }
    throw fap::UsageError(key + " must be an integer in [" + std::to_string(lo) + "," +
                          std::to_string(hi) + "], got '" + value + "'");
}

Args parse(int argc, char** argv) {
    if (argc < 2) {
        throw fap::UsageError(std::string("expected a mode: subscribe | publish\n") + kUsage);
    }
    Args a;
    a.mode = argv[1];
    const std::set<std::string> switches{"--describe", "--coded", "--send-time", "--until-gone",
                                         "--verbose"};
    constexpr int kMax = std::numeric_limits<int>::max();
    for (int i = 2; i < argc; ++i) {
        const std::string key = argv[i];
        if (switches.count(key) != 0) {
            a.describe = a.describe || key == "--describe";
            a.coded = a.coded || key == "--coded";
            a.send_time = a.send_time || key == "--send-time";
            a.until_gone = a.until_gone || key == "--until-gone";
            a.verbose = a.verbose || key == "--verbose";
            continue;
        }
        if (i + 1 >= argc) {
            throw fap::UsageError(key + " needs a value");
        }
        const std::string value = argv[++i];
        if (key == "--domain") {
            a.domain = static_cast<std::uint32_t>(to_int(key, value, 0, 230));
        } else if (key == "--dds-config") {
            a.dds_config = value;
        } else if (key == "--secure") {
            a.secure = value;
        } else if (key == "--delivery") {
            if (value != "reliable" && value != "best-effort") {
                throw fap::UsageError("--delivery must be reliable or best-effort, got '" + value +
                                      "'");
            }
            a.delivery = value == "reliable" ? ft::Delivery::Reliable : ft::Delivery::BestEffort;
        } else if (key == "--fap") {
            a.fap_file = value;
        } else if (key == "--face") {
            a.face = value;
        } else if (key == "--faces") {
            a.faces = split_commas(value);
        } else if (key == "--frames") {
            a.frames = static_cast<std::uint32_t>(to_int(key, value, 0, kMax));
        } else if (key == "--period-ms") {
            a.period_ms = to_int(key, value, 0, 60000);
        } else if (key == "--timeout-ms") {
            a.timeout_ms = to_int(key, value, 0, kMax);
        } else if (key == "--idle-ms") {
            a.idle_ms = to_int(key, value, 0, kMax);
        } else if (key == "--wait-readers") {
            a.wait_readers = to_int(key, value, 0, 1000);
        } else if (key == "--hold-ms") {
            a.hold_ms = to_int(key, value, 0, kMax);
        } else if (key == "--fap-quant") {
            a.fap_quant = to_int(key, value, 0, 31);
        } else if (key == "--intra-period") {
            a.intra_period = to_int(key, value, 0, kMax);
        } else if (key == "--count-interface") {
            a.count_interface = value;
        } else if (key == "--summary-json") {
            a.summary_json = value;
        } else {
            throw fap::UsageError("unknown flag " + key + "\n" + kUsage);
        }
    }
    if (!a.face.empty() && !a.faces.empty()) {
        throw fap::UsageError("--face and --faces exclude each other");
    }
    return a;
}

ft::Participant join(const Args& a) {
    return ft::Participant(a.domain,
                           a.dds_config.empty() ? std::nullopt : std::optional(a.dds_config),
                           a.secure.empty() ? std::nullopt : std::optional(a.secure));
}

std::int64_t now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
            .count();
}

// Frame n of what the publisher sends: the test pattern, or the .fap file's frames looped,
// numbered 0, 1, 2 ... with a regular timestamp (the publisher may replace it with its clock).
class FrameSource {
public:
    explicit FrameSource(const std::string& fap_file) {
        if (!fap_file.empty()) {
            anim_ = fap::read_fap_file(fap_file);
            if (anim_->frames.empty()) {
                throw fap::InputError("--fap '" + fap_file + "': no frames");
            }
        }
    }
    [[nodiscard]] fap::FapFrame frame(std::uint32_t n) const {
        if (!anim_) {
            return ft::testing::pattern_frame(n);
        }
        fap::FapFrame f = anim_->frames[n % anim_->frames.size()];
        f.frame_number = n;
        f.timestamp_ns = std::llround(static_cast<double>(n) * 1e9 / anim_->fps);
        return f;
    }

private:
    std::optional<fap::FapAnimation> anim_;
};

// True when `got` is `want` as it comes out of the channel: bit-exact raw; coded within the
// coder's error (FAP values within half a step, or a step next to the int32 limits; the rest
// exact). The timestamp is ignored when the publisher stamps its own clock.
bool matches(const fap::FapFrame& want, const fap::FapFrame& got, std::optional<int> fap_quant,
             bool ignore_timestamp) {
    if (got.frame_number != want.frame_number || got.mask != want.mask ||
        got.viseme != want.viseme || got.expression != want.expression ||
        (!ignore_timestamp && got.timestamp_ns != want.timestamp_ns)) {
        return false;
    }
    for (int fap = 3; fap <= fap::kNumFaps; ++fap) {
        const std::int64_t w = want.value(fap);
        const std::int64_t err = std::abs(w - got.value(fap));
        if (!fap_quant) {
            if (err != 0) {
                return false;
            }
            continue;
        }
        const std::int64_t step = fap::fap_step(fap, *fap_quant);
        const bool near_limit = std::numeric_limits<std::int32_t>::max() - std::abs(w) < step;
        if (2 * err > step && !(near_limit && err <= step)) {
            return false;
        }
    }
    return true;
}

// CPU seconds this process used so far (utime + stime of /proc/self/stat).
double cpu_seconds() {
    std::ifstream in("/proc/self/stat");
    std::string line;
    std::getline(in, line);
    std::istringstream s(line.substr(line.rfind(')') + 2));  // fields from 3 on
    std::string field;
    long long ticks = 0;
    for (int i = 3; i <= 15 && s >> field; ++i) {
        if (i >= 14) {
            ticks += std::stoll(field);
        }
    }
    return static_cast<double>(ticks) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

struct LinkCounters {
    long long rx_bytes = 0, rx_packets = 0, tx_bytes = 0, tx_packets = 0;
};

// The counters `ip -s link` shows for `name` in this process's network namespace
// (/proc/net/dev: link-layer bytes, i.e. Ethernet + IP + UDP + RTPS for a veth).
LinkCounters link_counters(const std::string& name) {
    std::ifstream in("/proc/net/dev");
    for (std::string line; std::getline(in, line);) {
        const auto colon = line.find(':');
        if (colon == std::string::npos) {
            continue;
        }
        std::string iface = line.substr(0, colon);
        iface.erase(0, iface.find_first_not_of(' '));
        if (iface != name) {
            continue;
        }
        std::istringstream s(line.substr(colon + 1));
        LinkCounters c;
        long long skip = 0;
        s >> c.rx_bytes >> c.rx_packets;
        for (int i = 0; i < 6; ++i) {
            s >> skip;
        }
        s >> c.tx_bytes >> c.tx_packets;
        return c;
    }
    throw fap::InputError("--count-interface '" + name + "': no such interface in /proc/net/dev");
}

nlohmann::ordered_json counters_json(const LinkCounters& from, const LinkCounters& to) {
    return {{"tx_bytes", to.tx_bytes - from.tx_bytes},
            {"tx_packets", to.tx_packets - from.tx_packets},
            {"rx_bytes", to.rx_bytes - from.rx_bytes},
            {"rx_packets", to.rx_packets - from.rx_packets}};
}

void write_json(const std::string& path, const nlohmann::ordered_json& j) {
    std::ofstream out(path);
    out << j.dump(2) << '\n';
    if (!out.flush()) {
        throw fap::InputError("cannot write --summary-json '" + path + "'");
    }
}

nlohmann::ordered_json latency_json(std::vector<double> ms) {
    std::sort(ms.begin(), ms.end());
    const auto at = [&](double p) {
        return ms.empty() ? 0.0
                          : ms[static_cast<std::size_t>(p * static_cast<double>(ms.size() - 1))];
    };
    return {{"median", at(0.5)}, {"p99", at(0.99)}, {"max", at(1.0)}, {"count", ms.size()}};
}

// What one face's subscriber saw. Frame numbers start at 0 on every publisher here, so the
// frames missing from 0 to the newest one shown, or to the last one sent when the count is
// known (`sent`, --frames), are the frames lost.
struct FaceTally {
    std::uint32_t received = 0;  // frames shown (coded: decoded)
    std::optional<std::uint32_t> newest;
    bool in_order = true;  // never an older (or the same) frame after a newer one
    bool exact = true;
    std::uint32_t longest_gap = 0;  // most frames missing in a row
    // coded only
    std::optional<std::uint32_t> last_sequence;
    fap::FapDecoder decoder;
    std::uint32_t packets_lost = 0;  // sequence numbers that never arrived
    std::uint32_t resyncs = 0;       // back in sync at an intra packet after a loss
    std::uint32_t skipped = 0;       // arrived, but predicted from a lost packet
    std::uint32_t decode_errors = 0;
    bool out_of_sync = false;
    bool gone = false;

    [[nodiscard]] std::uint32_t expected(std::uint32_t sent) const {
        return std::max(sent, newest ? *newest + 1 : 0);
    }
    [[nodiscard]] std::uint32_t lost(std::uint32_t sent) const {
        return expected(sent) > received ? expected(sent) - received : 0;
    }
    [[nodiscard]] std::uint32_t longest_gap_to(std::uint32_t sent) const {
        return std::max(longest_gap, expected(sent) - (newest ? *newest + 1 : 0));
    }

    void show(const fap::FapFrame& f, const fap::FapFrame& expected, std::optional<int> quant,
              bool ignore_timestamp) {
        if (newest && f.frame_number <= *newest) {
            in_order = false;
        } else {
            longest_gap = std::max(longest_gap, f.frame_number - (newest ? *newest + 1 : 0));
            newest = f.frame_number;
        }
        exact = exact && matches(expected, f, quant, ignore_timestamp);
        ++received;
    }

    // A coded packet: after a gap in the sequence numbers the predicted packets that follow
    // would decode into a wrong face, so the decoder waits for the next intra packet.
    std::optional<fap::FapFrame> decode(const ft::CodedSample& s) {
        if (last_sequence && s.sequence <= *last_sequence) {
            ++skipped;  // a duplicate or a late packet: the decoder has moved past it
            return std::nullopt;
        }
        if (last_sequence && s.sequence != *last_sequence + 1) {
            packets_lost += s.sequence - *last_sequence - 1;
            out_of_sync = true;
            decoder.reset();
        }
        last_sequence = s.sequence;
        if (!decoder.has_reference() && !fap::FapDecoder::is_intra_packet(s.payload)) {
            ++skipped;
            return std::nullopt;
        }
        try {
            fap::FapFrame f = decoder.decode(s.payload);
            if (std::exchange(out_of_sync, false)) {
                ++resyncs;
            }
            return f;
        } catch (const fap::InputError&) {
            ++decode_errors;
            out_of_sync = true;
            return std::nullopt;
        }
    }
};

// Subscribes until every expected face got --frames frames (with --until-gone: until every
// face seen has gone, its frames counted against --frames), or --timeout-ms passes. Prints
// "received=N in_order=B exact=B" (all faces), writes the per-face summary with --summary-json;
// exit 0 only for every frame of every expected face, in order and as sent.
int subscribe(const Args& a) {
    ft::Participant participant = join(a);
    ft::ReaderOptions options{a.delivery, std::nullopt};
    std::vector<std::string> expected = a.faces;
    if (!a.face.empty()) {
        options.face_id = a.face;
        expected = {a.face};
    }
    std::optional<ft::FapReader> raw;
    std::optional<ft::CodedReader> coded;
    if (a.coded) {
        coded.emplace(participant, options);
    } else {
        raw.emplace(participant, options);
    }
    const FrameSource source(a.fap_file);
    std::map<std::string, FaceTally> faces;
    for (const auto& id : expected) {
        faces[id];
    }
    std::vector<double> latency_ms;
    std::cout << "ready" << std::endl;

    const auto on_frame = [&](const std::string& id, const fap::FapFrame& f,
                              std::optional<int> quant) {
        if (a.send_time) {
            latency_ms.push_back(static_cast<double>(now_ns() - f.timestamp_ns) / 1e6);
        }
        faces[id].show(f, source.frame(f.frame_number), quant, a.send_time);
    };
    const auto drain = [&] {
        if (coded) {
            for (const auto& s : coded->take()) {
                FaceTally& t = faces[s.face_id];
                if (auto f = t.decode(s)) {
                    on_frame(s.face_id, *f, t.decoder.fap_quant());
                }
            }
            for (const auto& id : coded->faces_gone()) {
                faces[id].gone = true;
            }
        } else {
            for (const auto& s : raw->take()) {
                on_frame(s.face_id, s.frame, std::nullopt);
            }
            for (const auto& id : raw->faces_gone()) {
                faces[id].gone = true;
            }
        }
    };
    const auto done = [&] {
        if (faces.empty()) {
            return false;
        }
        const bool all_frames =
                a.frames > 0 && !expected.empty() &&
                std::all_of(expected.begin(), expected.end(),
                            [&](const std::string& id) { return faces[id].received >= a.frames; });
        const bool all_gone =
                a.until_gone && std::all_of(faces.begin(), faces.end(),
                                            [](const auto& f) { return f.second.gone; });
        return a.until_gone ? all_gone : all_frames;
    };
    const auto deadline = Clock::now() + std::chrono::milliseconds(a.timeout_ms);
    while (!done() && Clock::now() < deadline) {
        const bool woke = coded ? coded->wait_for(100ms) : raw->wait_for(100ms);
        if (woke) {
            drain();
        }
    }

    std::uint32_t received = 0;
    std::uint32_t lost = 0;
    bool in_order = true;
    bool exact = true;
    nlohmann::ordered_json per_face = nlohmann::ordered_json::object();
    for (const auto& [id, t] : faces) {
        received += t.received;
        lost += t.lost(a.frames);
        in_order = in_order && t.in_order;
        exact = exact && t.exact;
        nlohmann::ordered_json f{{"received", t.received},
                                 {"lost", t.lost(a.frames)},
                                 {"resyncs", t.resyncs},
                                 {"in_order", t.in_order},
                                 {"exact", t.exact},
                                 {"newest", t.newest ? *t.newest : 0},
                                 {"longest_gap", t.longest_gap_to(a.frames)}};
        if (a.coded) {
            f["packets_lost"] = t.packets_lost;
            f["skipped"] = t.skipped;
            f["decode_errors"] = t.decode_errors;
        }
        per_face[id] = f;
    }
    std::cout << "received=" << received << " in_order=" << in_order << " exact=" << exact
              << std::endl;
    std::cout << "rejected_participants=" << ft::security_rejections().participants << std::endl;
    if (!a.summary_json.empty()) {
        nlohmann::ordered_json j{
                {"wire", a.coded ? "coded" : "raw"},
                {"delivery", a.delivery == ft::Delivery::Reliable ? "reliable" : "best-effort"},
                {"samples_received", received},
                {"frames_lost", lost},
                {"in_order", in_order},
                {"exact", exact}};
        if (a.send_time) {
            j["latency_ms"] = latency_json(latency_ms);
        }
        j["faces"] = per_face;
        write_json(a.summary_json, j);
    }
    const bool complete = std::all_of(expected.begin(), expected.end(), [&](const std::string& id) {
        return faces[id].received == a.frames && faces[id].lost(a.frames) == 0;
    });
    return complete && in_order && exact ? 0 : 1;
}

// Publishes --frames frames every --period-ms (on a fixed schedule) and prints
// "published=N max_matched_readers=M". A coded writer sends an intra packet whenever a new
// reader matches, so a late joiner decodes at once.
int publish(const Args& a) {
    ft::Participant participant = join(a);
    ft::FaceDescriptionWriter describer(participant);
    if (a.describe) {
        describer.publish(ft::testing::pattern_description(a.face));
    }
    // Reliable: long enough that a retransmission at 5 % loss never drops a frame.
    const ft::WriterOptions options{a.delivery, 1000ms};
    std::optional<ft::FapWriter> raw;
    std::optional<ft::CodedWriter> coded;
    std::optional<fap::FapEncoder> encoder;
    if (a.coded) {
        coded.emplace(participant, a.face, options);
        encoder.emplace(fap::CodecConfig{a.fap_quant, a.intra_period,
                                         std::int64_t{a.period_ms} * 1'000'000});
    } else {
        raw.emplace(participant, a.face, options);
    }
    const auto matched = [&] { return coded ? coded->matched_readers() : raw->matched_readers(); };
    const FrameSource source(a.fap_file);
    std::cout << "ready" << std::endl;
    if (a.wait_readers > 0) {
        const auto timeout = std::chrono::milliseconds(a.timeout_ms);
        const bool all = coded ? coded->wait_for_readers(a.wait_readers, timeout)
                               : raw->wait_for_readers(a.wait_readers, timeout);
        if (!all) {
            std::cerr << "fap_transport_peer: no " << a.wait_readers << " readers within "
                      << a.timeout_ms << " ms\n";
            return 1;
        }
    }
    if (!a.count_interface.empty()) {
        std::this_thread::sleep_for(1s);  // discovery's last exchanges are not the background
    }
    const LinkCounters idle0 =
            a.count_interface.empty() ? LinkCounters{} : link_counters(a.count_interface);
    std::this_thread::sleep_for(std::chrono::milliseconds(a.idle_ms));
    const LinkCounters idle1 =
            a.count_interface.empty() ? LinkCounters{} : link_counters(a.count_interface);

    if (a.verbose) {
        std::cerr << "fap_transport_peer: streaming to " << matched() << " readers" << std::endl;
    }
    const double cpu0 = cpu_seconds();
    const auto t0 = Clock::now();
    const auto period = std::chrono::milliseconds(a.period_ms);
    auto next = t0;
    int max_matched = 0;  // readers come and go; the most this writer ever reached
    int last_matched = 0;
    std::size_t payload_bytes = 0;
    std::uint32_t sent = 0;
    for (; a.frames == 0 || sent < a.frames; ++sent) {
        std::this_thread::sleep_until(next);
        next += period;
        const int now_matched = matched();
        fap::FapFrame f = source.frame(sent);
        if (a.send_time) {
            f.timestamp_ns = now_ns();
        }
        bool ok = false;
        if (coded) {
            if (now_matched > last_matched) {
                encoder->force_intra();
            }
            const auto packet = encoder->encode(f);
            payload_bytes += packet.size();
            ok = coded->publish(packet);
        } else {
            ok = raw->publish(f);
        }
        max_matched = std::max(max_matched, now_matched);
        last_matched = now_matched;
        if (!ok) {
            std::cerr << "fap_transport_peer: frame " << sent << " timed out\n";
            return 1;
        }
    }
    // One more period: the last frame's acknowledgements belong to the stream.
    std::this_thread::sleep_until(next);
    const double stream_s = std::chrono::duration<double>(Clock::now() - t0).count();
    const double cpu_s = cpu_seconds() - cpu0;
    if (a.verbose) {
        std::cerr << "fap_transport_peer: sent " << sent << std::endl;
    }
    if (!a.summary_json.empty()) {
        nlohmann::ordered_json j{{"wire", a.coded ? "coded" : "raw"},
                                 {"published", sent},
                                 {"max_matched_readers", max_matched},
                                 {"stream_s", stream_s},
                                 {"cpu_s", cpu_s}};
        if (coded) {
            j["payload_bytes_per_frame"] =
                    sent > 0 ? static_cast<double>(payload_bytes) / sent : 0.0;
        }
        if (!a.count_interface.empty()) {
            j["interface"] = a.count_interface;
            j["idle"] = counters_json(idle0, idle1);
            j["idle"]["seconds"] = a.idle_ms / 1000.0;
            j["stream"] = counters_json(idle1, link_counters(a.count_interface));
            j["stream"]["seconds"] = stream_s;
        }
        write_json(a.summary_json, j);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(a.hold_ms));
    std::cout << "published=" << sent << " max_matched_readers=" << max_matched << std::endl;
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
