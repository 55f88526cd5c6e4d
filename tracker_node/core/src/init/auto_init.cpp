// SPDX-License-Identifier: MIT
// auto_init: Haar face cascade (Debian opencv-data), the pupil pair in it, proportions -> init
// boxes.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <utility>
#include <vector>

#include "fap/error.hpp"
#include "intensity_normalizer.hpp"
#include "mirror_axis.hpp"
#include "tracker/init_boxes.hpp"
#include "tracker/stages.hpp"

namespace tracker {
namespace {

std::filesystem::path cascade_root(const std::filesystem::path& dir) {
    if (!dir.empty()) {
        return dir;
    }
    if (const char* env = std::getenv("FAP_HAAR_DIR"); env != nullptr && *env != '\0') {
        return env;
    }
    return "/usr/share/opencv4/haarcascades";
}

cv::CascadeClassifier load_cascade(const std::filesystem::path& file) {
    cv::CascadeClassifier c;
    if (!std::filesystem::exists(file) || !c.load(file.string())) {
        throw fap::InputError("auto_init: cannot load Haar cascade '" + file.string() +
                              "' (install Debian package opencv-data, or set FAP_HAAR_DIR)");
    }
    return c;
}

cv::Rect box_at(cv::Point2f c, float w, float h) {
    return {static_cast<int>(std::lround(c.x - 0.5f * w)),
            static_cast<int>(std::lround(c.y - 0.5f * h)),
            std::max(2, static_cast<int>(std::lround(w))),
            std::max(2, static_cast<int>(std::lround(h)))};
}

// How near its proportional place (in eye distances) an eye's energy maximum must lie for the
// place itself not to be a candidate too (see find_eye_pair).
constexpr float kNoMaximumNear = 0.2f;

// The pupils of the face in `face`: the pair of dark round blobs (pupil energy maxima) in the
// upper face that best combines their energies with a plausible eye layout (distance near the
// proportions', eye line within 20 degrees of level, its centre near where the proportions put
// it). A blob with a strong blob just under it is a brow over its eye and counts less. Searching
// pairs instead of each eye near its proportional place finds the eyes of a rolled head.
std::array<cv::Point2f, 2> find_eye_pair(const cv::Mat& gray, const cv::Rect& face,
                                         cv::Point2f guess_l, cv::Point2f guess_r) {
    const float d0 = std::hypot(guess_l.x - guess_r.x, guess_l.y - guess_r.y);
    PupilModel m;
    m.radius = std::max(2.0f, 0.095f * d0);
    const cv::Rect region = cv::Rect(face.x + face.width / 10, face.y + face.height / 5,
                                     face.width * 8 / 10, face.height * 2 / 5) &
                            cv::Rect(0, 0, gray.cols, gray.rows);
    // Energies on the region, then local maxima at least 0.15 d0 apart, the strongest first.
    cv::Mat e(region.size(), CV_32F);
    const PupilEnergyField energy(gray, m, region);
    for (int y = 0; y < region.height; ++y) {
        for (int x = 0; x < region.width; ++x) {
            e.at<float>(y, x) = energy({region.x + x, region.y + y});
        }
    }
    struct Blob {
        cv::Point2f at;
        float energy;
    };
    std::vector<Blob> blobs;
    const int nms = std::max(2, static_cast<int>(std::lround(0.15f * d0)));
    cv::Mat local_max;
    cv::dilate(e, local_max, cv::getStructuringElement(cv::MORPH_RECT, {2 * nms + 1, 2 * nms + 1}));
    for (int y = 0; y < region.height; ++y) {
        for (int x = 0; x < region.width; ++x) {
            const float v = e.at<float>(y, x);
            if (v > 0 && v >= local_max.at<float>(y, x)) {
                blobs.push_back({cv::Point2f(static_cast<float>(region.x + x),
                                             static_cast<float>(region.y + y)),
                                 v});
            }
        }
    }
    std::sort(blobs.begin(), blobs.end(),
              [](const Blob& a, const Blob& b) { return a.energy > b.energy; });
    if (blobs.size() > 12) {
        blobs.resize(12);
    }
    const float top = blobs.empty() ? 1.0f : blobs.front().energy;
    // An eye with no maximum near its proportional place is looked for there too, with whatever
    // energy the place has: where the shadows are crushed to black one eye socket can read 0 over
    // the whole eye (cap12 in a dark room), its pupil makes no maximum at all, and the best pair
    // was the other eye with the top of that black socket, 0.3 of the eye distance above the pupil.
    const std::size_t n_maxima = blobs.size();
    for (const cv::Point2f g : {guess_l, guess_r}) {
        const bool none_near = std::none_of(
                blobs.begin(), blobs.begin() + static_cast<std::ptrdiff_t>(n_maxima),
                [&](const Blob& b) {
                    return std::hypot(b.at.x - g.x, b.at.y - g.y) < kNoMaximumNear * d0;
                });
        if (none_near) {
            const cv::Point at(static_cast<int>(std::lround(g.x)),
                               static_cast<int>(std::lround(g.y)));
            blobs.push_back({g, energy(at)});
        }
    }
    // A blob with a strong blob just under it is a brow over its eye.
    const auto over_an_eye = [&](const Blob& b) {
        return std::any_of(blobs.begin(), blobs.end(), [&](const Blob& o) {
            const cv::Point2f dv = (o.at - b.at) / d0;
            return dv.y > 0.15f && dv.y < 0.45f && std::abs(dv.x) < 0.15f &&
                   o.energy > 0.5f * b.energy;
        });
    };
    const cv::Point2f mid0 = 0.5f * (guess_l + guess_r);
    float best = -1e9f;
    std::array<cv::Point2f, 2> pair{guess_l, guess_r};
    for (const Blob& l : blobs) {
        for (const Blob& r : blobs) {
            const cv::Point2f v = l.at - r.at;  // the subject's left eye is on the image right
            const float dist = std::hypot(v.x, v.y);
            if (v.x <= 0 || dist < 0.6f * d0 || dist > 1.4f * d0 || std::abs(v.y) > 0.36f * v.x) {
                continue;
            }
            const cv::Point2f mid_off = (0.5f * (l.at + r.at) - mid0) / d0;
            const float score = (l.energy + r.energy) / top - 2.0f * std::abs(dist / d0 - 1) -
                                2.0f * std::abs(mid_off.x) - 3.0f * std::abs(mid_off.y) -
                                0.5f * static_cast<float>(over_an_eye(l) + over_an_eye(r));
            if (score > best) {
                best = score;
                pair = {l.at, r.at};
            }
        }
    }
    const int search = std::max(2, static_cast<int>(std::lround(0.05f * d0)));
    return {find_pupil(gray, pair[0], search, m).center,
            find_pupil(gray, pair[1], search, m).center};
}

// How far along the eye line (in units of d) the face's mirror axis through the nose base and
// mouth lies from the pupils' midpoint. A slightly turned head or an uneven face puts the mouth a
// few pixels beside that midpoint, and a mouth box centred there starts one corner's search out
// on the crease beyond it. The band is from the nostrils to under the lips, its vertical
// gradient alone (the lip line, the lips' edges, the nostrils).
float mouth_axis_offset(const cv::Mat& gray, cv::Point2f mid, cv::Point2f u, cv::Point2f v,
                        float d) {
    detail::MirrorBand band;
    band.top = 0.45f;
    band.bottom = 1.45f;
    band.half_width = 0.7f;
    band.max_offset = 0.15f;
    band.reach = 0.45f;
    return detail::mirror_axis(gray, mid, u, v, d, band).offset;
}

// The frame with its gray levels mapped as the tracker maps them (IntensityNormalizer: the
// face's quantiles onto a canonical face's), measured on the part of the cascade's box the
// tracker normalises (brows to below the mouth). A dark room, a camera's gamma or an offset that
// crushes the shadows then gives the pupil energies about the contrast of a well-lit face, so
// the eye sockets' shadow does not outweigh the irises; a well-lit face is left as it is.
cv::Mat exposure_normalised(const cv::Mat& gray, const cv::Rect& face) {
    const cv::Rect region(face.x + face.width * 3 / 20, face.y + face.height / 4,
                          face.width * 7 / 10, face.height * 13 / 20);
    detail::IntensityNormalizer n;
    n.update(gray, region, 1.0f);
    cv::Mat out;
    n.apply(gray, out);
    return out;
}

cv::CascadeClassifier load_face_cascade(const std::filesystem::path& cascade_dir) {
    return load_cascade(cascade_root(cascade_dir) / "haarcascade_frontalface_alt2.xml");
}

std::optional<InitBoxes> auto_init_with(const cv::Mat& gray, cv::CascadeClassifier& face_c) {
    if (gray.empty() || gray.type() != CV_8UC1) {
        throw fap::InputError("auto_init: expected a non-empty CV_8UC1 image");
    }
    cv::Mat eq;
    cv::equalizeHist(gray, eq);
    std::vector<cv::Rect> faces;
    const int min_face = std::max(24, std::min(gray.cols, gray.rows) / 6);
    face_c.detectMultiScale(eq, faces, 1.1, 3, 0, cv::Size(min_face, min_face));
    if (faces.empty()) {
        return std::nullopt;
    }
    const cv::Rect face = *std::max_element(
            faces.begin(), faces.end(),
            [](const cv::Rect& a, const cv::Rect& b) { return a.area() < b.area(); });
    const auto fw = static_cast<float>(face.width);
    const auto fh = static_cast<float>(face.height);
    // Face proportions of the frontal cascade's box: pupils at 30 % / 70 % across, 38 % down.
    cv::Point2f eye_r(static_cast<float>(face.x) + 0.31f * fw,
                      static_cast<float>(face.y) + 0.38f * fh);
    cv::Point2f eye_l(static_cast<float>(face.x) + 0.69f * fw,
                      static_cast<float>(face.y) + 0.38f * fh);
    const std::array<cv::Point2f, 2> eyes =
            find_eye_pair(exposure_normalised(gray, face), face, eye_l, eye_r);
    eye_l = eyes[0];
    eye_r = eyes[1];
    const float d = std::hypot(eye_l.x - eye_r.x, eye_l.y - eye_r.y);
    if (d < 0.25f * fw || d > 0.7f * fw) {
        return std::nullopt;
    }
    // Everything else in eye-line coordinates (u along the eyes, v down), in units of d.
    const cv::Point2f mid = 0.5f * (eye_l + eye_r);
    const cv::Point2f u = (eye_l - eye_r) / d;
    const cv::Point2f v(-u.y, u.x);
    const auto at = [&](float du, float dv) { return mid + d * (du * u + dv * v); };
    InitBoxes b;
    const float pupil_box = 0.2f * d;
    b.left_pupil = box_at(eye_l, pupil_box, pupil_box);
    b.right_pupil = box_at(eye_r, pupil_box, pupil_box);
    b.left_brow = box_at(at(0.5f, -0.38f), 0.2f * d, 0.14f * d);
    b.right_brow = box_at(at(-0.5f, -0.38f), 0.2f * d, 0.14f * d);
    b.nose = box_at(at(0.0f, 0.55f), 0.5f * d, 0.4f * d);
    b.mouth = box_at(at(mouth_axis_offset(gray, mid, u, v, d), 1.17f), 1.05f * d, 0.6f * d);
    split_mouth_box(b);
    try {
        validate_init_boxes(b, gray.size());
    } catch (const fap::InputError&) {
        return std::nullopt;  // the face touches the border: not a usable initial frame
    }
    return b;
}

// The points of a frame's boxes the picker compares: both pupils and the mouth.
struct Constellation {
    std::optional<InitBoxes> boxes;
    cv::Point2f left, right, mouth;
    float eye_distance = 0;
    int frame = 0;  // index of the offered frame
};

Constellation constellation_of(std::optional<InitBoxes> b) {
    Constellation c;
    if (!b) {
        return c;
    }
    const auto centre = [](const cv::Rect& r) {
        return cv::Point2f(static_cast<float>(r.x) + 0.5f * static_cast<float>(r.width),
                           static_cast<float>(r.y) + 0.5f * static_cast<float>(r.height));
    };
    c.left = centre(b->left_pupil);
    c.right = centre(b->right_pupil);
    c.mouth = centre(b->mouth);
    c.eye_distance = std::hypot(c.left.x - c.right.x, c.left.y - c.right.y);
    c.boxes = std::move(b);
    return c;
}

}  // namespace

std::optional<InitBoxes> auto_init(const cv::Mat& gray, const std::filesystem::path& cascade_dir) {
    if (gray.empty() || gray.type() != CV_8UC1) {
        throw fap::InputError("auto_init: expected a non-empty CV_8UC1 image");
    }
    cv::CascadeClassifier face_c = load_face_cascade(cascade_dir);
    return auto_init_with(gray, face_c);
}

struct AutoInitPicker::Impl {
    cv::CascadeClassifier cascade;
    std::vector<Constellation> samples;  // every kSampleEvery-th frame unless it repeats
    cv::Mat last;                        // the frame of the last sample
    int offered = 0;
    bool decided = false;
    int frame = -1;
    std::optional<InitBoxes> boxes;

    [[nodiscard]] bool steady(const Constellation& a, const Constellation& b) const {
        if (!a.boxes || !b.boxes) {
            return false;
        }
        const float d = 0.5f * (a.eye_distance + b.eye_distance);
        const float reach = kMaxStep * d;
        const auto near = [&](cv::Point2f p, cv::Point2f q) {
            return std::hypot(p.x - q.x, p.y - q.y) <= reach;
        };
        if (near(a.left, b.left) && near(a.right, b.right) && near(a.mouth, b.mouth)) {
            return true;
        }
        // A head moving fast keeps its constellation's shape: the three points moved together
        // (up to kMaxShift) and each within kMaxStep of that common move.
        const cv::Point2f shift = (b.left - a.left + b.right - a.right + b.mouth - a.mouth) / 3.0f;
        return std::hypot(shift.x, shift.y) <= kMaxShift * d && near(a.left + shift, b.left) &&
               near(a.right + shift, b.right) && near(a.mouth + shift, b.mouth);
    }
    // Consecutive steady steps from sample `s` (at most kChainSteps).
    [[nodiscard]] int run_from(std::size_t s) const {
        int n = 0;
        for (std::size_t i = s; i + 1 < samples.size() && n < kChainSteps; ++i, ++n) {
            if (!steady(samples[i], samples[i + 1])) {
                break;
            }
        }
        return n;
    }
    void choose(std::size_t s) {
        decided = true;
        frame = samples[s].frame;
        boxes = samples[s].boxes;
    }
};

AutoInitPicker::AutoInitPicker(const std::filesystem::path& cascade_dir)
    : impl_(std::make_unique<Impl>()) {
    impl_->cascade = load_face_cascade(cascade_dir);
}

AutoInitPicker::~AutoInitPicker() = default;
AutoInitPicker::AutoInitPicker(AutoInitPicker&&) noexcept = default;
AutoInitPicker& AutoInitPicker::operator=(AutoInitPicker&&) noexcept = default;

bool AutoInitPicker::offer(const cv::Mat& gray) {
    Impl& m = *impl_;
    if (m.decided) {
        return true;
    }
    const int index = m.offered++;
    // A frame that repeats the last sample's (an encoder that sends no update, a still
    // picture) is no second look at the face: it neither confirms nor breaks a run.
    const auto repeats = [&] {
        return !m.last.empty() && m.last.size() == gray.size() &&
               cv::norm(gray, m.last, cv::NORM_L1) < kSameFrame * static_cast<double>(gray.total());
    };
    if (index % kSampleEvery == 0 && !repeats()) {
        m.samples.push_back(constellation_of(auto_init_with(gray, m.cascade)));
        m.samples.back().frame = index;
        gray.copyTo(m.last);
        // Only the run ending on the new sample can have become long enough: every earlier
        // start was tried on all the samples its run needs.
        if (m.samples.size() > static_cast<std::size_t>(kChainSteps)) {
            const std::size_t s = m.samples.size() - 1 - static_cast<std::size_t>(kChainSteps);
            if (m.run_from(s) >= kChainSteps) {
                m.choose(s);
                return true;
            }
        }
    }
    if (m.offered >= kWindow) {
        finish();
    }
    return m.decided;
}

void AutoInitPicker::finish() {
    Impl& m = *impl_;
    if (m.decided) {
        return;
    }
    m.decided = true;
    int best = -1;
    for (std::size_t s = 0; s < m.samples.size(); ++s) {
        const int run = m.run_from(s);
        if (m.samples[s].boxes && run > best) {
            best = run;
            m.choose(s);
        }
    }
}

bool AutoInitPicker::decided() const { return impl_->decided; }

int AutoInitPicker::frame() const { return impl_->decided ? impl_->frame : -1; }

const std::optional<InitBoxes>& AutoInitPicker::boxes() const { return impl_->boxes; }

}  // namespace tracker
