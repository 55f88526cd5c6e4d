// SPDX-License-Identifier: MIT
// Developer harness: tracks franck.webm and prints per-feature errors against the FG-NET GT.
// Usage: eval_franck <shared_data_dir> [gt|auto] [tune|report] [dump.csv]
// "tune" (the default) tracks and prints frames 0-2499 only, the half the defaults are tuned on;
// "report" adds the held-out half 2500-4997. With a snapshot folder as the fifth argument, every
// 125th frame (of the printed half) is written as a 3x face crop: GT green, tracked red.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "franck_gt.hpp"

using namespace tracker;

namespace {

// Any video without GT: auto_init on frame 0, track, write every `every`-th frame with the tracked
// points (3x around the face) into snap_dir, and print the state counts.
int snapshot_video(const std::string& path, const std::string& snap_dir, int every) {
    cv::VideoCapture cap(path);
    cv::Mat bgr;
    cv::Mat gray;
    if (!cap.isOpened() || !cap.read(bgr)) {
        std::fprintf(stderr, "eval_franck: cannot read video '%s'\n", path.c_str());
        return 1;
    }
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    const auto boxes = auto_init(gray);
    if (!boxes) {
        std::fprintf(stderr, "eval_franck: auto_init found no face in '%s'\n", path.c_str());
        return 1;
    }
    FaceTracker t(*boxes, gray);
    std::map<std::string, int> states;
    int lost_run = 0;
    int max_lost_run = 0;
    for (int frame = 0;; ++frame) {
        if (frame > 0) {
            if (!cap.read(bgr)) {
                break;
            }
            cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
        }
        const TrackResult r = t.track(gray);
        states[std::string(to_string(r.state))]++;
        lost_run = r.state == TrackState::Lost ? lost_run + 1 : 0;
        max_lost_run = std::max(max_lost_run, lost_run);
        if (frame % every != 0) {
            continue;
        }
        const cv::Point2f a = r.point(TrackedPoint::LeftPupil).value_or(cv::Point2f(0, 0));
        const cv::Point2f b = r.point(TrackedPoint::RightPupil).value_or(cv::Point2f(0, 0));
        const float iod = std::max(20.0f, static_cast<float>(cv::norm(a - b)));
        const cv::Point2f c = r.state == TrackState::Lost
                                      ? cv::Point2f(static_cast<float>(gray.cols) / 2,
                                                    static_cast<float>(gray.rows) / 2)
                                      : 0.5f * (a + b) + cv::Point2f(0, 0.6f * iod);
        const cv::Rect roi =
                cv::Rect(static_cast<int>(c.x - 1.2f * iod), static_cast<int>(c.y - 1.3f * iod),
                         static_cast<int>(2.4f * iod), static_cast<int>(2.4f * iod)) &
                cv::Rect(0, 0, gray.cols, gray.rows);
        const double zoom = std::max(1.0, 400.0 / std::max(1, roi.width));
        cv::Mat big;
        cv::resize(bgr(roi), big, cv::Size(), zoom, zoom, cv::INTER_CUBIC);
        for (const auto& p : r.points) {
            if (p) {
                const cv::Point2f o =
                        (*p - cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y))) *
                        static_cast<float>(zoom);
                cv::circle(big, cv::Point(static_cast<int>(o.x), static_cast<int>(o.y)), 3,
                           {0, 0, 255}, -1);
            }
        }
        cv::putText(big, std::to_string(frame) + " " + std::string(to_string(r.state)), {5, 20},
                    cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 255, 255}, 1);
        cv::imwrite(snap_dir + "/v" + std::to_string(frame) + ".png", big);
    }
    for (const auto& [k, v] : states) {
        std::printf("state %s %d\n", k.c_str(), v);
    }
    std::printf("max_lost_run %d\n", max_lost_run);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc >= 4 && std::string(argv[1]) == "video") {
        return snapshot_video(argv[2], argv[3], argc > 4 ? std::max(1, std::atoi(argv[4])) : 50);
    }
    if (argc < 2) {
        std::fprintf(stderr,
                     "usage: eval_franck <shared_data_dir> [gt|auto] [tune|report] [dump.csv] "
                     "[snap_dir]\n       eval_franck video <video> <snap_dir> [every]\n");
        return 2;
    }
    const std::string data = argv[1];
    const std::string mode = argc > 2 ? argv[2] : "gt";
    const std::string half = argc > 3 ? argv[3] : "tune";
    if (half != "tune" && half != "report") {
        std::fprintf(stderr, "eval_franck: third argument must be tune or report, got '%s'\n",
                     half.c_str());
        return 2;
    }
    const bool report = half == "report";
    const auto gt = test::load_franck_gt(data + "/talking_face_gt/franck_gt68_webm360.txt");
    cv::VideoCapture cap(data + "/video/franck.webm");
    if (gt.empty() || !cap.isOpened()) {
        std::fprintf(stderr, "cannot read data\n");
        return 1;
    }
    FILE* dump = argc > 4 ? std::fopen(argv[4], "w") : nullptr;
    const std::string snap_dir = argc > 5 ? argv[5] : "";
    cv::Mat bgr;
    cv::Mat gray;
    cap >> bgr;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    InitBoxes boxes;
    if (mode == "auto") {
        auto b = auto_init(gray);
        if (!b) {
            std::fprintf(stderr, "auto_init found no face\n");
            return 1;
        }
        boxes = *b;
    } else {
        boxes = test::boxes_from_gt(gt[0]);
    }
    FaceTracker t(boxes, gray);
    for (int i = 0; i < kNumTrackedPoints; ++i) {
        const auto p = static_cast<TrackedPoint>(i);
        const auto n = *t.neutral().point(p);
        const auto gp = test::gt_point(gt[0], p);
        std::printf("neutral %s: %.1f %.1f  gt %.1f %.1f\n", feature_point_of(p).str().c_str(), n.x,
                    n.y, gp->x, gp->y);
    }
    // errors[range][point] (px) and normalised
    std::map<int, std::vector<std::vector<float>>> err_px, err_iod;
    for (int r = 0; r < 2; ++r) {
        err_px[r].assign(kNumTrackedPoints, {});
        err_iod[r].assign(kNumTrackedPoints, {});
    }
    int lost_run = 0, max_lost_run = 0, lost_total = 0, closed = 0, held = 0;
    int held_mouth = 0, held_eye = 0, held_brows = 0, held_run = 0, max_held_run = 0;
    int frame = 0;
    std::map<std::string, int> shapes;
    while (true) {
        if (frame > 0) {
            cap >> bgr;
            if (bgr.empty())
                break;
            cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
        }
        const TrackResult r = t.track(gray);
        if (frame >= static_cast<int>(gt.size()) || (!report && frame >= 2500))
            break;
        const auto& g = gt[static_cast<std::size_t>(frame)];
        if (r.state == TrackState::Lost) {
            ++lost_total;
            max_lost_run = std::max(max_lost_run, ++lost_run);
        } else {
            lost_run = 0;
        }
        if (r.state == TrackState::EyeClosed)
            ++closed;
        if (r.state == TrackState::Held)
            ++held;
        held_mouth += r.held_mouth ? 1 : 0;
        held_eye += r.held_left_eye || r.held_right_eye ? 1 : 0;
        held_brows += r.held_brows ? 1 : 0;
        held_run = r.state == TrackState::Held ? held_run + 1 : 0;
        max_held_run = std::max(max_held_run, held_run);
        shapes[std::string(r.mouth_shape)]++;
        const float iod = static_cast<float>(cv::norm(g[31] - g[36]));
        const int range = frame < 2500 ? 0 : 1;
        if (dump)
            std::fprintf(dump, "%d,%d", frame, static_cast<int>(r.state));
        for (int i = 0; i < kNumTrackedPoints; ++i) {
            const auto p = static_cast<TrackedPoint>(i);
            const auto& tp = r.point(p);
            const auto gp = test::gt_point(g, p);
            if (dump)
                std::fprintf(dump, ",%.2f,%.2f", tp ? tp->x : -1.f, tp ? tp->y : -1.f);
            if (frame == 3977 || !gp)
                continue;
            // Lost or undefined points count at the neutral position's error (held neutral).
            cv::Point2f q = tp ? *tp : *t.neutral().point(p);
            float e = static_cast<float>(cv::norm(q - *gp));
            if (p == TrackedPoint::LeftUpperLid || p == TrackedPoint::RightUpperLid ||
                p == TrackedPoint::LeftLowerLid || p == TrackedPoint::RightLowerLid)
                e = std::abs(q.y - gp->y);
            err_px[range][static_cast<std::size_t>(i)].push_back(e);
            err_iod[range][static_cast<std::size_t>(i)].push_back(100.f * e / iod);
        }
        if (dump)
            std::fprintf(dump, "\n");
        if (!snap_dir.empty() && frame % 125 == 0) {
            // Face at 3x, and the mouth at 6x (the corners are a few pixels wide).
            const cv::Point2f fc = 0.5f * (g[36] + g[31]) + cv::Point2f(0, 0.6f * iod);
            const cv::Point2f mc = 0.5f * (g[48] + g[54]);
            const auto snap = [&](cv::Point2f c, float hw, float hh, float zoom, const char* tag) {
                const cv::Rect roi =
                        cv::Rect(static_cast<int>(c.x - hw * iod), static_cast<int>(c.y - hh * iod),
                                 static_cast<int>(2 * hw * iod), static_cast<int>(2 * hh * iod)) &
                        cv::Rect(0, 0, gray.cols, gray.rows);
                cv::Mat big;
                cv::resize(bgr(roi), big, cv::Size(), zoom, zoom, cv::INTER_CUBIC);
                const auto mark = [&](cv::Point2f q, cv::Scalar col) {
                    const cv::Point2f o =
                            (q - cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y)) +
                             cv::Point2f(0.5f, 0.5f)) *
                            zoom;
                    cv::circle(big, cv::Point(static_cast<int>(o.x), static_cast<int>(o.y)), 2, col,
                               -1);
                };
                for (int i = 0; i < kNumTrackedPoints; ++i) {
                    const auto p = static_cast<TrackedPoint>(i);
                    if (const auto gp = test::gt_point(g, p))
                        mark(*gp, {0, 255, 0});
                    if (const auto& tp = r.point(p))
                        mark(*tp, {0, 0, 255});
                }
                cv::imwrite(snap_dir + "/" + tag + std::to_string(frame) + ".png", big);
            };
            snap(fc, 1.1f, 1.2f, 3, "f");
            snap(mc, 0.6f, 0.35f, 6, "m");
        }
        ++frame;
    }
    const auto q = [](std::vector<float> v, float f) {
        if (v.empty())
            return -1.f;
        std::sort(v.begin(), v.end());
        return v[static_cast<std::size_t>(f * static_cast<float>(v.size() - 1))];
    };
    std::printf("frames %d lost %d max_lost_run %d eye_closed %d held %d\n", frame, lost_total,
                max_lost_run, closed, held);
    std::printf("held groups: mouth %d eye %d brows %d; longest Held run %d frames\n", held_mouth,
                held_eye, held_brows, max_held_run);
    for (auto& [k, v] : shapes) std::printf("  shape %s %d\n", k.c_str(), v);
    std::printf("%-6s %-22s | %8s %8s %8s %8s | %8s %8s %8s %8s\n", "fp", "point", "med0px",
                "p90px", "med0%", "p90%", "med1px", "p90px", "med1%", "p90%");
    for (int i = 0; i < kNumTrackedPoints; ++i) {
        const auto p = static_cast<TrackedPoint>(i);
        std::printf("%-6s %-22d |", feature_point_of(p).str().c_str(), i);
        for (int r = 0; r < (report ? 2 : 1); ++r) {
            auto& a = err_px[r][static_cast<std::size_t>(i)];
            auto& b = err_iod[r][static_cast<std::size_t>(i)];
            std::printf(" %8.2f %8.2f %8.2f %8.2f |", q(a, 0.5f), q(a, 0.9f), q(b, 0.5f),
                        q(b, 0.9f));
        }
        std::printf("\n");
    }
    if (dump)
        std::fclose(dump);
    return 0;
}
