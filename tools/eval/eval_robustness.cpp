// SPDX-License-Identifier: MIT
// eval_robustness: the tracker on degraded copies of franck.webm (dim room, compression, noise,
// face size, head roll, the face gone for 2 s), scored against the FG-NET GT as eval_tracking
// scores a track.csv (tracking_score.hpp). The video is decoded once; every frame is degraded per
// condition and fed to that condition's own tracker, so all conditions run in one pass. The
// tracker is fapcast's (eval_robustness) or dlib's 68-point model (eval_robustness_dlib).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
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

#include "condition_families.hpp"
#include "degraded_video.hpp"
#include "fap/error.hpp"
#include "fap/program/run_main.hpp"
#include "franck_gt.hpp"
#include "tool_json.hpp"
#include "tracker/init_boxes.hpp"
#include "tracker_under_test.hpp"
#include "tracking_score.hpp"

namespace {

using fap::tools::GtFrame;
using fap::tools::Pt;
using fap::tools::TrackingScore;
using tracker::TrackedPoint;
using tracker::TrackResult;
using tracker::TrackState;
using tracker::test::Degradation;
using tracker::test::DegradationKind;

constexpr int kSkippedReturnCode = 77;  // ctest SKIP_RETURN_CODE: the shared data is absent
constexpr int kCheckFailedReturnCode = 3;
constexpr int kReportFirst = 2500;    // tune = 0-2499, report = 2500-4997
constexpr int kExcludedFrame = 3977;  // broken GT (eval_tracking's default --exclude)
constexpr int kAfterReturnFrames = 500;
const std::vector<int> kFranckGapStarts{1000, 3500};  // `absence`: one gap in each half
const std::vector<int> kVideoGapStarts{250};          // --video: after 10 s
constexpr double kReacquiredIod = 0.05;               // both pupils within 5 % of the IOD
constexpr double kFps = 25;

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

/// The face of `frame` (degraded) zoomed to about 400 px, GT points green (when there is a GT),
/// tracked points red. Without a GT the crop is around the tracked points, or the whole frame.
void write_snapshot(const std::string& path, const cv::Mat& frame, const GtFrame* g,
                    const TrackResult& r, const std::string& label) {
    std::vector<Pt> around;
    double iod = 0;
    if (g != nullptr) {
        around = *g;
        iod = fap::tools::gt_iod(*g);
    } else {
        for (const auto& p : r.points) {
            if (p) {
                around.push_back({p->x, p->y});
            }
        }
        const auto& a = r.point(TrackedPoint::LeftPupil);
        const auto& b = r.point(TrackedPoint::RightPupil);
        iod = a && b ? cv::norm(*a - *b) : 0;
    }
    cv::Rect roi(0, 0, frame.cols, frame.rows);
    if (!around.empty() && iod > 0) {
        Pt c{0, 0};
        for (const Pt& p : around) {
            c.x += p.x / static_cast<double>(around.size());
            c.y += p.y / static_cast<double>(around.size());
        }
        roi &= cv::Rect(static_cast<int>(c.x - 1.3 * iod), static_cast<int>(c.y - 1.3 * iod),
                        static_cast<int>(2.6 * iod), static_cast<int>(2.6 * iod));
    }
    const double zoom = 400.0 / std::max(1, std::max(roi.width, roi.height));
    cv::Mat big;
    cv::resize(frame(roi), big, cv::Size(), zoom, zoom, cv::INTER_CUBIC);
    cv::cvtColor(big, big, cv::COLOR_GRAY2BGR);
    const auto mark = [&](Pt p, const cv::Scalar& colour) {
        cv::circle(big,
                   cv::Point(static_cast<int>((p.x - roi.x + 0.5) * zoom),
                             static_cast<int>((p.y - roi.y + 0.5) * zoom)),
                   3, colour, -1);
    };
    if (g != nullptr) {
        for (const auto& feat : fap::tools::scored_features()) {
            mark(feat.point(*g), {0, 255, 0});
        }
    }
    for (const auto& p : r.points) {
        if (p) {
            mark({p->x, p->y}, {0, 0, 255});
        }
    }
    cv::putText(big, label + " " + std::string(tracker::to_string(r.state)), {5, 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 255, 255}, 1);
    if (!cv::imwrite(path, big)) {
        throw fap::InputError("cannot write snapshot '" + path + "' (does --snap-dir exist?)");
    }
}

/// What happened around the absence in the scored half.
struct AbsenceFigures {
    int before_frame = 0;
    int lost_in_gap = 0;
    std::optional<int> found_frames;      // frames after the return until the state is not Lost
    std::optional<int> reacquire_frames;  // frames after the return until the pupils are back
    std::vector<double> pupil_errors;     // IOD fractions, defined pupils, 500 frames after
    int pupils_scored = 0;                // pupils evaluated in those frames (defined or not)
    int held = 0;
};

class ConditionRun {
public:
    /// `gap_starts`: the source frames `absence` inserts its black frames before.
    ConditionRun(const Degradation& c, cv::Size in_size, cv::Point2f face_centre,
                 const std::vector<int>& gap_starts)
        : condition_(c),
          in_size_(in_size),
          face_centre_(face_centre),
          degrader_(c, in_size, face_centre),
          gap_starts_(gap_starts),
          score_(kFps) {}

    [[nodiscard]] const Degradation& condition() const { return condition_; }

    /// Starts the tracker on (degraded) frame 0 with boxes from its GT `gt0`. When `gt0` is
    /// null, fapcast starts as tracker_node --auto-init does (tracker::AutoInitPicker on the
    /// degraded first frames `head`): on frame 0, or on the later frame the picker chooses, the
    /// frames before it counting as lost. Records the error instead of throwing.
    void init(const std::vector<cv::Mat>& head, const std::vector<cv::Point2f>* gt0) {
        degrader_.apply_bgr(head.front(), degraded_);
        const bool pick = gt0 == nullptr && tracker::test::tracker_under_test_name() == "fapcast";
        try {
            if (pick) {
                pick_init_frame(head);
            }
            if (init_frame_ > 0) {
                return;  // step() starts the tracker on that frame
            }
            const auto boxes = [&] {
                if (gt0 != nullptr) {
                    return tracker::test::boxes_from_gt(degrader_.map(*gt0));
                }
                const auto b = tracker::auto_init(degraded_);
                if (!b) {
                    throw std::runtime_error("auto_init found no face on the degraded frame 0");
                }
                return *b;
            };
            tracker_ = tracker::test::make_tracker_under_test(degraded_, boxes);
        } catch (const std::exception& e) {
            error_ = std::string("tracker init failed: ") + e.what();
        }
    }

    /// Every `every`-th scored frame goes to `dir` as a snapshot (write_snapshot).
    void snapshots(const std::string& dir, int every) {
        snap_dir_ = dir;
        snap_every_ = every;
    }

    /// Tracks source frame `frame` (after the inserted black frames, for `absence`); counts it
    /// when `scored`, and scores it against `gt` when there is one.
    void step(const cv::Mat& bgr, int frame, const std::vector<cv::Point2f>* gt, bool scored) {
        if (!degrader_.feeds(frame)) {
            return;  // a halved frame rate: this frame never reaches the tracker
        }
        if (!tracker_ && frame < init_frame_) {
            degrader_.apply_bgr(bgr, degraded_);
            if (scored && frame != kExcludedFrame) {  // no face yet: lost
                ++frames_;
                ++states_[std::string(tracker::to_string(TrackState::Lost))];
                if (gt != nullptr) {
                    score_.add(to_gt_frame(degrader_.map(*gt)), nullptr, true);
                }
            }
            return;
        }
        if (!tracker_ && frame == init_frame_ && init_boxes_ && error_.empty()) {
            degrader_.apply_bgr(bgr, degraded_);
            try {
                tracker_ = tracker::test::make_tracker_under_test(degraded_,
                                                                  [&] { return *init_boxes_; });
            } catch (const std::exception& e) {
                error_ = std::string("tracker init failed: ") + e.what();
                return;
            }
            track_degraded(frame, gt, scored);
            return;
        }
        if (!tracker_) {
            return;
        }
        if (condition_.kind == DegradationKind::Absence &&
            std::find(gap_starts_.begin(), gap_starts_.end(), frame) != gap_starts_.end()) {
            black_.create(degrader_.size(), CV_8UC1);
            black_.setTo(0);
            if (scored) {
                absence_.before_frame = frame;
            }
            for (int i = 0; i < tracker::test::kAbsenceFrames; ++i) {
                const TrackResult r = tracker_->track(black_);
                if (scored && r.state == TrackState::Lost) {
                    ++absence_.lost_in_gap;
                }
            }
        }
        degrader_.apply_bgr(bgr, degraded_);
        track_degraded(frame, gt, scored);
    }

    /// Tracks `degraded_`, source frame `frame`, and scores it as step() says.
    void track_degraded(int frame, const std::vector<cv::Point2f>* gt, bool scored) {
        const TrackResult r = tracker_->track(degraded_);
        if (!scored || frame == kExcludedFrame) {
            return;
        }
        ++frames_;
        ++states_[std::string(tracker::to_string(r.state))];
        for (const TrackedPoint p : {TrackedPoint::LeftPupil, TrackedPoint::RightPupil}) {
            pupils_defined_ += r.point(p) ? 1 : 0;
        }
        std::optional<GtFrame> g;
        if (gt != nullptr) {
            g = to_gt_frame(degrader_.map(*gt));
            const fap::tools::TrackedPoints pts = tracked_points(r);
            score_.add(*g, &pts, r.state == TrackState::Lost);
        }
        if (snap_every_ > 0 && frame % snap_every_ == 0) {
            write_snapshot(snap_dir_ + "/" + condition_.name + "_" + std::to_string(frame) + ".png",
                           degraded_, g ? &*g : nullptr, r,
                           condition_.name + " " + std::to_string(frame));
        }
        if (condition_.kind == DegradationKind::Absence && absence_.before_frame > 0 &&
            frame - absence_.before_frame < kAfterReturnFrames) {
            after_return(r, g ? &*g : nullptr, frame - absence_.before_frame);
        }
    }

    [[nodiscard]] nlohmann::ordered_json figures() const {
        using fap::tools::number_or_null;
        nlohmann::ordered_json j;
        j["what"] = condition_.what;
        if (!condition_.family.empty()) {
            j["family"] = condition_.family;
        }
        j["frame_size"] = {degrader_.size().width, degrader_.size().height};
        if (!error_.empty()) {
            j["error"] = error_;
            return j;
        }
        const auto fraction = [&](const std::string& group) {
            return number_or_null(score_.group(group).median_iod / 100);
        };
        j["init_frame"] = init_frame_;  // the frame the tracker started on (--init auto)
        j["frames_scored"] = frames_;
        j["pupils_median_iod"] = fraction("pupils");
        j["pupils_p90_iod"] = number_or_null(score_.group("pupils").p90_iod / 100);
        j["lip_corners_median_iod"] = fraction("lip_corners");
        j["brows_median_iod"] = fraction("brows");
        j["inner_lip_gap_median_iod"] = number_or_null(score_.inner_lip_gap().median_iod / 100);
        j["pupils_defined"] =
                frames_ ? static_cast<double>(pupils_defined_) / static_cast<double>(2 * frames_)
                        : 0.0;
        for (const TrackState s :
             {TrackState::Tracking, TrackState::EyeClosed, TrackState::Held, TrackState::Lost}) {
            j["states"][std::string(tracker::to_string(s))] = 0;  // the table's columns
        }
        for (const auto& [state, n] : states_) {
            j["states"][state] = n;
        }
        // The gap's figures, when the run reached it (--max-frames may stop before).
        if (condition_.kind == DegradationKind::Absence && absence_.before_frame > 0) {
            nlohmann::ordered_json a;
            a["gap_before_frame"] = absence_.before_frame;
            a["gap_frames"] = tracker::test::kAbsenceFrames;
            a["gap_lost_frames"] = absence_.lost_in_gap;
            a["found_frames"] = absence_.found_frames.value_or(kAfterReturnFrames);
            a["reacquired"] = absence_.reacquire_frames.has_value();
            a["reacquire_frames"] = absence_.reacquire_frames.value_or(kAfterReturnFrames);
            a["after_return_pupils_p90_iod"] =
                    number_or_null(fap::tools::quantile(absence_.pupil_errors, 0.9));
            a["after_return_pupils_defined"] =
                    absence_.pupils_scored ? static_cast<double>(absence_.pupil_errors.size()) /
                                                     absence_.pupils_scored
                                           : 0.0;
            a["after_return_held_frames"] = absence_.held;
            j["absence"] = a;
        }
        if (score_.frames() > 0) {
            nlohmann::ordered_json detail;
            score_.write_json(detail);
            j["eval_tracking"] = detail;
        }
        return j;
    }

private:
    void after_return(const TrackResult& r, const GtFrame* g, int since_return) {
        absence_.held += r.state == TrackState::Held ? 1 : 0;
        if (r.state != TrackState::Lost && !absence_.found_frames) {
            absence_.found_frames = since_return;
        }
        if (g == nullptr) {
            return;
        }
        const double iod = fap::tools::gt_iod(*g);
        bool back = true;
        for (const auto& [p, gi] :
             {std::pair{TrackedPoint::LeftPupil, 36}, std::pair{TrackedPoint::RightPupil, 31}}) {
            ++absence_.pupils_scored;
            const auto& q = r.point(p);
            if (!q) {
                back = false;
                continue;
            }
            const double e = fap::tools::distance({q->x, q->y}, fap::tools::gt_at(*g, gi)) / iod;
            absence_.pupil_errors.push_back(e);
            back = back && e <= kReacquiredIod;
        }
        if (back && !absence_.reacquire_frames) {
            absence_.reacquire_frames = since_return;
        }
    }

    // The picker sees the frames as the run will: frame 0 degraded once for the init, then every
    // frame (frame 0 again) as step() degrades them, on a degrader of its own (the same draws).
    void pick_init_frame(const std::vector<cv::Mat>& head) {
        tracker::test::FrameDegrader pre(condition_, in_size_, face_centre_);
        cv::Mat d;
        pre.apply_bgr(head.front(), d);
        tracker::AutoInitPicker picker;
        std::vector<int> offered;  // source frame of each offered frame
        for (int i = 0; i < static_cast<int>(head.size()) && !picker.decided(); ++i) {
            if (pre.feeds(i)) {
                pre.apply_bgr(head[static_cast<std::size_t>(i)], d);
                offered.push_back(i);
                picker.offer(d);
            }
        }
        picker.finish();
        if (!picker.boxes()) {
            throw std::runtime_error("auto_init found no face on the first " +
                                     std::to_string(head.size()) + " degraded frames");
        }
        init_frame_ = offered[static_cast<std::size_t>(picker.frame())];
        init_boxes_ = picker.boxes();
    }

    const Degradation& condition_;
    cv::Size in_size_;
    cv::Point2f face_centre_;
    int init_frame_ = 0;                            // the source frame the tracker starts on
    std::optional<tracker::InitBoxes> init_boxes_;  // auto-init's boxes on it (when > 0)
    tracker::test::FrameDegrader degrader_;
    std::vector<int> gap_starts_;
    std::unique_ptr<tracker::test::TrackerUnderTest> tracker_;
    std::string error_;
    cv::Mat degraded_, black_;
    TrackingScore score_;
    std::size_t frames_ = 0, pupils_defined_ = 0;  // scored frames, defined pupils in them
    std::map<std::string, std::size_t> states_;    // by to_string(TrackState)
    AbsenceFigures absence_;
    std::string snap_dir_;
    int snap_every_ = 0;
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

/// A drawn condition's name with its settings.
std::string label(const std::string& name, const nlohmann::ordered_json& c) {
    return c.contains("family") ? name + " (" + c["what"].get<std::string>() + ")" : name;
}

void print_markdown(const nlohmann::ordered_json& out) {
    std::printf(
            "\n| condition (%s, %s, frames %s, %s init) | pupils | lip corners | brows | "
            "inner-lip gap | pupils defined | tracking / eye_closed / held / lost |\n"
            "|---|---|---|---|---|---|---|\n",
            out["tracker"].get<std::string>().c_str(), out["half"].get<std::string>().c_str(),
            out["frames"].get<std::string>().c_str(), out["init"].get<std::string>().c_str());
    for (const auto& [name, c] : out["conditions"].items()) {
        if (c.contains("error")) {
            std::printf("| %s | %s | | | | | |\n", label(name, c).c_str(),
                        c["error"].get<std::string>().c_str());
            continue;
        }
        const auto& s = c["states"];
        std::string other;  // states a newer tracker may add
        for (const auto& [state, n] : s.items()) {
            if (state != "tracking" && state != "eye_closed" && state != "held" &&
                state != "lost") {
                other += " + " + state + " " + n.dump();
            }
        }
        std::printf("| %s | %s | %s | %s | %s | %s %% | %d / %d / %d / %d%s |\n",
                    label(name, c).c_str(), cell(c["pupils_median_iod"]).c_str(),
                    cell(c["lip_corners_median_iod"]).c_str(), cell(c["brows_median_iod"]).c_str(),
                    cell(c["inner_lip_gap_median_iod"]).c_str(),
                    cell(100.0 * c["pupils_defined"].get<double>(), "%.1f").c_str(),
                    s["tracking"].get<int>(), s["eye_closed"].get<int>(), s["held"].get<int>(),
                    s["lost"].get<int>(), other.c_str());
    }
    for (const auto& [name, c] : out["conditions"].items()) {
        if (!c.contains("absence")) {
            continue;
        }
        const auto& a = c["absence"];
        const auto after = [&](const char* key) {
            return a[key].get<int>() >= kAfterReturnFrames
                           ? "never in " + std::to_string(kAfterReturnFrames) + " frames"
                           : "after " + std::to_string(a[key].get<int>()) + " frames";
        };
        std::string pupils;  // needs the GT
        if (c.contains("eval_tracking")) {
            pupils = "; pupils within 5 % IOD again " + after("reacquire_frames") + ", their p90 " +
                     cell(a["after_return_pupils_p90_iod"]) +
                     " IOD over the 500 frames after the return (defined " +
                     cell(100.0 * a["after_return_pupils_defined"].get<double>(), "%.1f") + " %)";
        }
        std::printf(
                "\n%s: %d black frames before frame %d, %d of them Lost; face found again %s%s; "
                "%d of the %d frames after the return held\n",
                name.c_str(), a["gap_frames"].get<int>(), a["gap_before_frame"].get<int>(),
                a["gap_lost_frames"].get<int>(), after("found_frames").c_str(), pupils.c_str(),
                a["after_return_held_frames"].get<int>(), kAfterReturnFrames);
    }
}

/// Per family, over its draws: the worst and the 90th percentile of each error (the largest; a
/// draw that could not start counts as infinitely bad), and of "pupils defined" the worst and
/// the 10th percentile (what 90 % of the draws reach), with the worst draw's name.
nlohmann::ordered_json summarise_families(const nlohmann::ordered_json& conditions,
                                          const std::vector<ConditionRun>& runs) {
    nlohmann::ordered_json fam;
    std::map<std::string, std::vector<std::string>> members;
    std::vector<std::string> order;
    for (const ConditionRun& r : runs) {
        const std::string& f = r.condition().family;
        if (f.empty()) {
            continue;
        }
        if (!members.contains(f)) {
            order.push_back(f);
        }
        members[f].push_back(r.condition().name);
    }
    const std::vector<std::string> errors{"pupils_median_iod", "lip_corners_median_iod",
                                          "inner_lip_gap_median_iod", "brows_median_iod"};
    for (const std::string& f : order) {
        nlohmann::ordered_json j;
        j["draws"] = members[f].size();
        int failed = 0;
        const auto value = [&](const std::string& draw, const std::string& figure, double bad) {
            const auto& c = conditions[draw];
            return c.contains(figure) && c[figure].is_number() ? c[figure].get<double>() : bad;
        };
        for (const std::string& draw : members[f]) {
            failed += conditions[draw].contains("error") ? 1 : 0;
        }
        j["failed_draws"] = failed;
        const double inf = std::numeric_limits<double>::infinity();
        for (const std::string& figure : errors) {
            std::vector<double> v;
            std::string worst_draw;
            double worst = -inf;
            for (const std::string& draw : members[f]) {
                v.push_back(value(draw, figure, inf));
                if (v.back() > worst) {
                    worst = v.back();
                    worst_draw = draw;
                }
            }
            const double p90 = fap::tools::quantile(v, 0.9);
            j["worst"][figure] = std::isfinite(worst) ? nlohmann::ordered_json(worst) : nullptr;
            j["p90"][figure] = std::isfinite(p90) ? nlohmann::ordered_json(p90) : nullptr;
            j["worst_draw"][figure] = worst_draw;
        }
        std::vector<double> defined;
        std::string worst_draw;
        for (const std::string& draw : members[f]) {
            defined.push_back(value(draw, "pupils_defined", 0));
            if (defined.size() == 1 || defined.back() < value(worst_draw, "pupils_defined", 0)) {
                worst_draw = draw;
            }
        }
        j["worst"]["pupils_defined"] = *std::min_element(defined.begin(), defined.end());
        j["p90"]["pupils_defined"] = fap::tools::quantile(defined, 0.1);
        j["worst_draw"]["pupils_defined"] = worst_draw;
        fam[f] = j;
    }
    return fam;
}

void print_families(const nlohmann::ordered_json& out) {
    std::printf(
            "\n| family (%s, %s, frames %s, %s init, seed %s) | draws | pupils worst / p90 | "
            "lip corners worst / p90 | inner-lip gap worst / p90 | pupils defined worst / p90 "
            "| worst draw (pupils; corners) |\n|---|---|---|---|---|---|---|\n",
            out["tracker"].get<std::string>().c_str(), out["half"].get<std::string>().c_str(),
            out["frames"].get<std::string>().c_str(), out["init"].get<std::string>().c_str(),
            out["seed"].dump().c_str());
    for (const auto& [name, f] : out["families"].items()) {
        const auto pair = [&](const char* figure) {
            return cell(f["worst"][figure]) + " / " + cell(f["p90"][figure]);
        };
        const auto pct = [&](const char* figure) {
            return cell(100.0 * f["worst"][figure].get<double>(), "%.1f") + " / " +
                   cell(100.0 * f["p90"][figure].get<double>(), "%.1f") + " %";
        };
        const std::string failed = f["failed_draws"].get<int>() > 0
                                           ? " (" + f["failed_draws"].dump() + " failed)"
                                           : "";
        std::printf("| %s | %s%s | %s | %s | %s | %s | %s; %s |\n", name.c_str(),
                    f["draws"].dump().c_str(), failed.c_str(), pair("pupils_median_iod").c_str(),
                    pair("lip_corners_median_iod").c_str(),
                    pair("inner_lip_gap_median_iod").c_str(), pct("pupils_defined").c_str(),
                    f["worst_draw"]["pupils_median_iod"].get<std::string>().c_str(),
                    f["worst_draw"]["lip_corners_median_iod"].get<std::string>().c_str());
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

struct LimitCount {
    int checked = 0;
    int failed = 0;
};

/// Compares the figures of `conditions` with `limits` ({"<condition>" or "*" (every condition):
/// {"<figure>": {"max": x} or {"min": x}}}) and prints each one missed after `tag`.
/// Throws fap::InputError (naming `path`) for a malformed limit or a figure that does not exist.
LimitCount compare(const nlohmann::ordered_json& conditions, const nlohmann::ordered_json& limits,
                   const std::string& path, const char* tag) {
    LimitCount n;
    for (const auto& [name, figures] : limits.items()) {
        for (const auto& [cond, c] : conditions.items()) {
            if (name != "*" && name != cond) {
                continue;
            }
            for (const auto& [figure, limit] : figures.items()) {
                const auto* v = find_figure(c, figure);
                if (v == nullptr && !c.contains("error")) {
                    throw fap::InputError("--check '" + path + "': " + cond + " has no figure '" +
                                          figure + "'");
                }
                for (const auto& [bound, x] : limit.items()) {
                    if ((bound != "max" && bound != "min") || !x.is_number()) {
                        throw fap::InputError("--check '" + path + "': " + name + "." + figure +
                                              ": expected {\"max\": number} or {\"min\": "
                                              "number}, got " +
                                              limit.dump());
                    }
                    ++n.checked;
                    const double lim = x.get<double>();
                    const bool ok =
                            v != nullptr && v->is_number() &&
                            (bound == "max" ? v->get<double>() <= lim : v->get<double>() >= lim);
                    if (!ok) {
                        ++n.failed;
                        std::printf("%s %s %s = %s, %s %g\n", tag, cond.c_str(), figure.c_str(),
                                    v ? v->dump().c_str() : "(none)", bound.c_str(), lim);
                    }
                }
            }
        }
    }
    return n;
}

/// --check: the "guard" thresholds for this half and init (any miss fails), then the robustness
/// goals, "targets" (printed only). Returns whether every guard threshold was met.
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
    if (!out.contains("families") &&
        (!t.contains("guard") || !t["guard"].contains(half) || !t["guard"][half].contains(init))) {
        throw fap::InputError("--check '" + path + "' has no \"guard\" thresholds for \"" + half +
                              "\" / \"" + init + "\"");
    }
    const bool by_family = out.contains("families");
    const char* key = by_family ? "family_guard" : "guard";
    if (by_family && (!t.contains(key) || !t[key].contains(half) || !t[key][half].contains(init))) {
        throw fap::InputError("--check '" + path + "' has no \"family_guard\" thresholds for \"" +
                              half + "\" / \"" + init + "\"");
    }
    const LimitCount guard = compare(by_family ? out["families"] : out["conditions"],
                                     t[key][half][init], path, "FAIL");
    if (!by_family && t.contains("targets")) {
        const LimitCount target = compare(out["conditions"], t["targets"], path, "target missed:");
        std::printf("robustness targets: %d of %d met\n", target.checked - target.failed,
                    target.checked);
    }
    std::printf("guard thresholds (%s, %s init): %d of %d met\n", half.c_str(), init.c_str(),
                guard.checked - guard.failed, guard.checked);
    return guard.failed == 0;
}

}  // namespace

int evaluate(int argc, char** argv) {
    std::string help_conditions;
    std::string names;
    for (const Degradation& c : tracker::test::degradations()) {
        help_conditions += "\n  " + c.name + ": " + c.what;
        names += (names.empty() ? "" : ", ") + c.name;
    }
    const std::string tool = std::filesystem::path(argv[0]).filename().string();
    const std::string subject = tracker::test::tracker_under_test_name();
    CLI::App app{tool + ": the " + subject +
                 " tracker on degraded copies of franck.webm, scored against the FG-NET GT as "
                 "eval_tracking scores (errors as fractions of the GT IOD). Conditions:" +
                 help_conditions +
                 "\nExit codes: 0 done, 1 error, 2 usage, 3 a --check threshold failed, 77 the "
                 "data is absent."};
    std::string data = FAP_SHARED_DATA, init = "gt", half = "tune", json_path, check_path, snap_dir,
                other_video;
    std::vector<std::string> only;
    int max_frames = 0, snap_every = 250;
    app.add_option("--data", data, "Shared data folder (video/franck.webm, talking_face_gt/)")
            ->capture_default_str();
    app.add_option("--init", init,
                   "Init boxes: gt (from the GT of frame 0) or auto (as tracker_node --auto-init: "
                   "auto_init on the first frame the next frames confirm, the frames before it "
                   "lost)")
            ->check(CLI::IsMember({"gt", "auto"}))
            ->capture_default_str();
    app.add_option("--half", half,
                   "Scored frames: tune (0-2499) or report (2500-4997, held out); tracking "
                   "starts at frame 0 (--init auto: on the frame it chooses, the frames before "
                   "it scored lost)")
            ->check(CLI::IsMember({"tune", "report"}))
            ->capture_default_str();
    app.add_option("--video", other_video,
                   "Any other video instead of franck (no GT: auto_init, every frame counted, "
                   "states and snapshots only; absence before frame 250)");
    app.add_option("--conditions", only,
                   "Run only these conditions (default: all; with --families: none unless named)");
    std::string help_families;
    std::string family_names;
    for (const auto& f : tracker::test::condition_families()) {
        help_families += "\n  " + f.name + ": " + f.what;
        family_names += (family_names.empty() ? "" : ", ") + f.name;
    }
    std::vector<std::string> families;
    int draws = 8;
    std::uint64_t seed = 1;
    app.add_option("--families", families,
                   "Condition families to draw from (or 'all'): each gives --draws conditions "
                   "drawn with --seed, and the table gives each family's worst case and 90th "
                   "percentile over its draws. Families:" +
                           help_families);
    app.add_option("--draws", draws,
                   "Draws per family (a family with fewer distinct settings "
                   "gives those)")
            ->check(CLI::Range(1, 100))
            ->capture_default_str();
    app.add_option("--seed", seed, "Seed of the draws (the same seed, the same settings)")
            ->capture_default_str();
    app.add_option("--max-frames", max_frames,
                   "Stop after this many source frames (0: the whole half)")
            ->check(CLI::NonNegativeNumber);
    app.add_option("--json", json_path, "Also write the figures as JSON");
    app.add_option("--snap-dir", snap_dir,
                   "Write every --snap-every-th scored frame of each condition here, degraded, "
                   "as <condition>_<frame>.png (GT green, tracked red)");
    app.add_option("--snap-every", snap_every, "Frames between snapshots")
            ->check(CLI::PositiveNumber)
            ->capture_default_str();
    app.add_option("--check", check_path,
                   "Thresholds JSON: exit 3 when a figure is beyond its threshold (its \"guard\" "
                   "for the conditions, its \"family_guard\" with --families: a family's "
                   "\"worst.<figure>\" or \"p90.<figure>\")");
    try {
        app.parse(argc, argv);
        if (!check_path.empty() && subject != "fapcast") {
            throw CLI::ValidationError("--check",
                                       "the thresholds guard fapcast's tracker, not " + subject);
        }
        if (!other_video.empty()) {
            for (const char* franck_only : {"--init", "--half", "--check"}) {
                if (app.count(franck_only) > 0) {
                    throw CLI::ValidationError(franck_only, "needs franck's GT; --video has none");
                }
            }
            init = "auto";
        }
    } catch (const CLI::CallForHelp&) {
        throw fap::program::HelpRequested(app.help());
    }
    if (families.size() == 1 && families[0] == "all") {
        families.clear();
        for (const auto& f : tracker::test::condition_families()) {
            families.push_back(f.name);
        }
    }
    std::vector<const Degradation*> selected;
    for (const Degradation& c : tracker::test::degradations()) {
        if ((only.empty() && families.empty()) ||
            std::find(only.begin(), only.end(), c.name) != only.end()) {
            selected.push_back(&c);
        }
    }
    std::vector<Degradation> drawn;  // stays put: the runs keep references
    for (const std::string& f : families) {
        const auto& all = tracker::test::condition_families();
        const auto it =
                std::find_if(all.begin(), all.end(), [&](const auto& x) { return x.name == f; });
        if (it == all.end()) {
            throw fap::UsageError("--families: unknown family '" + f + "' (expected 'all' or " +
                                  family_names + ")");
        }
        const int n = it->distinct > 0 ? std::min(draws, it->distinct) : draws;
        for (int i = 0; i < n; ++i) {
            drawn.push_back(tracker::test::draw_condition(f, seed, i));
        }
    }
    for (const Degradation& d : drawn) {
        selected.push_back(&d);
    }
    for (const std::string& name : only) {
        if (std::none_of(tracker::test::degradations().begin(), tracker::test::degradations().end(),
                         [&](const Degradation& c) { return c.name == name; })) {
            throw fap::UsageError("--conditions: unknown condition '" + name +
                                  "' (expected one of: " + names + ")");
        }
    }
    const std::filesystem::path video =
            other_video.empty() ? std::filesystem::path(data) / "video" / "franck.webm"
                                : std::filesystem::path(other_video);
    const std::filesystem::path gt_path =
            std::filesystem::path(data) / "talking_face_gt" / "franck_gt68_webm360.txt";
    if (other_video.empty() &&
        (!std::filesystem::exists(video) || !std::filesystem::exists(gt_path))) {
        std::cerr << tool << ": skipped: no " << video << " or " << gt_path << '\n';
        return kSkippedReturnCode;
    }
    if (!std::filesystem::exists(video)) {
        throw fap::InputError("--video '" + video.string() + "' does not exist");
    }
    std::vector<std::vector<cv::Point2f>> gt;
    if (other_video.empty()) {
        gt = tracker::test::load_franck_gt(gt_path.string());
        if (gt.empty()) {
            throw fap::InputError("cannot parse GT '" + gt_path.string() + "'");
        }
    }
    cv::VideoCapture cap(video.string());
    cv::Mat bgr, gray;
    if (!cap.isOpened() || !cap.read(bgr)) {
        throw fap::InputError("cannot decode video '" + video.string() +
                              "' (check the path and codec)");
    }
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    const bool report = half == "report";
    const int first_scored = report && !gt.empty() ? kReportFirst : 0;
    int end = gt.empty() ? std::numeric_limits<int>::max()
                         : (report ? static_cast<int>(gt.size()) : kReportFirst);
    if (max_frames > 0) {
        end = std::min(end, max_frames);
    }
    // The centre `roll8` turns about: of the GT points, else of auto_init's boxes.
    cv::Point2f face_centre(0, 0);
    if (!gt.empty()) {
        for (const cv::Point2f& p : gt[0]) {
            face_centre += p / static_cast<float>(gt[0].size());
        }
    } else if (const auto boxes = tracker::auto_init(gray)) {
        const auto centre = [](const cv::Rect& r) {
            return cv::Point2f(static_cast<float>(r.x) + 0.5f * static_cast<float>(r.width),
                               static_cast<float>(r.y) + 0.5f * static_cast<float>(r.height));
        };
        face_centre =
                (centre(boxes->left_pupil) + centre(boxes->right_pupil) + centre(boxes->mouth)) /
                3.0f;
    } else {
        throw fap::InputError("auto_init found no face on frame 0 of '" + video.string() + "'");
    }

    const auto t0 = std::chrono::steady_clock::now();
    std::vector<ConditionRun> runs;
    runs.reserve(selected.size());
    for (const Degradation* c : selected) {
        runs.emplace_back(*c, gray.size(), face_centre,
                          gt.empty() ? kVideoGapStarts : kFranckGapStarts);
        if (!snap_dir.empty()) {
            runs.back().snapshots(snap_dir, snap_every);
        }
    }
    // --init auto starts on the frame tracker_node --auto-init would (tracker::AutoInitPicker):
    // the first frames, for the picker.
    std::vector<cv::Mat> head{bgr.clone()};
    if (init == "auto") {
        cv::VideoCapture again(video.string());
        cv::Mat f;
        for (int i = 0; i < tracker::AutoInitPicker::kWindow && again.read(f); ++i) {
            if (i > 0) {
                head.push_back(f.clone());
            }
        }
    }
    cv::parallel_for_(cv::Range(0, static_cast<int>(runs.size())), [&](const cv::Range& r) {
        for (int i = r.start; i < r.end; ++i) {
            runs[static_cast<std::size_t>(i)].init(head, init == "auto" ? nullptr : &gt[0]);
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
        const auto* g = frame < static_cast<int>(gt.size()) ? &gt[static_cast<std::size_t>(frame)]
                                                            : nullptr;
        const bool scored = frame >= first_scored;
        cv::parallel_for_(cv::Range(0, static_cast<int>(runs.size())), [&](const cv::Range& r) {
            for (int i = r.start; i < r.end; ++i) {
                runs[static_cast<std::size_t>(i)].step(bgr, frame, g, scored);
            }
        });
    }
    const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    nlohmann::ordered_json out;
    out["tracker"] = subject;
    out["video"] = video.string();
    out["half"] = gt.empty() ? "all (no GT)" : half;
    out["frames"] = std::to_string(first_scored) + "-" + std::to_string(frame - 1);
    out["init"] = subject == "fapcast" ? init : "its own detector";  // dlib needs no boxes
    out["frames_decoded"] = frame;
    out["threads"] = cv::getNumThreads();
    out["run_time_s"] = seconds;
    for (const ConditionRun& r : runs) {
        out["conditions"][r.condition().name] = r.figures();
    }
    if (!families.empty()) {
        out["seed"] = seed;
        out["families"] = summarise_families(out["conditions"], runs);
    }
    print_markdown(out);
    if (!families.empty()) {
        print_families(out);
    }
    std::printf("\n%zu conditions x %d frames in %.1f s (%d threads)\n", runs.size(), frame,
                seconds, cv::getNumThreads());
    if (!json_path.empty()) {
        fap::tools::write_json_atomic(json_path, out);
    }
    if (!check_path.empty() && !check(out, check_path)) {
        return kCheckFailedReturnCode;
    }
    return 0;
}

int main(int argc, char** argv) {
    return fap::program::run_main(std::filesystem::path(argv[0]).filename().string(), argc, argv,
                                  evaluate);
}
