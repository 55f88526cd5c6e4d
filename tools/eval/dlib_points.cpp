// SPDX-License-Identifier: MIT
// dlib_points: dlib's 68 landmarks (iBUG numbering) on every frame of a video or image folder,
// written as `frame x0 y0 ... x67 y67` rows, the annotation format pose_reference reads
// (`--numbering ibug`): a second, independent opinion beside the FG-NET annotation. For
// measuring only; built with dlib.
// Usage: dlib_points INPUT OUT.txt [--max-frames N]
#include <CLI/CLI.hpp>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>

#include "dlib_landmarks.hpp"
#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/program/run_main.hpp"
#include "frame_source.hpp"

namespace {

int dlib_points(int argc, char** argv) {
    CLI::App app{
            "dlib_points: dlib's 68 landmarks (iBUG numbering) on every frame, one row a frame "
            "(frame x0 y0 ... x67 y67), for pose_reference --numbering ibug"};
    std::string input, out_path;
    long long max_frames = 0;
    app.add_option("input", input, "A video or a folder of images")->required();
    app.add_option("out", out_path, "The points file to write")->required();
    app.add_option("--max-frames", max_frames, "Stop after this many frames (0: all)")
            ->check(CLI::Range(0LL, 100000000LL))
            ->capture_default_str();
    fap::program::parse_command_line(app, argc, argv);
    fap::eval::FrameSource source(input);
    std::string text = "# dlib 68-point landmarks (iBUG-300W numbering) of '" + input +
                       "', one row a frame: frame x0 y0 ... x67 y67 (pixel centres)\n";
    cv::Mat frame, gray;
    long long k = 0;
    char cell[40];
    for (; (max_frames == 0 || k < max_frames) && !(frame = source.read()).empty(); ++k) {
        cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
        const auto points = fap::eval::find_landmarks(gray);
        if (!points) {
            // pose_reference needs every frame: a gap is no reference.
            throw fap::InputError("dlib finds no face in frame " + std::to_string(k) + " of '" +
                                  input + "' (nothing written)");
        }
        text += std::to_string(k);
        for (const cv::Point2d& p : *points) {
            std::snprintf(cell, sizeof cell, " %.2f %.2f", p.x, p.y);
            text += cell;
        }
        text += '\n';
    }
    if (k == 0) {
        throw fap::InputError("'" + input + "' has no frame");
    }
    fap::write_file_atomically(out_path, text);
    std::printf("dlib_points: %lld frames -> %s\n", k, out_path.c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return fap::program::run_main("dlib_points", argc, argv, dlib_points);
}
