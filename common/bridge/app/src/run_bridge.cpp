// SPDX-License-Identifier: MIT
// The two directions: FAPs (.fap / DDS) -> VMC, and VMC -> FAPs (DDS / .fap).
#include <chrono>
#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "bridge/bridge_app.hpp"
#include "bridge_dds.hpp"
#include "fap/avatar/vmc_mapping.hpp"
#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/latency.hpp"
#include "fap/program/stop_signals.hpp"
#include "fap/run_files.hpp"
#include "vmc_listener.hpp"
#include "vmc_sender.hpp"

namespace bridge {
namespace {

using Clock = std::chrono::steady_clock;
using detail::DdsSettings;
using detail::FrameBundles;
using detail::vmc_bundles;

DdsSettings dds_of(const BridgeOptions& o) { return {o.domain, o.dds_config, o.secure_dir}; }

/// What went out, for the closing line.
struct SendCounts {
    std::uint64_t frames = 0;
    std::uint64_t bundles = 0;
    std::uint64_t bytes = 0;
    std::size_t max_bundle = 0;
    std::vector<double> latency_ms;  // source time -> handed to the kernel
};

class Out {
public:
    Out(const BridgeOptions& o)
        : names_(*fap::avatar::parse_name_set(o.names)), sender_(o.to, o.vmc_port) {}

    void send(const fap::FapFrame& f, bool tracking_ok, bool source_time) {
        const std::int64_t now = fap::source_time_now_ns();
        const std::int64_t tag =
                source_time && fap::ms_since_source(f.timestamp_ns) ? f.timestamp_ns : now;
        const double t = std::chrono::duration<double>(Clock::now() - t0_).count();
        const FrameBundles b = vmc_bundles(f, names_, tracking_ok, t, tag);
        sender_.send(b);
        if (source_time) {
            if (const auto ms = fap::ms_since_source(f.timestamp_ns)) {
                counts_.latency_ms.push_back(*ms);
            }
        }
        ++counts_.frames;
        counts_.bundles += b.count();
        counts_.bytes += b.bytes();
        for (std::size_t i = 0; i < b.count(); ++i) {
            counts_.max_bundle = std::max(counts_.max_bundle, b.serialised(i).size());
        }
    }

    void summary(const fap::program::Log& log) const {
        const double per = counts_.frames ? static_cast<double>(counts_.bytes) /
                                                    static_cast<double>(counts_.frames)
                                          : 0;
        std::ostringstream lat;
        if (!counts_.latency_ms.empty()) {
            const auto p = fap::percentiles_of(counts_.latency_ms);
            lat << ", source -> sent latency p50 " << p.median << " ms p99 " << p.p99 << " ms max "
                << p.max << " ms";
        }
        FAP_LOG(log, Info,
                "done: " << counts_.frames << " frames sent as " << counts_.bundles << " bundles, "
                         << per << " bytes/frame (" << fap::avatar::to_string(names_)
                         << "), largest bundle " << counts_.max_bundle << " B" << lat.str());
    }
    [[nodiscard]] std::uint64_t frames() const { return counts_.frames; }

private:
    fap::avatar::NameSet names_;
    detail::VmcSender sender_;
    Clock::time_point t0_ = Clock::now();
    SendCounts counts_;
};

bool over_time(const BridgeOptions& o, Clock::time_point t0) {
    return o.duration_s > 0 &&
           std::chrono::duration<double>(Clock::now() - t0).count() >= o.duration_s;
}

void run_fap_file(const BridgeOptions& o, const fap::program::Log& log) {
    fap::RunFiles files;
    files.input("--fap", o.fap);
    files.check();
    const fap::FapAnimation anim = fap::read_fap_file(o.fap);
    Out out(o);
    const double fps = anim.fps * o.speed;
    FAP_LOG(log, Info,
            "'" << o.fap << "': " << anim.frames.size() << " frames at " << fps
                << " frames/s -> VMC " << o.names << " names to " << o.to << ":" << o.vmc_port);
    const Clock::time_point t0 = Clock::now();
    for (std::size_t i = 0; i < anim.frames.size(); ++i) {
        if (fap::program::stop_requested() || over_time(o, t0) ||
            (o.max_frames > 0 && static_cast<std::int64_t>(i) >= o.max_frames)) {
            break;
        }
        std::this_thread::sleep_until(
                t0 + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(static_cast<double>(i) / fps)));
        out.send(anim.frames[i], true, false);
    }
    out.summary(log);
}

void run_dds_out(const BridgeOptions& o, const fap::program::Log& log) {
    detail::DdsFaces faces(dds_of(o), o.face_id, o.reliable);
    Out out(o);
    FAP_LOG(log, Info,
            "DDS domain " << o.domain << ", "
                          << (o.face_id.empty() ? std::string("the first face that arrives")
                                                : "face '" + o.face_id + "'")
                          << " -> VMC " << o.names << " names to " << o.to << ":" << o.vmc_port);
    std::optional<std::string> current;
    std::set<std::string> told;  // other faces, logged once
    const Clock::time_point t0 = Clock::now();
    bool ended = false;
    while (!ended && !fap::program::stop_requested() && !over_time(o, t0) &&
           !(o.max_frames > 0 && static_cast<std::int64_t>(out.frames()) >= o.max_frames)) {
        faces.wait(std::chrono::milliseconds(100));
        for (auto& a : faces.take()) {
            if (!current) {
                current = a.face_id;
                FAP_LOG(log, Info, "following face '" << a.face_id << "'");
            }
            if (a.face_id != *current) {
                if (told.insert(a.face_id).second) {
                    FAP_LOG(log, Warn,
                            "face '" << a.face_id << "' ignored while following '" << *current
                                     << "' (VMC carries one face: --face-id picks it)");
                }
                continue;
            }
            fap::clamp_to_table(a.frame);
            out.send(a.frame, true, true);
            if (o.max_frames > 0 && static_cast<std::int64_t>(out.frames()) >= o.max_frames) {
                break;
            }
        }
        // After the frames taken: a writer that sent its last frames and went sends them first.
        for (const auto& gone : faces.faces_gone()) {
            if (current && gone == *current) {
                FAP_LOG(log, Info, "face '" << gone << "' went away: neutral face, tracking 0");
                out.send(fap::FapFrame{}, false, false);
                current.reset();
                told.clear();
                ended = o.exit_when_gone;
            }
        }
    }
    if (faces.frames_lost() > 0) {
        FAP_LOG(log, Warn, faces.frames_lost() << " frames lost on DDS");
    }
    out.summary(log);
}

void run_vmc_in(const BridgeOptions& o, const fap::program::Log& log) {
    fap::RunFiles files;
    files.input("--dds-config", o.dds_config);
    files.output("--fap-out", o.fap_out);
    files.check();
    std::optional<fap::FapRecorder> recorder;
    if (!o.fap_out.empty()) {
        recorder.emplace(o.fap_out, o.face_id, o.fps);
    }
    std::optional<detail::DdsFacePublisher> publisher;
    if (o.publish) {
        std::optional<fap::CodecConfig> coded;
        if (!o.raw_wire) {
            coded = fap::CodecConfig{};
        }
        publisher.emplace(dds_of(o), o.face_id, o.fps, coded);
        if (o.wait_readers > 0 &&
            !publisher->wait_for_readers(o.wait_readers, std::chrono::seconds(10))) {
            FAP_LOG(log, Warn, "fewer than " << o.wait_readers << " readers after 10 s; going on");
        }
    }
    detail::VmcListener listener(o.listen, o.from_vmc);
    FAP_LOG(log, Info,
            "listening for VMC on " << o.listen << ":" << o.from_vmc << " -> "
                                    << (o.publish ? "DDS face '" + o.face_id + "'" : std::string())
                                    << (o.publish && recorder ? " and " : "")
                                    << (recorder ? "'" + o.fap_out + "'" : std::string()));
    std::uint64_t frames = 0, dropped = 0;
    const Clock::time_point t0 = Clock::now();
    while (!fap::program::stop_requested() && !over_time(o, t0) &&
           !(o.max_frames > 0 && static_cast<std::int64_t>(frames) >= o.max_frames)) {
        for (auto& f : listener.poll(std::chrono::milliseconds(50))) {
            f.frame_number = static_cast<std::uint32_t>(frames);
            if (publisher && !publisher->publish(f)) {
                ++dropped;
            }
            if (recorder) {
                recorder->append(f);
            }
            if (++frames == 1) {
                FAP_LOG(log, Info, "first frame from VMC");
            }
            if (o.max_frames > 0 && static_cast<std::int64_t>(frames) >= o.max_frames) {
                break;
            }
        }
    }
    files.add(recorder);
    files.commit();
    FAP_LOG(log, Info,
            "done: " << frames << " frames from " << listener.datagrams() << " datagrams ("
                     << listener.values() << " Blend/Val)"
                     << (dropped ? ", " + std::to_string(dropped) + " dropped by DDS" : ""));
}

}  // namespace

void run_bridge(const BridgeOptions& o, const fap::program::Log& log) {
    if (o.from_vmc > 0) {
        run_vmc_in(o, log);
    } else if (!o.fap.empty()) {
        run_fap_file(o, log);
    } else {
        run_dds_out(o, log);
    }
}

}  // namespace bridge
