// SPDX-License-Identifier: MIT
// The head-pose reference (see pose_reference_core.hpp).
#include "pose_reference_core.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "fap/error.hpp"

namespace fap::eval {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr std::size_t kPoints = 68;

// The mean 3-D face: the mean shape of OpenFace's 68-point point distribution model
// (T. Baltrusaitis, A. Zadeh, Y. C. Lim, L.-P. Morency, "OpenFace 2.0: Facial Behavior Analysis
// Toolkit", IEEE FG 2018; file lib/local/LandmarkDetector/model/pdms/In-the-wild_aligned_PDM_68.txt
// of github.com/TadasBaltrusaitis/OpenFace), as redistributed in assets/model.txt of
// github.com/yinguobing/head-pose-estimation (MIT; its README names that OpenFace file as the
// source). OpenFace's own licence allows academic and non-commercial research use only: these
// ten points serve this evaluation tool and are no part of fapcast's programs. The numbers are
// model.txt's (x image right, y down, z away from the camera: the nose tip is nearest), iBUG-68
// numbering; only the ten rigid points the fit uses are kept.
//
// FG-NET's scheme is not iBUG's: the counterparts follow the annotation's README (eye corners
// FG 27/29/34/32 = iBUG 36/39/42/45, nose tip 67 = 30) and, for the nose base, FG 40/42 (ala
// bases) = iBUG 31/35, the nostrils 46/47 = 32/34 and the subnasale 41 = 33.
const std::array<RigidPoint, 10> kRigid = {{
        {27, 36, {-46.047290, -37.471411, 7.037989}},   // subject's right eye, outer corner
        {29, 39, {-19.648268, -36.754742, -0.111088}},  // subject's right eye, inner corner
        {34, 42, {19.265868, -37.032306, -0.665746}},   // subject's left eye, inner corner
        {32, 45, {45.170805, -38.086515, 4.894163}},    // subject's left eye, outer corner
        {67, 30, {1.226783, -8.414541, -36.948060}},    // nose tip
        {40, 31, {-14.772472, 2.598255, -20.132003}},   // ala base, image left
        {46, 32, {-7.180239, 4.751589, -23.536684}},    // nostril, image left
        {41, 33, {0.555920, 6.562900, -25.944448}},     // subnasale
        {47, 34, {8.272499, 4.661005, -23.695741}},     // nostril, image right
        {42, 35, {15.214351, 2.643046, -20.858157}},    // ala base, image right
}};

struct Fit {
    cv::Mat rvec, tvec;
    double rms_px = 0;
};

// The rigid points a fit uses.
using PointSet = std::vector<RigidPoint>;

std::vector<cv::Point3d> model_points(const PointSet& set) {
    std::vector<cv::Point3d> m;
    for (const RigidPoint& p : set) {
        m.push_back(p.model);
    }
    return m;
}

std::vector<cv::Point2d> image_points(const PointSet& set, const Landmarks& l,
                                      Numbering numbering) {
    std::vector<cv::Point2d> p;
    for (const RigidPoint& r : set) {
        p.push_back(l[static_cast<std::size_t>(numbering == Numbering::ibug ? r.ibug : r.fgnet)]);
    }
    return p;
}

cv::Matx33d camera_matrix(const Camera& c) { return {c.f, 0, c.cx, 0, c.f, c.cy, 0, 0, 1}; }

double rms_error(const std::vector<cv::Point3d>& model, const std::vector<cv::Point2d>& image,
                 const Camera& camera, const cv::Mat& rvec, const cv::Mat& tvec) {
    std::vector<cv::Point2d> projected;
    cv::projectPoints(model, rvec, tvec, camera_matrix(camera), cv::noArray(), projected);
    double s = 0;
    for (std::size_t i = 0; i < image.size(); ++i) {
        const cv::Point2d d = projected[i] - image[i];
        s += d.dot(d);
    }
    return std::sqrt(s / static_cast<double>(image.size()));
}

// Iterative PnP (Levenberg-Marquardt) from `guess`, or from EPnP when there is none. The head
// must lie in front of the camera.
std::optional<Fit> fit(const PointSet& set, const Landmarks& frame, Numbering numbering,
                       const Camera& camera, const Fit* guess) {
    const auto model = model_points(set);
    const auto image = image_points(set, frame, numbering);
    for (const cv::Point2d& p : image) {
        if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
            return std::nullopt;
        }
    }
    Fit f;
    if (guess != nullptr) {
        f.rvec = guess->rvec.clone();
        f.tvec = guess->tvec.clone();
    } else if (!cv::solvePnP(model, image, camera_matrix(camera), cv::noArray(), f.rvec, f.tvec,
                             false, cv::SOLVEPNP_EPNP)) {
        return std::nullopt;
    }
    if (!cv::solvePnP(model, image, camera_matrix(camera), cv::noArray(), f.rvec, f.tvec, true,
                      cv::SOLVEPNP_ITERATIVE) ||
        !(f.tvec.at<double>(2) > 0)) {
        return std::nullopt;
    }
    f.rms_px = rms_error(model, image, camera, f.rvec, f.tvec);
    return f;
}

cv::Matx33d rotation_of(const Fit& f) {
    cv::Matx33d r;
    cv::Rodrigues(f.rvec, r);
    return r;
}

std::string where(const std::filesystem::path& path, int line) {
    return path.string() + ":" + std::to_string(line);
}

}  // namespace

std::vector<Landmarks> read_fgnet_68(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) {
        throw InputError("cannot read the annotation '" + path.string() +
                         "' (expected rows of 68 points: frame x0 y0 ... x67 y67)");
    }
    std::vector<Landmarks> frames;
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
        ++line_no;
        if (line.empty() || line[0] == '#') {
            continue;
        }
        std::istringstream is(line);
        long long frame = -1;
        Landmarks pts(kPoints);
        is >> frame;
        for (auto& p : pts) {
            is >> p.x >> p.y;
        }
        std::string rest;
        if (!is || (is >> rest)) {
            throw InputError(where(path, line_no) + ": expected a frame number and 68 x y pairs (" +
                             std::to_string(1 + 2 * kPoints) + " numbers)");
        }
        if (frame != static_cast<long long>(frames.size())) {
            throw InputError(where(path, line_no) + ": expected frame " +
                             std::to_string(frames.size()) + ", found frame " +
                             std::to_string(frame) + " (frames must run 0, 1, 2, ... in order)");
        }
        frames.push_back(std::move(pts));
    }
    if (frames.empty()) {
        throw InputError("the annotation '" + path.string() + "' has no frame");
    }
    return frames;
}

std::span<const RigidPoint> rigid_points() { return kRigid; }

Camera Camera::for_image(int width, int height) {
    FAP_REQUIRE(width > 0 && height > 0, "image " << width << "x" << height);
    return {static_cast<double>(width), 0.5 * (width - 1), 0.5 * (height - 1)};
}

cv::Matx33d face_rotation(const Angles& a) {
    const double y = a.yaw / kDeg, p = a.pitch / kDeg, r = a.roll / kDeg;
    const cv::Matx33d ry(std::cos(y), 0, std::sin(y), 0, 1, 0, -std::sin(y), 0, std::cos(y));
    const cv::Matx33d rx(1, 0, 0, 0, std::cos(p), -std::sin(p), 0, std::sin(p), std::cos(p));
    const cv::Matx33d rz(std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r), 0, 0, 0, 1);
    return ry * rx * rz;
}

Angles angles_of(const cv::Matx33d& m) {
    // Ry Rx Rz has row 1 = (cos p sin r, cos p cos r, -sin p) and column 2 = cos p (sin y, ., cos
    // y).
    Angles a;
    a.pitch = std::asin(std::clamp(-m(1, 2), -1.0, 1.0)) * kDeg;
    a.yaw = std::atan2(m(0, 2), m(2, 2)) * kDeg;
    a.roll = std::atan2(m(1, 0), m(1, 1)) * kDeg;
    return a;
}

// Camera axes (x right, y down, z away) to face axes (x right, y up, z towards the camera).
const cv::Matx33d kCameraToFace(1, 0, 0, 0, -1, 0, 0, 0, -1);

std::optional<Angles> camera_pose(const Landmarks& frame, const Camera& camera, Numbering numbering,
                                  double max_rms_px) {
    const PointSet set(kRigid.begin(), kRigid.end());
    const std::optional<Fit> f = fit(set, frame, numbering, camera, nullptr);
    if (!f || f->rms_px > max_rms_px) {
        return std::nullopt;
    }
    return angles_of(kCameraToFace * rotation_of(*f) * kCameraToFace);
}

std::vector<ReferencePose> reference_poses(const std::vector<Landmarks>& frames,
                                           const Camera& camera, const ReferenceOptions& options) {
    const std::size_t z = options.zero_frame;
    const auto excluded = [&](std::size_t k) {
        return std::find(options.exclude.begin(), options.exclude.end(), k) !=
               options.exclude.end();
    };
    if (z >= frames.size() || excluded(z)) {
        throw InputError("the zero frame " + std::to_string(z) + " is " +
                         (z >= frames.size() ? "beyond the " + std::to_string(frames.size()) +
                                                       " annotated frames"
                                             : "excluded"));
    }
    PointSet set;
    for (const RigidPoint& p : kRigid) {
        if (std::find(options.leave_out.begin(), options.leave_out.end(), p.fgnet) ==
            options.leave_out.end()) {
            set.push_back(p);
        }
    }
    for (const int i : options.leave_out) {
        if (std::none_of(kRigid.begin(), kRigid.end(),
                         [&](const RigidPoint& p) { return p.fgnet == i; })) {
            throw UsageError(
                    "--leave-out " + std::to_string(i) +
                    ": not one of the rigid points (FG-NET 27 29 32 34 40 41 42 46 47 67)");
        }
    }
    if (set.size() < 6) {
        throw UsageError("--leave-out leaves " + std::to_string(set.size()) +
                         " rigid points, the fit needs 6");
    }
    const std::optional<Fit> zero = fit(set, frames[z], options.numbering, camera, nullptr);
    if (!zero || zero->rms_px > options.max_rms_px) {
        throw InputError("the zero frame " + std::to_string(z) +
                         " does not fit the mean face (reprojection error " +
                         (zero ? std::to_string(zero->rms_px) + " px" : "none") + ")");
    }
    const cv::Matx33d& s = kCameraToFace;
    const cv::Matx33d r0t = rotation_of(*zero).t();
    std::vector<ReferencePose> out(frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) {
        if (excluded(k)) {
            continue;
        }
        std::optional<Fit> f = fit(set, frames[k], options.numbering, camera, &*zero);
        if (!f || f->rms_px > options.max_rms_px) {
            std::optional<Fit> again = fit(set, frames[k], options.numbering, camera, nullptr);
            if (again && (!f || again->rms_px < f->rms_px)) {
                f = again;
            }
        }
        if (!f) {
            continue;
        }
        ReferencePose& p = out[k];
        p.rms_px = f->rms_px;
        p.valid = f->rms_px <= options.max_rms_px;
        // The head's rotation since the zero frame, in camera axes: X_k = R_k R_0^T X_0 + t.
        p.angles = angles_of(s * (rotation_of(*f) * r0t) * s);
        if (k == z) {
            p.angles = {};
        }
    }
    return out;
}

FrameRange parse_frame_range(const std::string& text) {
    const auto bad = [&] {
        return UsageError("--frames '" + text + "': expected FIRST-LAST, e.g. 2500-4997");
    };
    const auto dash = text.find('-');
    if (dash == std::string::npos || dash == 0 || dash + 1 >= text.size()) {
        throw bad();
    }
    const auto number = [&](const std::string& s) {
        if (s.find_first_not_of("0123456789") != std::string::npos || s.size() > 9) {
            throw bad();
        }
        return static_cast<std::size_t>(std::stoul(s));
    };
    FrameRange r{number(text.substr(0, dash)), number(text.substr(dash + 1))};
    if (r.first > r.last) {
        throw bad();
    }
    return r;
}

AxisFigures compare_axis(std::span<const double> reference, std::span<const double> candidate,
                         FrameRange range) {
    AxisFigures f;
    const std::size_t end = std::min({reference.size(), candidate.size(), range.last + 1});
    double sa = 0, sb = 0, se = 0, sd = 0;
    std::vector<std::size_t> ks;
    for (std::size_t k = range.first; k < end; ++k) {
        if (std::isfinite(reference[k]) && std::isfinite(candidate[k])) {
            ks.push_back(k);
            sa += reference[k];
            sb += candidate[k];
            se += std::abs(candidate[k] - reference[k]);
            sd += candidate[k] - reference[k];
        }
    }
    f.n = ks.size();
    if (f.n == 0) {
        return f;
    }
    const double n = static_cast<double>(f.n);
    f.mean_abs = se / n;
    f.bias = sd / n;
    double cov = 0, va = 0, vb = 0;
    for (const std::size_t k : ks) {
        const double a = reference[k] - sa / n, b = candidate[k] - sb / n;
        cov += a * b;
        va += a * a;
        vb += b * b;
    }
    if (va > 0 && vb > 0) {
        f.r = cov / std::sqrt(va * vb);
    }
    // Held: consecutive frames whose candidate value is exactly the frame before's.
    std::size_t run = 0, from = range.first;
    for (std::size_t k = range.first; k < std::min(candidate.size(), range.last + 1); ++k) {
        if (!std::isfinite(candidate[k])) {
            run = 0;
            continue;
        }
        if (run > 0 && candidate[k] == candidate[k - 1]) {
            ++run;
        } else {
            run = 1;
            from = k;
        }
        if (run > f.longest_hold) {
            f.longest_hold = run;
            f.longest_hold_from = from;
        }
    }
    return f;
}

double frame_noise(std::span<const double> series, FrameRange range) {
    std::vector<double> e;
    const std::size_t end = std::min(series.size(), range.last + 1);
    for (std::size_t k = range.first + 1; k + 1 < end; ++k) {
        const double a = series[k - 1], b = series[k], c = series[k + 1];
        if (std::isfinite(a) && std::isfinite(b) && std::isfinite(c)) {
            e.push_back(std::abs(b - 0.5 * (a + c)));
        }
    }
    if (e.empty()) {
        return NAN;
    }
    const auto mid = e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2);
    std::nth_element(e.begin(), mid, e.end());
    return 1.4826 * *mid / std::sqrt(1.5);
}

}  // namespace fap::eval
