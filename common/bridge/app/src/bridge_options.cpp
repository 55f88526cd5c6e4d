// SPDX-License-Identifier: MIT
// fap_bridge's command line (CLI11) and its checks.
#include <CLI/CLI.hpp>
#include <sstream>

#include "bridge/bridge_app.hpp"
#include "fap/avatar/vmc_mapping.hpp"
#include "fap/error.hpp"
#include "fap/program/run_main.hpp"
#include "fap/program/shared_flags.hpp"

namespace bridge {

BridgeOptions parse_bridge_options(int argc, const char* const* argv) {
    BridgeOptions o;
    CLI::App app{
            "fap_bridge: MPEG-4 FAPs (a .fap file, or fapcast's DDS streams) -> the VMC protocol "
            "over OSC/UDP with VRM 0.x, VRM 1.0 or ARKit blendshape names, for VSeeFace, VNyan, "
            "Warudo, VMagicMirror, EVMC4U...; or, with --from-vmc, VMC from any tracker -> FAPs "
            "(published on DDS like a tracker, or a .fap file).",
            "fap_bridge"};
    app.set_help_flag("-h,--help", "Print this help and exit");
    std::string log_level = "info";
    app.add_option("--fap", o.fap,
                   "FAPs -> VMC: play this .fap file at its frame rate (default: follow DDS)");
    app.add_option("--face-id", o.face_id,
                   "FAPs -> VMC: the DDS face to follow (default: the first that arrives, the "
                   "next when it goes); VMC -> FAPs: the face to publish (default vmc)");
    app.add_option("--to", o.to, "FAPs -> VMC: the receiver's host (IPv4 address or name)")
            ->capture_default_str();
    app.add_option("--vmc-port", o.vmc_port,
                   "FAPs -> VMC: the receiver's UDP port (39539: a Marionette such as VSeeFace, "
                   "VNyan or EVMC4U; 39540: a Performer taking an Assistant)")
            ->capture_default_str();
    app.add_option("--names", o.names,
                   "FAPs -> VMC: the blendshape names: vrm0 (A I U E O Blink Blink_L Blink_R Joy "
                   "Angry Sorrow Fun LookUp/Down/Left/Right), vrm1 (aa ih ou ee oh blink ... "
                   "happy sad relaxed surprised ...) or arkit (the 52 perfect-sync names)")
            ->capture_default_str();
    app.add_option("--speed", o.speed, "With --fap: play at this multiple of the file's rate")
            ->capture_default_str();
    app.add_flag("--reliable", o.reliable, "DDS: subscribe reliably (default best effort)");
    std::string on_gone = "neutral";
    app.add_option("--on-gone", on_gone,
                   "DDS: when the followed face's writer goes away, send the neutral face with "
                   "tracking status 0 and follow the next face (neutral), or then end (exit)")
            ->capture_default_str();
    app.add_option("--from-vmc", o.from_vmc,
                   "VMC -> FAPs: listen on this UDP port for VMC (Blend/Val with ARKit names in "
                   "any common spelling or VRM presets, Bone/Pos Head and eyes); each "
                   "Blend/Apply makes a frame");
    app.add_option("--listen", o.listen, "VMC -> FAPs: the IPv4 address to listen on")
            ->capture_default_str();
    app.add_flag("--publish", o.publish,
                 "VMC -> FAPs: publish on DDS as a tracker does (face description, coded stream)");
    app.add_option("--fap-out", o.fap_out, "VMC -> FAPs: write the frames as a .fap file");
    app.add_option("--fps", o.fps,
                   "VMC -> FAPs: the frame rate written in the description and the .fap header")
            ->capture_default_str();
    app.add_flag("--raw-wire", o.raw_wire, "VMC -> FAPs: publish the raw FapStream, not coded");
    app.add_option("--wait-readers", o.wait_readers,
                   "VMC -> FAPs: before listening, wait up to 10 s for this many stream readers")
            ->capture_default_str();
    app.add_option("--max-frames", o.max_frames, "Stop after this many frames (0 = no limit)")
            ->capture_default_str();
    app.add_option("--duration", o.duration_s, "Stop after this many seconds (0 = no limit)")
            ->capture_default_str();
    fap::program::add_dds_options(app, o.domain, o.dds_config);
    fap::program::add_secure_option(app, o.secure_dir);
    fap::program::add_log_level_option(app, log_level);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        o.help = app.help();
        return o;
    } catch (const CLI::ParseError& e) {
        throw fap::UsageError(std::string(e.what()) + " (see --help)");
    }
    o.log_level = fap::program::parse_log_level_option(log_level);
    fap::program::check_dds_options(app, o.domain, o.dds_config);
    fap::program::check_secure_option(app, o.secure_dir);
    const auto usage = [](const std::string& m) { throw fap::UsageError(m); };
    const auto given = [&](const char* flag) { return app.count(flag) > 0; };
    if (on_gone != "neutral" && on_gone != "exit") {
        usage("--on-gone must be neutral or exit, got '" + on_gone + "'");
    }
    o.exit_when_gone = on_gone == "exit";
    if (!fap::avatar::parse_name_set(o.names)) {
        usage("--names must be vrm0, vrm1 or arkit, got '" + o.names + "'");
    }
    if (o.max_frames < 0) {
        usage("--max-frames must be >= 0 (0 = no limit), got " + std::to_string(o.max_frames));
    }
    if (!(o.duration_s >= 0 && o.duration_s <= 1e7)) {
        std::ostringstream os;
        os << "--duration must be in [0, 1e7] seconds (0 = no limit), got " << o.duration_s;
        usage(os.str());
    }
    if (!o.face_id.empty() || given("--face-id")) {
        fap::program::check_face_id_option(o.face_id);
    }
    if (given("--from-vmc")) {
        if (o.from_vmc < 1 || o.from_vmc > 65535) {
            usage("--from-vmc must be a UDP port 1..65535, got " + std::to_string(o.from_vmc));
        }
        for (const char* flag :
             {"--fap", "--to", "--vmc-port", "--names", "--speed", "--reliable"}) {
            if (given(flag)) {
                usage(std::string(flag) + " sends VMC: it does not go with --from-vmc");
            }
        }
        if (!o.publish && o.fap_out.empty()) {
            usage("--from-vmc needs --publish (DDS) or --fap-out FILE: where do the FAPs go?");
        }
        if (!(o.fps >= 1 && o.fps <= 240)) {
            std::ostringstream os;
            os << "--fps must be in [1, 240], got " << o.fps;
            usage(os.str());
        }
        if (o.wait_readers < 0 || o.wait_readers > 100) {
            usage("--wait-readers must be in [0, 100], got " + std::to_string(o.wait_readers));
        }
        if (o.face_id.empty()) {
            o.face_id = "vmc";
        }
        for (const char* flag : {"--raw-wire", "--wait-readers"}) {
            if (given(flag) && !o.publish) {
                usage(std::string(flag) + " needs --publish");
            }
        }
    } else {
        for (const char* flag :
             {"--listen", "--publish", "--fap-out", "--fps", "--raw-wire", "--wait-readers"}) {
            if (given(flag)) {
                usage(std::string(flag) + " takes VMC in: it needs --from-vmc PORT");
            }
        }
        if (o.vmc_port < 1 || o.vmc_port > 65535) {
            usage("--vmc-port must be a UDP port 1..65535, got " + std::to_string(o.vmc_port));
        }
        if (o.to.empty()) {
            usage("--to must name a host, got ''");
        }
        if (!(o.speed >= 0.01 && o.speed <= 1000)) {
            std::ostringstream os;
            os << "--speed must be in [0.01, 1000], got " << o.speed;
            usage(os.str());
        }
        if (given("--speed") && o.fap.empty()) {
            usage("--speed paces a --fap file: DDS frames go out as they arrive");
        }
        if (!o.fap.empty()) {
            for (const char* flag :
                 {"--face-id", "--reliable", "--domain", "--dds-config", "--secure"}) {
                if (given(flag)) {
                    usage(std::string(flag) + " picks a DDS stream: it does not go with --fap");
                }
            }
        }
    }
    return o;
}

}  // namespace bridge
