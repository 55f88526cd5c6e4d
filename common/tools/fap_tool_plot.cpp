// SPDX-License-Identifier: MIT
// `fap_tool plot`: FAP curves over time of one or more .fap files, drawn into a PNG (OpenCV).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/fap_table.hpp"
#include "fap/program/stop_signals.hpp"
#include "fap/run_files.hpp"
#include "fap_tool_commands.hpp"

namespace fap::tool {
namespace {

struct PlotOptions {
    std::vector<std::string> files;
    std::vector<std::string> labels;
    std::vector<std::string> faps;  // numbers or names
    std::string out;
    std::string size = "1200x800";
};

// One colour per file (BGR), distinct on white and for the common colour blindnesses.
const cv::Scalar kSeriesColours[] = {{178, 114, 0},   {0, 94, 213},   {115, 158, 0},
                                     {167, 121, 204}, {66, 228, 240}, {233, 180, 86}};

int parse_fap_name(const std::string& text) {
    // At most two digits: a longer number is no FAP (and would overflow std::stoi).
    if (!text.empty() && text.size() <= 2 &&
        std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); })) {
        const int n = std::stoi(text);
        if (n >= 3 && n <= kNumFaps) {
            return n;
        }
    } else if (const auto n = fap_number(text); n && *n >= 3) {
        return *n;
    }
    throw UsageError("--faps: '" + text +
                     "' is not a FAP number 3..68 or a FAP name such as open_jaw");
}

cv::Size parse_size(const std::string& text) {
    int w = 0, h = 0;
    char x = 0, rest = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < 200 ||
        h < 100 || w > 8192 || h > 8192) {
        throw UsageError("--size: expected WxH with W in 200..8192 and H in 100..8192, got '" +
                         text + "'");
    }
    return {w, h};
}

std::string format_value(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

void put_text(cv::Mat& img, const std::string& text, cv::Point at, cv::Scalar colour,
              double scale = 0.45) {
    cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

// One stacked panel per FAP, a shared time axis in seconds; an unmasked frame breaks the curve.
cv::Mat draw_plot(const std::vector<FapAnimation>& anims, const std::vector<std::string>& labels,
                  const std::vector<int>& faps, cv::Size size) {
    cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
    const int left = 70, right = 15, top = 28, bottom = 30, gap = 8;
    const int panel_h = (size.height - top - bottom - gap * (static_cast<int>(faps.size()) - 1)) /
                        static_cast<int>(faps.size());
    if (panel_h < 20) {
        throw UsageError("--size: " + std::to_string(size.height) + " pixels are too few for " +
                         std::to_string(faps.size()) + " FAP panels");
    }
    double t_max = 0;
    for (const auto& a : anims) {
        t_max = std::max(t_max, static_cast<double>(a.frames.size()) / a.fps);
    }
    t_max = std::max(t_max, 1e-3);
    const double plot_w = size.width - left - right;
    const auto x_of = [&](double t) {
        return left + static_cast<int>(std::lround(t / t_max * plot_w));
    };

    // Legend: one entry per file along the top.
    int lx = left;
    for (std::size_t k = 0; k < anims.size(); ++k) {
        const cv::Scalar c = kSeriesColours[k % std::size(kSeriesColours)];
        cv::line(img, {lx, 14}, {lx + 24, 14}, c, 2, cv::LINE_AA);
        put_text(img, labels[k], {lx + 30, 19}, {0, 0, 0});
        lx += 40 + 9 * static_cast<int>(labels[k].size());
    }

    for (std::size_t p = 0; p < faps.size(); ++p) {
        const int n = faps[p];
        const int y0 = top + static_cast<int>(p) * (panel_h + gap);
        double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
        for (const auto& a : anims) {
            for (const auto& f : a.frames) {
                if (f.has(n)) {
                    lo = std::min(lo, static_cast<double>(f.value(n)));
                    hi = std::max(hi, static_cast<double>(f.value(n)));
                }
            }
        }
        const bool never_masked = lo > hi;
        if (never_masked) {
            lo = -1;
            hi = 1;
        }
        lo = std::min(lo, 0.0);
        hi = std::max(hi, 0.0);
        const double pad = std::max(1.0, 0.08 * (hi - lo));
        lo -= pad;
        hi += pad;
        const auto y_of = [&](double v) {
            return y0 + static_cast<int>(std::lround((hi - v) / (hi - lo) * panel_h));
        };
        cv::rectangle(img, {left, y0}, {size.width - right, y0 + panel_h}, {200, 200, 200});
        cv::line(img, {left, y_of(0)}, {size.width - right, y_of(0)}, {225, 225, 225});
        const FapInfo& info = fap_info(n);
        put_text(img,
                 std::to_string(n) + " " + std::string(info.name) + " (" +
                         std::string(to_string(info.unit)) + ")",
                 {left + 6, y0 + 15}, {60, 60, 60});
        if (never_masked) {
            put_text(img, "never masked in these files", {left + 6, y0 + 32}, {0, 0, 200});
        }
        put_text(img, format_value(std::round(hi)), {4, y0 + 12}, {90, 90, 90}, 0.38);
        put_text(img, format_value(std::round(lo)), {4, y0 + panel_h}, {90, 90, 90}, 0.38);
        for (std::size_t k = 0; k < anims.size(); ++k) {
            const cv::Scalar c = kSeriesColours[k % std::size(kSeriesColours)];
            std::vector<cv::Point> run;
            const auto flush = [&] {
                if (run.size() > 1) {
                    cv::polylines(img, run, false, c, 1, cv::LINE_AA);
                }
                run.clear();
            };
            const auto& a = anims[k];
            for (std::size_t i = 0; i < a.frames.size(); ++i) {
                if (!a.frames[i].has(n)) {
                    flush();
                    continue;
                }
                run.emplace_back(x_of(static_cast<double>(i) / a.fps), y_of(a.frames[i].value(n)));
            }
            flush();
        }
    }
    // Time axis under the last panel: about ten ticks at round seconds.
    const int axis_y = size.height - bottom;
    const double step = std::max(1.0, std::round(t_max / 10.0));
    for (double t = 0; t <= t_max + 1e-9; t += step) {
        cv::line(img, {x_of(t), axis_y}, {x_of(t), axis_y + 4}, {90, 90, 90});
        put_text(img, format_value(t) + (t == 0 ? " s" : ""), {x_of(t) - 6, axis_y + 18},
                 {90, 90, 90}, 0.38);
    }
    return img;
}

}  // namespace

void add_plot_command(CLI::App& app, Runner& run) {
    auto o = std::make_shared<PlotOptions>();
    auto* cmd = app.add_subcommand(
            "plot",
            "Draw FAP curves over time (one panel per FAP, one colour per file) into a PNG");
    cmd->add_option("files", o->files, "the .fap files (1..6), drawn over each other")
            ->required()
            ->expected(1, 6);
    cmd->add_option("--faps", o->faps, "FAPs to draw, numbers or names (3..68), 1..8 of them")
            ->required()
            ->delimiter(',')
            ->expected(1, 8);
    cmd->add_option("--out", o->out, "the PNG to write")->required();
    cmd->add_option("--labels", o->labels, "legend names, one per file (default: file names)")
            ->delimiter(',');
    cmd->add_option("--size", o->size, "image size WxH")->capture_default_str();
    cmd->callback([&run, o] {
        run = [o] {
            if (!o->labels.empty() && o->labels.size() != o->files.size()) {
                throw UsageError("--labels: " + std::to_string(o->labels.size()) + " names for " +
                                 std::to_string(o->files.size()) + " files");
            }
            const std::string ext = std::filesystem::path(o->out).extension().string();
            if (ext != ".png" && ext != ".PNG") {
                throw UsageError("--out '" + o->out + "': expected a .png file");
            }
            RunFiles files;
            for (std::size_t k = 0; k < o->files.size(); ++k) {
                files.input("input " + std::to_string(k + 1), o->files[k]);
            }
            files.output("--out", o->out);
            files.check();
            std::vector<int> faps;
            for (const auto& f : o->faps) {
                faps.push_back(parse_fap_name(f));
            }
            const cv::Size size = parse_size(o->size);
            std::vector<FapAnimation> anims;
            std::vector<std::string> labels = o->labels;
            for (const auto& f : o->files) {
                anims.push_back(read_fap_file(f));
                if (o->labels.empty()) {
                    labels.push_back(std::filesystem::path(f).filename().string());
                }
            }
            std::vector<unsigned char> png;
            cv::imencode(".png", draw_plot(anims, labels, faps, size), png);
            fap::program::throw_if_stop_requested("before '" + o->out +
                                                  "' was written: nothing written");
            write_file_atomically(
                    o->out,
                    std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
            return 0;
        };
    });
}

}  // namespace fap::tool
