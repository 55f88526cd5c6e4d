// SPDX-License-Identifier: MIT
// side_by_side: puts videos next to each other in one video, frame by frame or, for a live
// player's video, by the source frame each of its frames shows.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <exception>
#include <fstream>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "fap/error.hpp"
#include "fap/media/video_check.hpp"
#include "fap/media/video_file_writer.hpp"
#include "fap/program/run_main.hpp"
#include "fap/program/stop_signals.hpp"
#include "fap/run_files.hpp"

namespace {

struct Options {
    std::vector<std::string> videos;
    std::vector<std::string> labels;
    std::vector<std::string> frames_shown;  // "K=CSV"
    std::string out;
    int height = 0;
    int max_frames = 0;
};

/// The `source_frame` column of a frame log (one row per frame of a video, in order).
std::vector<long> read_source_frames(const std::string& path) {
    std::ifstream in(path);
    if (!in) {
        throw fap::InputError("cannot read frame log '" + path + "'");
    }
    std::string line;
    std::getline(in, line);
    std::vector<std::string> header;
    std::stringstream hs(line);
    for (std::string cell; std::getline(hs, cell, ',');) {
        header.push_back(cell);
    }
    const auto col = std::find(header.begin(), header.end(), "source_frame");
    if (col == header.end()) {
        throw fap::InputError("frame log '" + path +
                              "': expected a header line with a source_frame column, got '" + line +
                              "'");
    }
    const auto index = static_cast<std::size_t>(col - header.begin());
    std::vector<long> frames;
    for (int row = 2; std::getline(in, line); ++row) {
        std::stringstream ls(line);
        std::string cell;
        std::size_t read = 0;
        while (read <= index && std::getline(ls, cell, ',')) {
            ++read;
        }
        if (read <= index) {  // a short row: its last cell is another column's
            cell.clear();
        }
        try {
            std::size_t used = 0;
            const long value = std::stol(cell, &used);
            if (used != cell.size()) {
                throw std::invalid_argument(cell);
            }
            frames.push_back(value);
        } catch (const std::exception&) {
            throw fap::InputError("frame log '" + path + "' line " + std::to_string(row) +
                                  ": expected an integer source_frame, got '" + cell + "'");
        }
    }
    return frames;
}

/// One input video and, for a live player's video, the source frame each of its frames shows.
class Panel {
public:
    Panel(const std::string& path, std::string label) : label_(std::move(label)) {
        if (!capture_.open(path, cv::CAP_FFMPEG)) {
            throw fap::InputError("cannot open video '" + path + "'");
        }
        fps_ = capture_.get(cv::CAP_PROP_FPS);
    }
    void set_frames_shown(std::vector<long> source_frames) { shown_ = std::move(source_frames); }
    [[nodiscard]] double fps() const { return fps_; }

    /// The image for source frame `t`; empty at the end of a frame-by-frame video. A mapped
    /// video shows its first frame of `t`, or its latest before `t` (a player running late shows
    /// its lag), and its last frame once it ends.
    cv::Mat frame_for(long t) {
        if (!shown_) {
            cv::Mat f;
            return capture_.read(f) ? f : cv::Mat();
        }
        if (current_.empty() && !advance()) {
            return {};
        }
        while (index_ + 1 < static_cast<long>(shown_->size()) && (*shown_)[index_] < t &&
               (*shown_)[index_ + 1] <= t && advance()) {
        }
        return current_;
    }
    [[nodiscard]] const std::string& label() const { return label_; }

private:
    bool advance() {
        cv::Mat f;
        if (!capture_.read(f)) {
            return false;
        }
        current_ = f;
        ++index_;
        return true;
    }

    cv::VideoCapture capture_;
    std::string label_;
    double fps_ = 0;
    std::optional<std::vector<long>> shown_;
    long index_ = -1;
    cv::Mat current_;
};

cv::Mat compose(const std::vector<cv::Mat>& frames, const std::vector<Panel>& panels, int height) {
    std::vector<cv::Mat> scaled;
    for (std::size_t k = 0; k < frames.size(); ++k) {
        cv::Mat s;
        const double f = static_cast<double>(height) / frames[k].rows;
        cv::resize(frames[k], s,
                   cv::Size(std::max(2, static_cast<int>(frames[k].cols * f)), height), 0, 0,
                   cv::INTER_AREA);
        const double scale = std::max(0.4, height / 600.0);
        const cv::Point at(6, height - 8);
        cv::putText(s, panels[k].label(), at, cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0}, 3,
                    cv::LINE_AA);
        cv::putText(s, panels[k].label(), at, cv::FONT_HERSHEY_SIMPLEX, scale, {255, 255, 255}, 1,
                    cv::LINE_AA);
        scaled.push_back(s);
    }
    cv::Mat out;
    cv::hconcat(scaled, out);
    return out;
}

int run(const Options& o) {
    if (!o.labels.empty() && o.labels.size() != o.videos.size()) {
        throw fap::UsageError("--labels: " + std::to_string(o.labels.size()) + " names for " +
                              std::to_string(o.videos.size()) + " videos");
    }
    if (const std::string why = fap::media::video_extension_error(o.out); !why.empty()) {
        throw fap::UsageError("--out '" + o.out + "': " + why);
    }
    // The output is renamed onto its name at the end: it must be none of the inputs, and its name
    // must be writable before any frame is composed.
    fap::RunFiles files;
    for (std::size_t k = 0; k < o.videos.size(); ++k) {
        files.input("input video " + std::to_string(k + 1), o.videos[k]);
    }
    for (const auto& spec : o.frames_shown) {
        if (const auto eq = spec.find('='); eq != std::string::npos) {
            files.input("--frames-shown " + spec.substr(0, eq), spec.substr(eq + 1));
        }
    }
    files.output("--out", o.out, fap::OutputKind::File);
    files.check();
    fap::media::quiet_library_logs(false);
    std::vector<Panel> panels;
    for (std::size_t k = 0; k < o.videos.size(); ++k) {
        panels.emplace_back(o.videos[k], o.labels.empty() ? o.videos[k] : o.labels[k]);
    }
    for (const auto& spec : o.frames_shown) {
        const auto eq = spec.find('=');
        int k = 0;
        try {
            k = std::stoi(spec.substr(0, eq));
        } catch (const std::exception&) {
            k = 0;
        }
        if (eq == std::string::npos || k < 1 || k > static_cast<int>(panels.size())) {
            throw fap::UsageError("--frames-shown '" + spec +
                                  "': expected K=LOG.csv, K the video's position 1.." +
                                  std::to_string(panels.size()));
        }
        panels[static_cast<std::size_t>(k - 1)].set_frames_shown(
                read_source_frames(spec.substr(eq + 1)));
    }
    std::optional<fap::media::VideoFileWriter> writer;
    long t = 0;
    for (; o.max_frames == 0 || t < o.max_frames; ++t) {
        // A video cut short is not the one asked for: unwinding removes the writer's partial.
        fap::program::throw_if_stop_requested("after " + std::to_string(t) +
                                              " frames: nothing written");
        std::vector<cv::Mat> frames;
        for (auto& p : panels) {
            frames.push_back(p.frame_for(t));
        }
        if (std::any_of(frames.begin(), frames.end(), [](const cv::Mat& f) { return f.empty(); })) {
            break;
        }
        const cv::Mat img = compose(frames, panels, o.height > 0 ? o.height : frames[0].rows);
        if (!writer) {
            const double fps = panels[0].fps() > 0 ? panels[0].fps() : 25.0;
            writer.emplace(o.out, img.size(), fps);
        }
        writer->write(img);
    }
    if (!writer) {
        throw fap::InputError("no frame to write: a video has no frames (first: '" + o.videos[0] +
                              "')");
    }
    files.add(writer);
    files.commit();
    std::cout << "side_by_side: " << t << " frames -> " << o.out << "\n";
    fap::flush_standard_output();
    return 0;
}

int body(int argc, char** argv) {
    CLI::App app{
            "side_by_side: videos next to each other in one video (e.g. input | tracked overlay | "
            "avatar), in sync frame by frame or, for a live player's video, by the source frame "
            "each of its frames shows (--frames-shown)"};
    Options o;
    app.add_option("videos", o.videos, "2..4 videos, left to right")->required()->expected(2, 4);
    app.add_option("--out", o.out, "the video to write (.mp4 .mkv .mov .webm .avi)")->required();
    app.add_option("--labels", o.labels, "a caption per video")->delimiter(',');
    app.add_option("--height", o.height, "panel height in pixels (default: the first video's)")
            ->check(CLI::Range(16, 4096));
    app.add_option("--frames-shown", o.frames_shown,
                   "K=LOG.csv: video K (1-based) is a live player's; LOG.csv (player_node "
                   "--frame-log) gives the source frame each of its frames shows");
    app.add_option("--max-frames", o.max_frames, "stop after this many frames (0 = all)")
            ->check(CLI::NonNegativeNumber);
    fap::program::parse_command_line(app, argc, argv);
    // SIGINT/SIGTERM stop the run and remove the partial video: exit 128 + the signal.
    const fap::program::StopOnSignals stop_on_signals;
    return run(o);
}

}  // namespace

int main(int argc, char** argv) { return fap::program::run_main("side_by_side", argc, argv, body); }
