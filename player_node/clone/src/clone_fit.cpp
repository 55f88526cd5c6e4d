// SPDX-License-Identifier: MIT
// Clone mode's geometry: the photo's frame, its silhouette, and the head fitted to both.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>

#include "clone_internal.hpp"
#include "fap/error.hpp"
#include "thin_plate_spline.hpp"

namespace player {

std::array<double, 2> PhotoFrame::to_model(double px, double py) const {
    return {a * px + b * py + tx, b * px - a * py + ty};
}

std::array<double, 2> PhotoFrame::to_photo(double mx, double my) const {
    // [a b; b -a] is its own inverse up to 1 / (a^2 + b^2).
    const double dx = mx - tx, dy = my - ty, s2 = a * a + b * b;
    return {(a * dx + b * dy) / s2, (b * dx - a * dy) / s2};
}

double PhotoFrame::scale() const { return std::hypot(a, b); }

namespace clone_detail {
namespace {

/// Least-squares similarity (with the y flip) taking photo pixels onto model points.
PhotoFrame fit_frame(const std::vector<Eigen::Vector2d>& photo,
                     const std::vector<Eigen::Vector2d>& model) {
    Eigen::MatrixXd m(2 * static_cast<Eigen::Index>(photo.size()), 4);
    Eigen::VectorXd rhs(m.rows());
    for (std::size_t i = 0; i < photo.size(); ++i) {
        const auto r = 2 * static_cast<Eigen::Index>(i);
        m.row(r) << photo[i].x(), photo[i].y(), 1, 0;
        m.row(r + 1) << -photo[i].y(), photo[i].x(), 0, 1;
        rhs(r) = model[i].x();
        rhs(r + 1) = model[i].y();
    }
    const Eigen::Vector4d s = m.colPivHouseholderQr().solve(rhs);
    return PhotoFrame{s(0), s(1), s(2), s(3)};
}

bool on_outline(Part p) { return p == Part::Skin || p == Part::Hair; }

/// Moves one eyeball rigidly by `shift(centre)`, the centre being its vertices' mean: it stays a
/// sphere that rotates.
template <typename Shift>
void move_eyeball(std::vector<float>& pos, const std::vector<Part>& parts, bool left,
                  const Shift& shift) {
    Eigen::Vector3d c(0, 0, 0);
    int count = 0;
    for (std::size_t v = 0; v < parts.size(); ++v) {
        if (is_eyeball(parts[v], left)) {
            c += Eigen::Vector3d(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]);
            ++count;
        }
    }
    if (count == 0) {
        return;
    }
    const Eigen::Vector3d d = shift(Eigen::Vector3d(c / count));
    for (std::size_t v = 0; v < parts.size(); ++v) {
        if (is_eyeball(parts[v], left)) {
            for (int k = 0; k < 3; ++k) {
                pos[3 * v + static_cast<std::size_t>(k)] += static_cast<float>(d(k));
            }
        }
    }
}

/// Pushes every vertex in front of an eyeball's centre (but the eyeball's own and the socket's
/// behind it) forward, along the view axis, to at least the clearance over the eyeball that the
/// generic head's nearest one has. The warp moves the lids in the photo's plane while the eyeball
/// moves whole, and lids pulled in over its front cut the iris off as it turned towards a corner
/// (franck's right eye turned inwards showed 65 % of its motion). From the front nothing moves.
void keep_eyeball_clearance(const FaceMesh& generic, FaceMesh& head) {
    const auto in_front = [](const FaceMesh& m, std::size_t v, const Sphere& eye, bool left) {
        const Part p = m.parts[v];
        return !is_eyeball(p, left) && p != Part::EyeSockets &&
               m.positions[3 * v + 2] > eye.centre.z;
    };
    const auto offset = [](const FaceMesh& m, std::size_t v, const Sphere& eye) {
        return Eigen::Vector3d(m.positions[3 * v] - eye.centre.x,
                               m.positions[3 * v + 1] - eye.centre.y,
                               m.positions[3 * v + 2] - eye.centre.z);
    };
    for (const bool left : {true, false}) {
        const auto g = eyeball_sphere(generic, left), e = eyeball_sphere(head, left);
        if (!g || !e) {
            continue;
        }
        double clearance = std::numeric_limits<double>::infinity();
        for (std::size_t v = 0; v < generic.vertex_count(); ++v) {
            if (in_front(generic, v, *g, left)) {
                clearance = std::min(clearance, offset(generic, v, *g).norm() / g->radius);
            }
        }
        const double r = clearance * e->radius;
        for (std::size_t v = 0; v < head.vertex_count(); ++v) {
            const Eigen::Vector3d d = offset(head, v, *e);
            const double across = d.head<2>().squaredNorm();
            if (in_front(head, v, *e, left) && across < r * r) {
                const double z = e->centre.z + std::sqrt(r * r - across);
                head.positions[3 * v + 2] =
                        static_cast<float>(std::max(double(head.positions[3 * v + 2]), z));
            }
        }
    }
}

/// Where the fit takes feature point `id` of the photo (`at`, photo pixels): there, but an eye
/// corner (3.7, 3.8, 3.11, 3.12) nearer its pupil, in eye separations, than the generic head's is
/// moved out along its direction to the generic's distance. A tracker's corner can lie inside the
/// canthus on a soft photo (franck's right outer corner at 0.14 eye separations, cap12's left
/// at 0.17; the generic's 0.19-0.21, the eyes' own about 0.25), and an opening narrower than
/// the eye cuts off an iris turned towards it, while one a little too wide only shows the eye
/// white's tone over the photo's canthus.
fap::Vec3 fitted_photo_point(const FaceMesh& generic, const TexturePoints& points,
                             fap::FeaturePointId id, fap::Vec3 at) {
    const std::string s = id.str();
    const bool left = s == "3.7" || s == "3.11";
    const auto pl = points.points.get(fap::fp("3.5")), pr = points.points.get(fap::fp("3.6"));
    if ((!left && s != "3.8" && s != "3.12") || !pl || !pr ||
        generic.vertex_of(fap::fp("3.5")) < 0 || generic.vertex_of(fap::fp("3.6")) < 0) {
        return at;
    }
    const auto model = [&](fap::FeaturePointId fp) {
        const auto v = static_cast<std::size_t>(generic.vertex_of(fp));
        return Eigen::Vector2d(generic.positions[3 * v], generic.positions[3 * v + 1]);
    };
    const Eigen::Vector2d mp = model(fap::fp(left ? "3.5" : "3.6"));
    const double model_share =
            (model(id) - mp).norm() / (model(fap::fp("3.5")) - model(fap::fp("3.6"))).norm();
    const fap::Vec3& pupil = left ? *pl : *pr;
    const Eigen::Vector2d d(at.x - pupil.x, at.y - pupil.y);
    const double share = d.norm() / std::hypot(pl->x - pr->x, pl->y - pr->y);
    if (!(share > 0) || share >= model_share) {
        return at;
    }
    const Eigen::Vector2d out = d * (model_share / share);
    return {pupil.x + out.x(), pupil.y + out.y(), at.z};
}

/// The photo's field of view on the plane of the fitted head's pupils, cut to head and
/// shoulders as in a video call when the photo shows more (a portrait down to the waist).
FrontWindow photo_view(const FaceMesh& head, const PhotoFrame& frame, cv::Size photo) {
    FrontWindow view{1e30f, 1e30f, -1e30f, -1e30f, 0.f};
    for (const auto& [px, py] :
         {std::pair{0, 0}, {photo.width, 0}, {0, photo.height}, {photo.width, photo.height}}) {
        const auto m = frame.to_model(px, py);
        view.x0 = std::min(view.x0, static_cast<float>(m[0]));
        view.x1 = std::max(view.x1, static_cast<float>(m[0]));
        view.y0 = std::min(view.y0, static_cast<float>(m[1]));
        view.y1 = std::max(view.y1, static_cast<float>(m[1]));
    }
    const auto fp_at = [&](const char* id, int k) {
        return head.positions[3 * static_cast<std::size_t>(head.vertex_of(fap::fp(id))) +
                              static_cast<std::size_t>(k)];
    };
    const float iod =
            std::hypot(fp_at("3.5", 0) - fp_at("3.6", 0), fp_at("3.5", 1) - fp_at("3.6", 1));
    const float cx = 0.5f * (fp_at("3.5", 0) + fp_at("3.6", 0));
    const float eyes_y = 0.5f * (fp_at("3.5", 1) + fp_at("3.6", 1));
    view.x0 = std::max(view.x0, cx - 2.7f * iod);
    view.x1 = std::min(view.x1, cx + 2.7f * iod);
    view.y1 = std::min(view.y1, eyes_y + 2.6f * iod);
    view.y0 = std::max(view.y0, fp_at("2.1", 1) - 2.0f * iod);
    view.z = 0.5f * (fp_at("3.5", 2) + fp_at("3.6", 2));
    return view;
}

/// Whether the photo shows the person at a front-plane point; nullopt off the photo.
std::optional<bool> person_at(const PhotoSilhouette& person, const PhotoFrame& frame, double mx,
                              double my) {
    const auto px = frame.to_photo(mx, my);
    const int c = static_cast<int>(std::lround(px[0])), r = static_cast<int>(std::lround(px[1]));
    if (c < 0 || r < 0 || c >= person.mask.cols || r >= person.mask.rows) {
        return std::nullopt;
    }
    return person.mask.at<std::uint8_t>(r, c) != 0;
}

/// How far (metres, along the model-space ray from `centre` at `dir`) the person reaches in the
/// photo: the last pixel of the run of person pixels that starts at the face.
std::optional<double> person_reach(const PhotoSilhouette& person, const PhotoFrame& frame,
                                   const Eigen::Vector2d& centre, const Eigen::Vector2d& dir,
                                   double max_m) {
    const double step = 0.5 * frame.scale();
    double reach = -1;
    for (double r = 0; r <= max_m; r += step) {
        const Eigen::Vector2d p = centre + r * dir;
        const auto in = person_at(person, frame, p.x(), p.y());
        if (!in) {
            return std::nullopt;  // the person runs off the photo: its edge is unknown
        }
        if (!*in) {
            break;
        }
        reach = r;
    }
    if (reach < 0 || reach >= max_m) {
        return std::nullopt;
    }
    return reach;
}

/// Silhouette pairs: the head's outermost skin/hair vertex per angular bin (front projection),
/// and where along its ray the photo's person ends. The bins cover the skull, hair and ears down
/// to ear level only: lower, the jaw meets the neck, collar and shoulders in the photo, and a
/// silhouette that cuts in there (a dark collar) would dent the jaw, which the feature points
/// (chin, mouth) place better.
void add_outline_pairs(const FaceMesh& head, const PhotoSilhouette& person, const PhotoFrame& frame,
                       const Eigen::Vector2d& centre, std::vector<Eigen::Vector2d>& from,
                       std::vector<Eigen::Vector2d>& to) {
    constexpr int kBins = 36;
    constexpr double kPi = std::numbers::pi;
    constexpr double kFirst = -15.0 * kPi / 180, kLast = 195.0 * kPi / 180;
    std::vector<double> best_r(kBins, 0);
    std::vector<Eigen::Vector2d> best_p(kBins);
    for (std::size_t v = 0; v < head.vertex_count(); ++v) {
        if (!on_outline(head.parts[v])) {
            continue;
        }
        const Eigen::Vector2d d =
                Eigen::Vector2d(head.positions[3 * v], head.positions[3 * v + 1]) - centre;
        double ang = std::atan2(d.y(), d.x());
        if (ang < kFirst) {
            ang += 2 * kPi;
        }
        if (ang > kLast) {
            continue;
        }
        const int bin =
                std::min(kBins - 1, static_cast<int>((ang - kFirst) / (kLast - kFirst) * kBins));
        const auto ub = static_cast<std::size_t>(bin);
        if (d.norm() > best_r[ub]) {
            best_r[ub] = d.norm();
            best_p[ub] = d;
        }
    }
    std::vector<double> ratio(kBins, 0);  // photo reach / head reach, 0 = unknown
    for (std::size_t k = 0; k < kBins; ++k) {
        if (best_r[k] <= 0) {
            continue;
        }
        const auto reach =
                person_reach(person, frame, centre, best_p[k] / best_r[k], 1.5 * best_r[k]);
        if (reach && *reach > 0.7 * best_r[k]) {
            ratio[k] = *reach / best_r[k];
        }
    }
    for (std::size_t k = 0; k < kBins; ++k) {
        if (ratio[k] <= 0) {
            continue;
        }
        // A median of three bins: one stray pixel run does not dent the head.
        std::vector<double> near{ratio[k]};
        for (std::size_t j : {k - 1, k + 1}) {
            if (j < kBins && ratio[j] > 0) {
                near.push_back(ratio[j]);
            }
        }
        std::sort(near.begin(), near.end());
        const double r = std::clamp(near[near.size() / 2], 0.8, 1.3);
        from.push_back(centre + best_p[k]);
        to.push_back(centre + best_p[k] * r);
    }
}

/// Where the person's silhouette starts going down a vertical line of the front plane (model
/// x, from model y `from_y` down), in model y; nullopt when it does not within the photo.
std::optional<double> person_top(const PhotoSilhouette& person, const PhotoFrame& frame, double x,
                                 double from_y) {
    const double step = 0.5 * frame.scale();
    for (double y = from_y;; y -= step) {
        const auto in = person_at(person, frame, x, y);
        if (!in) {
            return std::nullopt;
        }
        if (*in) {
            return y;
        }
    }
}

/// The person's half width (model units) on the row at model y, measured from model x `cx`.
std::optional<double> person_half_width(const PhotoSilhouette& person, const PhotoFrame& frame,
                                        double cx, double y) {
    double reach[2] = {0, 0};
    for (int side = 0; side < 2; ++side) {
        const double dir = side == 0 ? 1.0 : -1.0;
        for (double d = 0;; d += 0.5 * frame.scale()) {
            const auto in = person_at(person, frame, cx + dir * d, y);
            if (!in) {
                return std::nullopt;  // cut by the photo's edge
            }
            if (!*in) {
                reach[side] = d;
                break;
            }
        }
    }
    return 0.5 * (reach[0] + reach[1]);
}

/// The shoulders (Clothes) raised or lowered and widened to the photo's: their top at 1.4 eye
/// distances either side of the chin, and their width an eye distance lower. The top of the
/// tube stays inside the neck; the change grows down to the shoulder line.
void fit_shoulders(FaceMesh& head, const PhotoSilhouette& person, const PhotoFrame& frame) {
    const std::int32_t chin_v = head.vertex_of(fap::fp("2.1"));
    const std::int32_t l = head.vertex_of(fap::fp("3.5")), r = head.vertex_of(fap::fp("3.6"));
    if (chin_v < 0 || l < 0 || r < 0) {
        return;
    }
    auto& pos = head.positions;
    const auto at = [&](std::int32_t v, int k) {
        return static_cast<double>(
                pos[3 * static_cast<std::size_t>(v) + static_cast<std::size_t>(k)]);
    };
    const double cx = at(chin_v, 0), chin_y = at(chin_v, 1);
    const double iod = std::hypot(at(l, 0) - at(r, 0), at(l, 1) - at(r, 1));
    double top = -1e30, bottom = 1e30;
    for (std::size_t v = 0; v < head.vertex_count(); ++v) {
        if (head.parts[v] == Part::Clothes) {
            top = std::max(top, static_cast<double>(pos[3 * v + 1]));
            bottom = std::min(bottom, static_cast<double>(pos[3 * v + 1]));
        }
    }
    if (top < bottom) {
        return;
    }
    // The mesh's shoulder line at an offset from the chin: its highest clothes vertex there.
    const auto mesh_top_at = [&](double x) -> std::optional<double> {
        double m = -1e30;
        for (std::size_t v = 0; v < head.vertex_count(); ++v) {
            if (head.parts[v] == Part::Clothes && std::abs(pos[3 * v] - x) < 0.15 * iod) {
                m = std::max(m, static_cast<double>(pos[3 * v + 1]));
            }
        }
        return m > -1e29 ? std::optional<double>(m) : std::nullopt;
    };
    double mesh_top = 0, photo_top = 0;
    int sides = 0;
    for (const double dx : {1.4 * iod, -1.4 * iod}) {
        const auto m = mesh_top_at(cx + dx);
        const auto p = person_top(person, frame, cx + dx, chin_y);
        if (p && m) {
            mesh_top += *m;
            photo_top += *p;
            ++sides;
        }
    }
    if (sides == 0) {
        // The photo shows no shoulders: put them where a sitting person's are, half an eye
        // distance under the chin at that offset, so the neck is not a long one.
        for (const double dx : {1.4 * iod, -1.4 * iod}) {
            if (const auto m = mesh_top_at(cx + dx)) {
                mesh_top += *m;
                photo_top += chin_y - 0.5 * iod;
                ++sides;
            }
        }
        if (sides == 0) {
            return;
        }
    }
    mesh_top /= sides;
    photo_top /= sides;
    // A silhouette's top that close under the chin is the jaw or the ears, not the shoulders.
    photo_top = std::min(photo_top, chin_y - 0.45 * iod);
    const double shift = photo_top - mesh_top;
    double widen = 1;
    const double row = photo_top - iod;
    if (const auto half = person_half_width(person, frame, cx, row)) {
        double mesh_half = 0;
        for (std::size_t v = 0; v < head.vertex_count(); ++v) {
            if (head.parts[v] == Part::Clothes &&
                std::abs(pos[3 * v + 1] + shift - row) < 0.15 * iod) {
                mesh_half = std::max(mesh_half, std::abs(pos[3 * v] - cx));
            }
        }
        if (mesh_half > 0) {
            widen = std::clamp(*half / mesh_half, 0.7, 1.5);
        }
    }
    const double neck = top - 0.25 * (top - mesh_top);  // still inside the neck
    double axis_z = 0;  // the tube's axis, in depth: the middle of its top ring
    int ring = 0;
    for (std::size_t v = 0; v < head.vertex_count(); ++v) {
        if (head.parts[v] == Part::Clothes && pos[3 * v + 1] > top - 0.002) {
            axis_z += pos[3 * v + 2];
            ++ring;
        }
    }
    axis_z /= std::max(1, ring);
    for (std::size_t v = 0; v < head.vertex_count(); ++v) {
        if (head.parts[v] != Part::Clothes) {
            continue;
        }
        const double y = pos[3 * v + 1];
        const double t = std::clamp((neck - y) / std::max(1e-9, neck - mesh_top), 0.0, 1.0);
        const double s = t * t * (3 - 2 * t);
        // Raised, the whole tube goes up (raising only the rows under the neck folds them over
        // the top ones into a flat shelf, a hard horizontal seam under the neck), and the rows
        // that were inside the neck narrow by a fifth so that they stay inside it and the jaw
        // when these move.
        const double shrink = shift > 0 ? 1.0 - 0.2 * (1.0 - s) : 1.0;
        pos[3 * v] = static_cast<float>(cx + (pos[3 * v] - cx) * (1 + (widen - 1) * s) * shrink);
        pos[3 * v + 2] = static_cast<float>(axis_z + (pos[3 * v + 2] - axis_z) * shrink);
        pos[3 * v + 1] = static_cast<float>(y + shift * (shift > 0 ? 1.0 : s));
    }
}

}  // namespace

PhotoSilhouette segment_person(const cv::Mat& photo_bgr,
                               const std::vector<cv::Point2f>& face_points, double iod_px) {
    std::vector<cv::Point2f> hull;
    cv::convexHull(face_points, hull);
    cv::Point2f c(0, 0);
    for (const auto& p : hull) {
        c += p;
    }
    c *= 1.f / static_cast<float>(hull.size());
    const auto d = static_cast<float>(iod_px);
    float chin = c.y;
    for (const auto& p : hull) {
        chin = std::max(chin, p.y);
    }
    // A crop around the head and shoulders, at most 192 px across, for speed.
    const cv::Rect2f head(c.x - 3.0f * d, c.y - 3.0f * d, 6.0f * d, chin - c.y + 6.0f * d);
    const cv::Rect crop = cv::Rect(head) & cv::Rect(0, 0, photo_bgr.cols, photo_bgr.rows);
    PhotoSilhouette out;
    out.mask = cv::Mat::zeros(photo_bgr.size(), CV_8U);
    const double shrink = std::min(1.0, 192.0 / std::max(crop.width, crop.height));
    cv::Mat small;
    cv::resize(photo_bgr(crop), small, cv::Size(), shrink, shrink, cv::INTER_AREA);
    const auto to_small = [&](cv::Point2f p) {
        return cv::Point(
                static_cast<int>(std::lround((p.x - static_cast<float>(crop.x)) * shrink)),
                static_cast<int>(std::lround((p.y - static_cast<float>(crop.y)) * shrink)));
    };
    cv::Mat seed(small.size(), CV_8U, cv::Scalar(cv::GC_PR_BGD));
    const auto ds = static_cast<float>(d * shrink);
    cv::ellipse(seed, to_small(c - cv::Point2f(0, 0.45f * d)),
                cv::Size(cvRound(1.3f * ds), cvRound(1.9f * ds)), 0, 0, 360,
                cv::Scalar(cv::GC_PR_FGD), cv::FILLED);
    std::vector<cv::Point> core;
    for (const auto& p : hull) {
        core.push_back(to_small(c + 0.85f * (p - c)));
    }
    // Shoulders probably widen under the chin.
    const std::vector<cv::Point> shoulders{to_small({c.x - 0.5f * d, chin + 0.3f * d}),
                                           to_small({c.x + 0.5f * d, chin + 0.3f * d}),
                                           to_small({c.x + 2.3f * d, chin + 1.5f * d}),
                                           to_small({c.x + 2.3f * d, chin + 6.0f * d}),
                                           to_small({c.x - 2.3f * d, chin + 6.0f * d}),
                                           to_small({c.x - 2.3f * d, chin + 1.5f * d})};
    cv::fillConvexPoly(seed, shoulders, cv::Scalar(cv::GC_PR_FGD));
    cv::fillConvexPoly(seed, core, cv::Scalar(cv::GC_FGD));
    // Straight under the chin is the person (neck, collar, chest), so its colours are learnt too.
    const cv::Rect chest(to_small({c.x - 0.8f * d, chin + 0.45f * d}),
                         to_small({c.x + 0.8f * d, chin + 6.0f * d}));
    seed(chest & cv::Rect(0, 0, seed.cols, seed.rows)).setTo(cv::GC_FGD);
    // The crop's sides inside the photo are background; a side on the photo's edge may be the
    // person (shoulders, hair cut by the frame).
    const int w = seed.cols, h = seed.rows;
    if (crop.x > 0)
        seed.colRange(0, 2).setTo(cv::GC_BGD);
    if (crop.x + crop.width < photo_bgr.cols)
        seed.colRange(w - 2, w).setTo(cv::GC_BGD);
    if (crop.y > 0)
        seed.rowRange(0, 2).setTo(cv::GC_BGD);
    cv::Mat bgd, fgd;
    cv::grabCut(small, seed, cv::Rect(), bgd, fgd, 4, cv::GC_INIT_WITH_MASK);
    cv::Mat person = (seed == cv::GC_FGD) | (seed == cv::GC_PR_FGD);
    // The component that holds the face, its holes (eyes, mouth, glasses) filled.
    cv::morphologyEx(person, person, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
    cv::Mat labels;
    cv::connectedComponents(person, labels, 4, CV_32S);
    const cv::Point cs = to_small(c);
    const int face_label = labels.at<int>(std::clamp(cs.y, 0, h - 1), std::clamp(cs.x, 0, w - 1));
    person = face_label > 0 ? (labels == face_label) : person;
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(person.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    person.setTo(0);
    cv::drawContours(person, contours, -1, cv::Scalar(255), cv::FILLED);
    cv::Mat full;
    cv::resize(person, full, crop.size(), 0, 0, cv::INTER_LINEAR);
    cv::threshold(full, full, 127, 255, cv::THRESH_BINARY);
    full.copyTo(out.mask(crop));
    cv::distanceTransform(out.mask, out.inside_px, cv::DIST_L2, 3, CV_32F);
    return out;
}

}  // namespace clone_detail

Clone make_clone(const FaceMesh& generic, const cv::Mat& photo_bgr, const TexturePoints& points) {
    using namespace clone_detail;
    if (photo_bgr.empty() || photo_bgr.type() != CV_8UC3) {
        throw fap::InputError("clone: the photo must be a 3-channel 8-bit image");
    }
    if (photo_bgr.cols != points.width || photo_bgr.rows != points.height) {
        throw fap::InputError("clone: the photo is " + std::to_string(photo_bgr.cols) + "x" +
                              std::to_string(photo_bgr.rows) + " but the texture points say " +
                              std::to_string(points.width) + "x" + std::to_string(points.height));
    }
    const std::size_t n = generic.vertex_count();
    FAP_REQUIRE(generic.parts.size() == n && generic.normals.size() == 3 * n,
                "mesh needs one part and one normal per vertex");

    std::vector<Eigen::Vector2d> model_fp, photo_fp;
    std::vector<cv::Point2f> photo_pts;
    bool pupils = true, corners = true;
    for (const auto& info : fap::feature_points()) {
        const std::int32_t vert = generic.vertex_of(info.id);
        const auto photo = points.points.get(info.id);
        const bool have = vert >= 0 && static_cast<std::size_t>(vert) < n && photo.has_value();
        const std::string s = info.id.str();
        pupils = pupils && (have || (s != "3.5" && s != "3.6"));
        corners = corners && (have || (s != "8.3" && s != "8.4"));
        if (!have) {
            continue;
        }
        const auto v = static_cast<std::size_t>(vert);
        model_fp.emplace_back(generic.positions[3 * v], generic.positions[3 * v + 1]);
        const fap::Vec3 at = fitted_photo_point(generic, points, info.id, *photo);
        photo_fp.emplace_back(at.x, at.y);
        photo_pts.emplace_back(static_cast<float>(at.x), static_cast<float>(at.y));
    }
    if (model_fp.size() < 6 || !pupils || !corners) {
        throw fap::InputError(
                "clone: need at least 6 feature points on both the mesh and the photo, "
                "including 3.5, 3.6, 8.3 and 8.4; matched " +
                std::to_string(model_fp.size()));
    }
    Clone out;
    out.frame = fit_frame(photo_fp, model_fp);
    const auto l = *points.points.get(fap::FeaturePointId{3, 5});
    const auto r = *points.points.get(fap::FeaturePointId{3, 6});
    const double iod_px = std::hypot(l.x - r.x, l.y - r.y);
    if (!(iod_px > 4)) {
        throw fap::InputError("clone: the photo's pupils (3.5, 3.6) are " + std::to_string(iod_px) +
                              " px apart; expected a face at least 4 px between the eyes");
    }
    const PhotoSilhouette person = segment_person(photo_bgr, photo_pts, iod_px);

    // Pairs in the front plane: every feature point onto the photo's, and the silhouette.
    std::vector<Eigen::Vector2d> from = model_fp, to;
    for (const auto& p : photo_fp) {
        const auto m = out.frame.to_model(p.x(), p.y());
        to.emplace_back(m[0], m[1]);
    }
    Eigen::Vector2d centre(0, 0);
    for (const auto& p : from) {
        centre += p;
    }
    centre /= static_cast<double>(from.size());
    add_outline_pairs(generic, person, out.frame, centre, from, to);

    // Scaled to about unit size so that the spline's system is well conditioned.
    float min_x = 1e30f, max_x = -1e30f;
    for (std::size_t v = 0; v < n; ++v) {
        min_x = std::min(min_x, generic.positions[3 * v]);
        max_x = std::max(max_x, generic.positions[3 * v]);
    }
    const double unit = max_x > min_x ? 1.0 / (max_x - min_x) : 1.0;
    std::vector<Eigen::Vector2d> from_u, to_u;
    for (std::size_t i = 0; i < from.size(); ++i) {
        from_u.push_back(from[i] * unit);
        to_u.push_back(to[i] * unit);
    }
    const ThinPlateSpline warp(from_u, to_u, 1e-5);
    const auto warped = [&](double x, double y) -> Eigen::Vector2d {
        const Eigen::Vector2d in(x * unit, y * unit);
        return warp(in) / unit;
    };

    out.head = generic;
    auto& pos = out.head.positions;
    for (const bool left : {true, false}) {
        move_eyeball(pos, generic.parts, left, [&](const Eigen::Vector3d& c) {
            const Eigen::Vector2d w = warped(c.x(), c.y());
            return Eigen::Vector3d(w.x() - c.x(), w.y() - c.y(), 0);
        });
    }
    for (std::size_t v = 0; v < n; ++v) {
        if (is_eyeball(generic.parts[v], true) || is_eyeball(generic.parts[v], false) ||
            generic.parts[v] == Part::Clothes) {
            continue;
        }
        const Eigen::Vector2d p = warped(pos[3 * v], pos[3 * v + 1]);
        pos[3 * v] = static_cast<float>(p.x());
        pos[3 * v + 1] = static_cast<float>(p.y());
    }
    // Depth in proportion to the face's width (eye separation), as the tracker's 3-D face model
    // assumes: a wider-set pair of eyes is a larger head, not a flatter one.
    const auto pupil = [&](const char* id, const std::vector<float>& p) {
        const auto v = 3 * static_cast<std::size_t>(generic.vertex_of(fap::fp(id)));
        return Eigen::Vector3d(p[v], p[v + 1], p[v + 2]);
    };
    const double depth_scale =
            (pupil("3.5", pos) - pupil("3.6", pos)).head<2>().norm() /
            (pupil("3.5", generic.positions) - pupil("3.6", generic.positions)).head<2>().norm();
    const double z_ref = 0.5 * (pupil("3.5", pos).z() + pupil("3.6", pos).z());
    const auto deeper = [&](double z) { return z_ref + (z - z_ref) * depth_scale; };
    for (const bool left : {true, false}) {  // eyeballs move, they do not flatten
        move_eyeball(pos, generic.parts, left, [&](const Eigen::Vector3d& c) {
            return Eigen::Vector3d(0, 0, deeper(c.z()) - c.z());
        });
    }
    for (std::size_t v = 0; v < n; ++v) {
        if (!is_eyeball(generic.parts[v], true) && !is_eyeball(generic.parts[v], false)) {
            pos[3 * v + 2] = static_cast<float>(deeper(pos[3 * v + 2]));
        }
    }
    keep_eyeball_clearance(generic, out.head);
    // The shoulders follow the neck's base, then the photo's own shoulders.
    const Eigen::Vector2d neck_base(0, -0.15);
    const Eigen::Vector2d neck_shift = warped(neck_base.x(), neck_base.y()) - neck_base;
    for (std::size_t v = 0; v < n; ++v) {
        if (generic.parts[v] == Part::Clothes) {
            pos[3 * v] += static_cast<float>(neck_shift.x());
            pos[3 * v + 1] += static_cast<float>(neck_shift.y());
        }
    }
    fit_shoulders(out.head, person, out.frame);
    compute_normals(out.head.positions, out.head.indices, out.head.normals);
    out.texture = project_photo(out.head, photo_bgr, out.frame, person, iod_px);
    out.texture.matched_points = static_cast<int>(model_fp.size());
    out.texture.view = photo_view(out.head, out.frame, photo_bgr.size());
    return out;
}

}  // namespace player
