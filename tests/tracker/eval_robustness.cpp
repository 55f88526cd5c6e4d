// SPDX-License-Identifier: MIT
// eval_robustness: the tracker on degraded copies of franck.webm (dim room, compression, noise,
// face size, head roll, the face gone for 2 s), scored against the FG-NET GT as eval_tracking
// scores a track.csv (tracking_score.hpp). The video is decoded once; every frame is degraded per
// condition and fed to that condition's own FaceTracker, so all conditions run in one pass.
#include <CLI/CLI.hpp>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "fap/error.hpp"
#include "franck_gt.hpp"
#include "tool_json.hpp"
#include "tracking_score.hpp"

namespace {

using fap::tools::GtFrame;
using fap::tools::Pt;
using fap::tools::TrackingScore;
using tracker::TrackedPoint;
using tracker::TrackResult;
using tracker::TrackState;

constexpr int kSkippedReturnCode = 77;  // ctest SKIP_RETURN_CODE: the shared data is absent
constexpr int kCheckFailedReturnCode = 3;
constexpr int kReportFirst = 2500;            // tune = 0-2499, report = 2500-4997
constexpr int kExcludedFrame = 3977;          // broken GT (eval_tracking's default --exclude)
constexpr int kGapFrames = 50;                // 2 s at 25 fps
constexpr std::array kGapBefore{1000, 3500};  // one absence in each half
constexpr int kAfterReturnFrames = 500;
constexpr double kReacquiredIod = 0.05;  // both pupils within 5 % of the IOD
constexpr double kFps = 25;

// --- the conditions -----------------------------------------------------------------------------

enum class Kind { Clean, Dim, Compressed, Noise, Scale, Roll, Absence };

struct Condition {
    std::string name;
    Kind kind;
    std::string what;  // for --help, the table and the JSON
};

// Settings: each at least as hard as the table in issue 8 (dim room, strong compression, ...).
constexpr double kDimGain = 0.33;
constexpr double kDimGamma = 1.6;
constexpr int kJpegQuality = 10;
constexpr double kNoiseSigma = 10;
constexpr double kRollDeg = 8;

const std::vector<Condition>& conditions() {
    static const std::vector<Condition> kConditions{
            {"clean", Kind::Clean, "the video as decoded"},
            {"dim", Kind::Dim, "dim room: 255 * 0.33 * (v / 255)^1.6, 8-bit (white -> 84)"},
            {"compressed", Kind::Compressed,
             "strong 8x8-DCT compression: every frame JPEG quality 10 (cv::imencode)"},
            {"noise", Kind::Noise, "sensor noise: Gaussian, sigma 10 gray levels, fixed seed"},
            {"large", Kind::Scale, "face twice as large: frame upscaled 2x (720x576, bilinear)"},
            {"small", Kind::Scale, "face at 2/3 size: frame downscaled (240x192, area)"},
            {"roll8", Kind::Roll,
             "head roll: frame rotated 8 degrees counter-clockwise about the face centre"},
            {"absence", Kind::Absence,
             "face gone 2 s: 50 black frames inserted before frames 1000 and 3500"},
    };
    return kConditions;
}

/// Degrades one condition's frames and maps GT points into the degraded frame.
class Degrader {
public:
    Degrader(const Condition& c, cv::Size in_size, cv::Point2f face_centre)
        : kind_(c.kind), out_size_(in_size), rng_(0x5eed) {
        if (c.name == "large" || c.name == "small") {
            const double s = c.name == "large" ? 2.0 : 2.0 / 3.0;
            out_size_ = cv::Size(static_cast<int>(std::lround(in_size.width * s)),
                                 static_cast<int>(std::lround(in_size.height * s)));
            // cv::resize maps pixel centres: x' + 0.5 = s (x + 0.5).
            const double sx = static_cast<double>(out_size_.width) / in_size.width;
            const double sy = static_cast<double>(out_size_.height) / in_size.height;
            geometry_ = cv::Matx23d(sx, 0, 0.5 * sx - 0.5, 0, sy, 0.5 * sy - 0.5);
        } else if (kind_ == Kind::Roll) {
            const cv::Mat r = cv::getRotationMatrix2D(face_centre, kRollDeg, 1.0);
            geometry_ = cv::Matx23d(r.ptr<double>(0)[0], r.ptr<double>(0)[1], r.ptr<double>(0)[2],
                                    r.ptr<double>(1)[0], r.ptr<double>(1)[1], r.ptr<double>(1)[2]);
        }
        if (kind_ == Kind::Dim) {
            lut_.create(1, 256, CV_8U);
            for (int v = 0; v < 256; ++v) {
                lut_.at<uchar>(v) =
                        cv::saturate_cast<uchar>(255.0 * kDimGain * std::pow(v / 255.0, kDimGamma));
            }
        }
    }

    [[nodiscard]] cv::Size size() const { return out_size_; }

    void apply(const cv::Mat& gray, cv::Mat& out) {
        switch (kind_) {
            case Kind::Clean:
            case Kind::Absence:
                gray.copyTo(out);
                return;
            case Kind::Dim:
                cv::LUT(gray, lut_, out);
                return;
            case Kind::Compressed:
                cv::imencode(".jpg", gray, jpeg_, {cv::IMWRITE_JPEG_QUALITY, kJpegQuality});
                cv::imdecode(jpeg_, cv::IMREAD_GRAYSCALE, &out);
                return;
            case Kind::Noise:
                noise_.create(gray.size(), CV_32F);
                rng_.fill(noise_, cv::RNG::NORMAL, 0, kNoiseSigma);
                gray.convertTo(work_, CV_32F);
                work_ += noise_;
                work_.convertTo(out, CV_8U);
                return;
            case Kind::Scale:
                cv::resize(gray, out, out_size_, 0, 0,
                           out_size_.width > gray.cols ? cv::INTER_LINEAR : cv::INTER_AREA);
                return;
            case Kind::Roll:
                cv::warpAffine(gray, out, cv::Mat(geometry_), out_size_, cv::INTER_LINEAR,
                               cv::BORDER_REPLICATE);
                return;
        }
    }

    [[nodiscard]] std::vector<cv::Point2f> map(const std::vector<cv::Point2f>& pts) const {
        std::vector<cv::Point2f> out;
        cv::transform(pts, out, cv::Mat(geometry_));
        return out;
    }

private:
    Kind kind_;
    cv::Size out_size_;
    cv::Matx23d geometry_{1, 0, 0, 0, 1, 0};
    cv::Mat lut_;
    cv::RNG rng_;
    cv::Mat noise_, work_;
    std::vector<uchar> jpeg_;
};

// --- one condition's tracker and figures --------------------------------------------------------

GtFrame to_gt_frame(const std::vector<cv::Point2f>& pts) {
    GtFrame g;
    g.reserve(pts.size());
    for (const cv::Point2f& p : pts) {
        g.push_back({p.x, p.y});
    }
    return g;
}

fap::tools::TrackedPoints tracked_points(const TrackResult& r) {
    fap::tools::TrackedPoints out;
    for (const TrackedPoint p : tracker::tracked_points()) {
        if (const auto& q = r.point(p)) {
            out[tracker::feature_point_of(p).str()] = Pt{q->x, q->y};
        } else {
            out[tracker::feature_point_of(p).str()] = std::nullopt;
        }
    }
    return out;
}

/// What happened around the absence in the scored half.
struct AbsenceFigures {
    int before_frame = 0;
    int lost_in_gap = 0;
    std::optional<int> reacquire_frames;  // frames after the return until the pupils are back
    std::vector<double> pupil_errors;     // IOD fractions, defined pupils, 500 frames after
    int pupils_scored = 0;                // pupils evaluated in those frames (defined or not)
    int held = 0;
};

class ConditionRun {
public:
    ConditionRun(const Condition& c, cv::Size in_size, cv::Point2f face_centre)
        : condition_(c), degrader_(c, in_size, face_centre), score_(kFps) {}

    [[nodiscard]] const Condition& condition() const { return condition_; }
    [[nodiscard]] const Degrader& degrader() const { return degrader_; }

    /// Builds the tracker on (degraded) frame 0; records the error instead of throwing.
    void init(const cv::Mat& gray0, const std::vector<cv::Point2f>& gt0, bool auto_init) {
        degrader_.apply(gray0, degraded_);
        try {
            tracker::InitBoxes boxes;
            if (auto_init) {
                const auto b = tracker::auto_init(degraded_);
                if (!b) {
                    error_ = "auto_init found no face on the degraded frame 0";
                    return;
                }
                boxes = *b;
            } else {
                boxes = tracker::test::boxes_from_gt(degrader_.map(gt0));
            }
            tracker_.emplace(boxes, degraded_);
        } catch (const std::exception& e) {
            error_ = std::string("tracker init failed: ") + e.what();
        }
    }

    /// Tracks source frame `frame` (after the inserted black frames, for `absence`); scores it when
    /// `scored` and its GT is valid.
    void step(const cv::Mat& gray, int frame, const std::vector<cv::Point2f>* gt, bool scored) {
        if (!tracker_) {
            return;
        }
        if (condition_.kind == Kind::Absence &&
            std::find(kGapBefore.begin(), kGapBefore.end(), frame) != kGapBefore.end()) {
            black_.create(degrader_.size(), CV_8UC1);
            black_.setTo(0);
            if (scored) {
                absence_.before_frame = frame;
            }
            for (int i = 0; i < kGapFrames; ++i) {
                const TrackResult r = tracker_->track(black_);
                if (scored && r.state == TrackState::Lost) {
                    ++absence_.lost_in_gap;
                }
            }
        }
        degrader_.apply(gray, degraded_);
        const TrackResult r = tracker_->track(degraded_);
        if (!scored || gt == nullptr || frame == kExcludedFrame) {
            return;
        }
        ++states_[static_cast<std::size_t>(r.state)];
        const GtFrame g = to_gt_frame(degrader_.map(*gt));
        const fap::tools::TrackedPoints pts = tracked_points(r);
        score_.add(g, &pts, r.state == TrackState::Lost);
        if (condition_.kind == Kind::Absence && absence_.before_frame > 0 &&
            frame - absence_.before_frame < kAfterReturnFrames) {
            after_return(r, g, frame - absence_.before_frame);
        }
    }

    [[nodiscard]] nlohmann::ordered_json figures() const {
        using fap::tools::number_or_null;
        nlohmann::ordered_json j;
        j["what"] = condition_.what;
        j["frame_size"] = {degrader_.size().width, degrader_.size().height};
        if (!error_.empty()) {
            j["error"] = error_;
            return j;
        }
        const auto fraction = [&](const std::string& group) {
            return number_or_null(score_.group(group).median_iod / 100);
        };
        j["frames_scored"] = score_.frames();
        j["pupils_median_iod"] = fraction("pupils");
        j["pupils_p90_iod"] = number_or_null(score_.group("pupils").p90_iod / 100);
        j["lip_corners_median_iod"] = fraction("lip_corners");
        j["brows_median_iod"] = fraction("brows");
        j["inner_lip_gap_median_iod"] = number_or_null(score_.inner_lip_gap().median_iod / 100);
        j["pupils_defined"] = score_.group("pupils").coverage();
        for (std::size_t s = 0; s < states_.size(); ++s) {
            j["states"][std::string(tracker::to_string(static_cast<TrackState>(s)))] = states_[s];
        }
        if (condition_.kind == Kind::Absence) {
            nlohmann::ordered_json a;
            a["gap_before_frame"] = absence_.before_frame;
            a["gap_frames"] = kGapFrames;
            a["gap_lost_frames"] = absence_.lost_in_gap;
            a["reacquire_frames"] = absence_.reacquire_frames
                                            ? nlohmann::ordered_json(*absence_.reacquire_frames)
                                            : nlohmann::ordered_json();
            a["after_return_pupils_p90_iod"] =
                    number_or_null(fap::tools::quantile(absence_.pupil_errors, 0.9));
            a["after_return_pupils_defined"] =
                    absence_.pupils_scored ? static_cast<double>(absence_.pupil_errors.size()) /
                                                     absence_.pupils_scored
                                           : 0.0;
            a["after_return_held_frames"] = absence_.held;
            j["absence"] = a;
        }
        nlohmann::ordered_json detail;
        score_.write_json(detail);
        j["eval_tracking"] = detail;
        return j;
    }

private:
    void after_return(const TrackResult& r, const GtFrame& g, int since_return) {
        absence_.held += r.state == TrackState::Held ? 1 : 0;
        const double iod = fap::tools::gt_iod(g);
        bool back = true;
        for (const auto& [p, gi] :
             {std::pair{TrackedPoint::LeftPupil, 36}, std::pair{TrackedPoint::RightPupil, 31}}) {
            ++absence_.pupils_scored;
            const auto& q = r.point(p);
            if (!q) {
                back = false;
                continue;
            }
            const double e = fap::tools::distance({q->x, q->y}, fap::tools::gt_at(g, gi)) / iod;
            absence_.pupil_errors.push_back(e);
            back = back && e <= kReacquiredIod;
        }
        if (back && !absence_.reacquire_frames) {
            absence_.reacquire_frames = since_return;
        }
    }

    const Condition& condition_;
    Degrader degrader_;
    std::optional<tracker::FaceTracker> tracker_;
    std::string error_;
    cv::Mat degraded_, black_;
    TrackingScore score_;
    std::array<std::size_t, 4> states_{};
    AbsenceFigures absence_;
};

// --- output -------------------------------------------------------------------------------------

std::string cell(const nlohmann::ordered_json& v, const char* fmt = "%.3f") {
    if (!v.is_number()) {
        return "-";
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, fmt, v.get<double>());
    return buf;
}

void print_markdown(const nlohmann::ordered_json& out) {
    std::printf(
            "\n| condition (%s, frames %s, %s init) | pupils | lip corners | brows | "
            "inner-lip gap | pupils defined | tracking / eye_closed / held / lost |\n"
            "|---|---|---|---|---|---|---|\n",
            out["half"].get<std::string>().c_str(), out["frames"].get<std::string>().c_str(),
            out["init"].get<std::string>().c_str());
    for (const auto& [name, c] : out["conditions"].items()) {
        if (c.contains("error")) {
            std::printf("| %s | %s | | | | | |\n", name.c_str(),
                        c["error"].get<std::string>().c_str());
            continue;
        }
        const auto& s = c["states"];
        std::printf("| %s | %s | %s | %s | %s | %s %% | %d / %d / %d / %d |\n", name.c_str(),
                    cell(c["pupils_median_iod"]).c_str(), cell(c["lip_corners_median_iod"]).c_str(),
                    cell(c["brows_median_iod"]).c_str(),
                    cell(c["inner_lip_gap_median_iod"]).c_str(),
                    cell(100.0 * c["pupils_defined"].get<double>(), "%.1f").c_str(),
                    s["tracking"].get<int>(), s["eye_closed"].get<int>(), s["held"].get<int>(),
                    s["lost"].get<int>());
    }
    for (const auto& [name, c] : out["conditions"].items()) {
        if (!c.contains("absence")) {
            continue;
        }
        const auto& a = c["absence"];
        std::printf(
                "\n%s: %d black frames before frame %d: %d Lost; pupils within 5 %% IOD %s "
                "frames after the return; over the %d frames after it: pupils p90 %s IOD "
                "(defined %s %%), %d frames held\n",
                name.c_str(), a["gap_frames"].get<int>(), a["gap_before_frame"].get<int>(),
                a["gap_lost_frames"].get<int>(),
                a["reacquire_frames"].is_null()
                        ? "never"
                        : std::to_string(a["reacquire_frames"].get<int>()).c_str(),
                kAfterReturnFrames, cell(a["after_return_pupils_p90_iod"]).c_str(),
                cell(100.0 * a["after_return_pupils_defined"].get<double>(), "%.1f").c_str(),
                a["after_return_held_frames"].get<int>());
    }
}

/// The figure at `path` ("absence.reacquire_frames") of one condition's JSON, or nullptr.
const nlohmann::ordered_json* find_figure(const nlohmann::ordered_json& c,
                                          const std::string& path) {
    const nlohmann::ordered_json* at = &c;
    std::istringstream is(path);
    std::string key;
    while (std::getline(is, key, '.')) {
        if (!at->is_object() || !at->contains(key)) {
            return nullptr;
        }
        at = &(*at)[key];
    }
    return at;
}

/// Compares the figures with the thresholds for this half and init; prints every failure.
/// Thresholds: {"<half>": {"<init>": {"<condition>": {"<figure>": {"max": x} or {"min": x}}}}}.
/// Throws fap::InputError for a malformed file or a threshold on a figure that does not exist.
bool check(const nlohmann::ordered_json& out, const std::string& path) {
    std::ifstream in(path);
    if (!in) {
        throw fap::InputError("cannot read --check '" + path + "'");
    }
    nlohmann::ordered_json t;
    try {
        t = nlohmann::ordered_json::parse(in, nullptr, true, true);
    } catch (const nlohmann::json::exception& e) {
        throw fap::InputError("--check '" + path + "': " + e.what());
    }
    const std::string half = out["half"], init = out["init"];
    if (!t.contains(half) || !t[half].contains(init)) {
        throw fap::InputError("--check '" + path + "' has no thresholds for \"" + half + "\" / \"" +
                              init + "\"");
    }
    int failures = 0, checked = 0;
    for (const auto& [name, figures] : t[half][init].items()) {
        if (!out["conditions"].contains(name)) {
            continue;  // not run (--conditions)
        }
        const auto& c = out["conditions"][name];
        for (const auto& [figure, limit] : figures.items()) {
            const auto* v = find_figure(c, figure);
            if (v == nullptr && !c.contains("error")) {
                throw fap::InputError("--check '" + path + "': " + name + " has no figure '" +
                                      figure + "'");
            }
            for (const auto& [bound, x] : limit.items()) {
                if (bound != "max" && bound != "min") {
                    throw fap::InputError("--check '" + path + "': " + name + "." + figure +
                                          ": expected \"max\" or \"min\", got \"" + bound + "\"");
                }
                ++checked;
                const double lim = x.get<double>();
                const bool ok =
                        v != nullptr && v->is_number() &&
                        (bound == "max" ? v->get<double>() <= lim : v->get<double>() >= lim);
                if (!ok) {
                    ++failures;
                    std::printf("FAIL %s %s = %s, %s %g\n", name.c_str(), figure.c_str(),
                                v ? v->dump().c_str() : "(none)", bound.c_str(), lim);
                }
            }
        }
    }
    std::printf("check %s: %d of %d thresholds met\n", path.c_str(), checked - failures, checked);
    return failures == 0;
}

}  // namespace

int main(int argc, char** argv) {
    std::string help_conditions;
    for (const Condition& c : conditions()) {
        help_conditions += "\n  " + c.name + ": " + c.what;
    }
    CLI::App app{
            "eval_robustness: the tracker on degraded copies of franck.webm, scored against "
            "the FG-NET GT as eval_tracking scores (errors as fractions of the GT IOD). "
            "Conditions:" +
            help_conditions +
            "\nExit codes: 0 done, 1 error, 2 usage, 3 a --check threshold failed, 77 the "
            "data is absent."};
    std::string data = FAP_SHARED_DATA, init = "gt", half = "tune", json_path, check_path;
    std::vector<std::string> only;
    int max_frames = 0;
    app.add_option("--data", data, "Shared data folder (video/franck.webm, talking_face_gt/)")
            ->capture_default_str();
    app.add_option("--init", init, "Init boxes: gt (from the GT of frame 0) or auto (auto_init)")
            ->check(CLI::IsMember({"gt", "auto"}))
            ->capture_default_str();
    app.add_option("--half", half,
                   "Scored frames: tune (0-2499) or report (2500-4997, held out); tracking "
                   "always starts at frame 0")
            ->check(CLI::IsMember({"tune", "report"}))
            ->capture_default_str();
    app.add_option("--conditions", only, "Run only these conditions (default: all)");
    app.add_option("--max-frames", max_frames,
                   "Stop after this many source frames (0: the whole half)")
            ->check(CLI::NonNegativeNumber);
    app.add_option("--json", json_path, "Also write the figures as JSON");
    app.add_option("--check", check_path,
                   "Thresholds JSON: exit 3 when a figure is beyond its threshold");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        std::vector<const Condition*> selected;
        for (const Condition& c : conditions()) {
            if (only.empty() || std::find(only.begin(), only.end(), c.name) != only.end()) {
                selected.push_back(&c);
            }
        }
        for (const std::string& name : only) {
            if (std::none_of(conditions().begin(), conditions().end(),
                             [&](const Condition& c) { return c.name == name; })) {
                std::cerr << "eval_robustness: error: --conditions: unknown condition '" << name
                          << "' (expected one of:" << help_conditions << ")\n";
                return 2;
            }
        }
        const std::filesystem::path video = std::filesystem::path(data) / "video" / "franck.webm";
        const std::filesystem::path gt_path =
                std::filesystem::path(data) / "talking_face_gt" / "franck_gt68_webm360.txt";
        if (!std::filesystem::exists(video) || !std::filesystem::exists(gt_path)) {
            std::cerr << "eval_robustness: skipped: no " << video << " or " << gt_path << '\n';
            return kSkippedReturnCode;
        }
        const auto gt = tracker::test::load_franck_gt(gt_path.string());
        if (gt.empty()) {
            throw fap::InputError("cannot parse GT '" + gt_path.string() + "'");
        }
        cv::VideoCapture cap(video.string());
        cv::Mat bgr, gray;
        if (!cap.isOpened() || !cap.read(bgr)) {
            throw fap::InputError("cannot decode video '" + video.string() + "'");
        }
        const bool report = half == "report";
        const int first_scored = report ? kReportFirst : 0;
        int end = report ? static_cast<int>(gt.size()) : kReportFirst;
        if (max_frames > 0) {
            end = std::min(end, max_frames);
        }
        cv::Point2f face_centre(0, 0);
        for (const cv::Point2f& p : gt[0]) {
            face_centre += p / static_cast<float>(gt[0].size());
        }

        const auto t0 = std::chrono::steady_clock::now();
        cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
        std::vector<ConditionRun> runs;
        runs.reserve(selected.size());
        for (const Condition* c : selected) {
            runs.emplace_back(*c, gray.size(), face_centre);
        }
        cv::parallel_for_(cv::Range(0, static_cast<int>(runs.size())), [&](const cv::Range& r) {
            for (int i = r.start; i < r.end; ++i) {
                runs[static_cast<std::size_t>(i)].init(gray, gt[0], init == "auto");
            }
        });
        int frame = 0;
        for (; frame < end; ++frame) {
            if (frame > 0) {
                if (!cap.read(bgr)) {
                    break;
                }
                cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
            }
            const auto* g = frame < static_cast<int>(gt.size())
                                    ? &gt[static_cast<std::size_t>(frame)]
                                    : nullptr;
            const bool scored = frame >= first_scored;
            cv::parallel_for_(cv::Range(0, static_cast<int>(runs.size())), [&](const cv::Range& r) {
                for (int i = r.start; i < r.end; ++i) {
                    runs[static_cast<std::size_t>(i)].step(gray, frame, g, scored);
                }
            });
        }
        const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

        nlohmann::ordered_json out;
        out["video"] = video.string();
        out["half"] = half;
        out["frames"] = std::to_string(first_scored) + "-" + std::to_string(frame - 1);
        out["init"] = init;
        out["frames_decoded"] = frame;
        out["threads"] = cv::getNumThreads();
        out["run_time_s"] = seconds;
        for (const ConditionRun& r : runs) {
            out["conditions"][r.condition().name] = r.figures();
        }
        print_markdown(out);
        std::printf("\n%zu conditions x %d frames in %.1f s (%d threads)\n", runs.size(), frame,
                    seconds, cv::getNumThreads());
        if (!json_path.empty()) {
            fap::tools::write_json_atomic(json_path, out);
        }
        if (!check_path.empty() && !check(out, check_path)) {
            return kCheckFailedReturnCode;
        }
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "eval_robustness: error: " << e.what() << '\n';
        return 1;
    }
}
