// SPDX-License-Identifier: MIT
// BM_TrackFrame: the tracking stage alone (FaceTracker::track) on real franck frames, resized.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "tracker/face_tracker.hpp"

namespace {

// The first 200 franck frames, gray, at the size asked for (decoded once per size).
const std::vector<cv::Mat>& frames_at(cv::Size size) {
    static std::vector<std::pair<cv::Size, std::vector<cv::Mat>>> cache;
    for (const auto& [s, f] : cache) {
        if (s == size) {
            return f;
        }
    }
    std::vector<cv::Mat> out;
    cv::VideoCapture cap(std::string(FAP_SHARED_DATA) + "/video/franck.webm");
    cv::Mat bgr;
    for (int i = 0; i < 200 && cap.read(bgr); ++i) {
        cv::Mat g;
        cv::Mat r;
        cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
        cv::resize(g, r, size, 0, 0, cv::INTER_AREA);
        out.push_back(r);
    }
    cache.emplace_back(size, std::move(out));
    return cache.back().second;
}

void BM_TrackFrame(benchmark::State& state) {
    cv::setNumThreads(1);
    const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
    const auto& frames = frames_at(size);
    if (frames.size() < 2) {
        state.SkipWithError("franck.webm not found under FAP_SHARED_DATA");
        return;
    }
    const auto boxes = tracker::auto_init(frames[0]);
    if (!boxes) {
        state.SkipWithError("auto_init found no face");
        return;
    }
    tracker::FaceTracker t(*boxes, frames[0]);
    // Ping-pong through the clip so consecutive frames stay consecutive in time.
    const int n = static_cast<int>(frames.size());
    int i = 0;
    int dir = 1;
    for (auto _ : state) {
        benchmark::DoNotOptimize(t.track(frames[static_cast<std::size_t>(i)]));
        if (i + dir < 0 || i + dir >= n) {
            dir = -dir;
        }
        i += dir;
    }
    state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK(BM_TrackFrame)->Args({320, 240})->Args({640, 480})->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
