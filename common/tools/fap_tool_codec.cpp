// SPDX-License-Identifier: MIT
// `fap_tool encode|decode|bitrate`: the FAP coder of fap_core on .fap files, with rate figures.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/fap_codec.hpp"
#include "fap/fap_file.hpp"
#include "fap/program/stop_signals.hpp"
#include "fap/read_file.hpp"
#include "fap/run_files.hpp"
#include "fap_tool_commands.hpp"

namespace fap::tool {
namespace {

std::vector<std::uint8_t> read_bytes(const std::string& path) {
    const std::string text = read_file(path, "FAP stream");
    return {text.begin(), text.end()};
}

// Nothing once a stop was requested (fap_tool.cpp), else the whole output.
void stop_before_writing(const std::string& path) {
    fap::program::throw_if_stop_requested("before '" + path + "' was written: nothing written");
}

// Atomically, so a failed run never leaves a partial file under `path`.
void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
    stop_before_writing(path);
    write_file_atomically(
            path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

// The output is renamed onto its name when complete: one that is the input would replace it.
// Checked by identity (links, "./"), and the output's folder before any work.
void check_files(const std::string& in, const std::string& out) {
    RunFiles files;
    files.input("input", in);
    files.output("the output", out);
    files.check();
}

CodecConfig make_config(int quant, int intra_period) {
    if (quant < 0 || quant > 31) {
        throw UsageError("--quant must be in 0..31, got " + std::to_string(quant));
    }
    if (intra_period < 0) {
        throw UsageError("--intra-period must be >= 0 (0: only the first frame), got " +
                         std::to_string(intra_period));
    }
    return CodecConfig{quant, intra_period};
}

struct Options {
    std::string in;
    std::string out;
    int quant = 1;
    int intra_period = 25;
};

void add_codec_options(CLI::App* cmd, Options& o) {
    cmd->add_option("--quant", o.quant, "MPEG-4 fap_quant 0..31 (step = QP x quant; 0 = exact)")
            ->capture_default_str();
    cmd->add_option("--intra-period", o.intra_period,
                    "an intra frame every N frames (0 = only the first)")
            ->capture_default_str();
}

nlohmann::ordered_json bitrate(const std::string& path, const CodecConfig& config) {
    const FapAnimation anim = read_fap_file(path);
    if (anim.frames.empty()) {
        throw InputError("'" + path + "' has no frames, so it has no bit rate");
    }
    const std::vector<std::uint8_t> stream = encode_animation(anim, config);
    const FapAnimation back = decode_animation(stream, path + " (coded)");
    const StreamInfo info = read_stream_info(stream);
    FAP_REQUIRE(back.frames.size() == anim.frames.size(), "decoded frame count differs");

    double sum_err = 0;
    double max_err = 0;
    double max_err_over_step = 0;
    std::uint64_t values = 0;
    std::uint64_t raw_values = 0;
    for (std::size_t i = 0; i < anim.frames.size(); ++i) {
        const FapFrame& a = anim.frames[i];
        const FapFrame& b = back.frames[i];
        FAP_REQUIRE(a.mask == b.mask && (!a.mask[0] || a.viseme == b.viseme) &&
                            (!a.mask[1] || a.expression == b.expression),
                    "frame " << i << ": the decoder changed the mask or FAP 1/2");
        raw_values += (a.mask[0] ? 4U : 0U) + (a.mask[1] ? 6U : 0U);
        for (int fap = 3; fap <= kNumFaps; ++fap) {
            if (!a.has(fap)) {
                continue;
            }
            const double err = std::abs(static_cast<double>(a.value(fap)) - b.value(fap));
            sum_err += err;
            max_err = std::max(max_err, err);
            max_err_over_step = std::max(max_err_over_step, err / fap_step(fap, config.fap_quant));
            ++values;
            ++raw_values;
        }
    }
    const auto frames = static_cast<double>(anim.frames.size());
    const double bits = 8.0 * static_cast<double>(stream.size());
    const double packet_bits = 8.0 * static_cast<double>(stream.size() - info.header_bytes);
    nlohmann::ordered_json j;
    j["file"] = path;
    j["frames"] = anim.frames.size();
    j["fps"] = anim.fps;
    j["fap_quant"] = config.fap_quant;
    j["intra_period"] = config.intra_period;
    j["bytes"] = stream.size();
    // The rate is what a link carries per frame (the packets, as MPEG-4 rates are quoted); the
    // .fapc file adds a one-off header (name, fps, quant), reported apart.
    j["bits_per_frame"] = packet_bits / frames;
    j["kbit_per_s"] = packet_bits / frames * anim.fps / 1000.0;
    j["file_bits_per_frame"] = bits / frames;
    j["raw_bits_per_frame"] = 16.0 * static_cast<double>(raw_values) / frames;
    j["mean_abs_err"] = values == 0 ? 0.0 : sum_err / static_cast<double>(values);
    j["max_abs_err"] = max_err;
    j["max_abs_err_over_step"] = max_err_over_step;
    return j;
}

}  // namespace

void add_codec_commands(CLI::App& app, Runner& run) {
    {
        auto o = std::make_shared<Options>();
        auto* cmd = app.add_subcommand(
                "encode",
                "Code a .fap file into a compact FAP stream (.fapc): MPEG-4 style "
                "quantisation, intra/predicted frames, adaptive arithmetic coding.");
        cmd->add_option("in", o->in, "the .fap file")->required();
        cmd->add_option("out", o->out, "the .fapc file to write")->required();
        add_codec_options(cmd, *o);
        cmd->callback([&run, o] {
            run = [o] {
                const CodecConfig config = make_config(o->quant, o->intra_period);
                check_files(o->in, o->out);
                write_bytes(o->out, encode_animation(read_fap_file(o->in), config));
                return 0;
            };
        });
    }
    {
        auto o = std::make_shared<Options>();
        auto* cmd = app.add_subcommand("decode", "Decode a .fapc stream back into a .fap file.");
        cmd->add_option("in", o->in, "the .fapc file")->required();
        cmd->add_option("out", o->out, "the .fap file to write")->required();
        cmd->callback([&run, o] {
            run = [o] {
                check_files(o->in, o->out);
                const FapAnimation anim = decode_animation(read_bytes(o->in), o->in);
                stop_before_writing(o->out);
                write_fap_file(o->out, anim);
                return 0;
            };
        });
    }
    {
        auto o = std::make_shared<Options>();
        auto* cmd = app.add_subcommand(
                "recover",
                "Turn a recording cut short (tracker_node's partial file after a crash, "
                "NAME.partial-PID-N.fap, or a truncated or damaged .fap) into a valid .fap holding "
                "every complete frame that parses (a damaged line loses its frame only, with a "
                "warning naming it); prints the frame count kept and the lines skipped as JSON.");
        cmd->add_option("in", o->in, "the partial or truncated file")->required();
        cmd->add_option("out", o->out, "the .fap file to write")->required();
        cmd->callback([&run, o] {
            run = [o] {
                check_files(o->in, o->out);
                std::vector<SkippedFapLine> skipped;
                const FapAnimation anim = recover_fap_file(o->in, &skipped);
                stop_before_writing(o->out);
                for (const auto& s : skipped) {
                    std::cerr << "fap_tool: warning: skipped " << s.why << "\n";
                }
                write_fap_file(o->out, anim);
                nlohmann::ordered_json j;
                j["file"] = o->out;
                j["frames"] = anim.frames.size();
                nlohmann::ordered_json lines = nlohmann::ordered_json::array();
                for (const auto& s : skipped) {
                    lines.push_back(s.line);
                }
                j["lines_skipped"] = lines;
                std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
                          << "\n";
                return 0;
            };
        });
    }
    {
        auto o = std::make_shared<Options>();
        auto* cmd = app.add_subcommand(
                "bitrate",
                "Code a .fap file in memory and print JSON: frames, fps, bits_per_frame and "
                "kbit_per_s (the coded packets, what a link carries), file_bits_per_frame (with "
                "the .fapc header), raw_bits_per_frame (16 bits per masked value), mean/max abs "
                "error in FAP units against the input.");
        cmd->add_option("file", o->in, "the .fap file")->required();
        add_codec_options(cmd, *o);
        cmd->callback([&run, o] {
            run = [o] {
                std::cout << bitrate(o->in, make_config(o->quant, o->intra_period))
                                     .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
                          << "\n";
                return 0;
            };
        });
    }
}

}  // namespace fap::tool
