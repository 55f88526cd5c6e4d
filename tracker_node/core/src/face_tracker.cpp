// SPDX-License-Identifier: MIT
// FaceTracker: learns the neutral face from the init boxes, then runs the stages on each frame.
#include "tracker/face_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "face_tracker_state.hpp"
#include "fap/error.hpp"
#include "tracker/stages.hpp"

namespace tracker {

std::string_view to_string(TrackState s) {
    switch (s) {
        case TrackState::Tracking:
            return "tracking";
        case TrackState::EyeClosed:
            return "eye_closed";
        case TrackState::Held:
            return "held";
        case TrackState::Lost:
            return "lost";
    }
    return "unknown";
}

std::string_view to_string(EyeState s) {
    switch (s) {
        case EyeState::Open:
            return "open";
        case EyeState::Closed:
            return "closed";
        case EyeState::Unknown:
            return "unknown";
    }
    return "unknown";
}

std::string_view to_string(HeadPoseState s) {
    switch (s) {
        case HeadPoseState::None:
            return "none";
        case HeadPoseState::Measured:
            return "measured";
        case HeadPoseState::Held:
            return "held";
    }
    return "unknown";
}

fap::FeaturePointId feature_point_of(TrackedPoint p) {
    static constexpr std::array<fap::FeaturePointId, kNumTrackedPoints> kIds = {
            {{3, 5}, {3, 6}, {3, 1}, {3, 2}, {3, 3}, {3, 4}, {4, 1}, {4, 2}, {4, 3},  {4, 4},
             {4, 5}, {4, 6}, {8, 1}, {8, 2}, {8, 3}, {8, 4}, {2, 2}, {2, 3}, {9, 15}, {2, 1}}};
    return kIds[static_cast<std::size_t>(p)];
}

fap::FeaturePointId feature_point_of(EyeCorner c) {
    static constexpr std::array<fap::FeaturePointId, kNumEyeCorners> kIds = {
            {{3, 7}, {3, 11}, {3, 8}, {3, 12}}};
    return kIds[static_cast<std::size_t>(c)];
}

const std::array<TrackedPoint, kNumTrackedPoints>& tracked_points() {
    static const auto kAll = [] {
        std::array<TrackedPoint, kNumTrackedPoints> a{};
        for (int i = 0; i < kNumTrackedPoints; ++i) {
            a[static_cast<std::size_t>(i)] = static_cast<TrackedPoint>(i);
        }
        return a;
    }();
    return kAll;
}

namespace {

using detail::idx;
using detail::norm;
using detail::P;

// Inter-ocular distance (px) the stages are tuned at, and the range tracked without resampling.
constexpr float kCanonicalIod = 55.0f;
constexpr float kMinNativeIod = 45.0f;
constexpr float kMaxNativeIod = 70.0f;
// Face-region similarity to the init face (FaceSignature) below which the face is not there,
// and above which a candidate found while lost is taken as the face; candidates tried per frame.
constexpr float kPresentSimilarity = 0.25f;
constexpr float kReacquireSimilarity = 0.55f;
constexpr int kReacquireCandidates = 3;
// The face region's scale is probed at +-4 % each frame, and 15 % of the best offset is taken:
// a slow pull that keeps the pupil-line scale from drifting, not a measurement of its own.
constexpr float kScaleProbe = 0.04f;
constexpr float kScaleGain = 0.15f;

// Offset (-1..1, in probe steps) of the best of three probes a, b (centre), c: the parabola's
// vertex, or the better side when the centre is not a maximum.
float probe_peak(float a, float b, float c) {
    const float den = a - 2 * b + c;
    if (den >= 0) {
        return a > c ? -1.0f : (c > a ? 1.0f : 0.0f);
    }
    return std::clamp(0.5f * (a - c) / den, -1.0f, 1.0f);
}

// Noise level (gray levels) above which frames are smoothed, and the smoothing (px, Gaussian
// sigma; tuned on franck 0-2499 with sigma-10 noise).
constexpr float kNoisyVideo = 5.0f;
constexpr float kDenoiseSigma = 0.6f;
// Share of each frame in the face's intensity statistics (about 0.2 s of memory at 25 fps).
constexpr float kIntensitySmoothing = 0.2f;

void require_gray(const cv::Mat& g, const char* what) {
    if (g.empty() || g.type() != CV_8UC1) {
        throw fap::InputError(
                std::string("tracker: ") + what +
                " must be a non-empty 8-bit single-channel (CV_8UC1) image, got " +
                (g.empty() ? std::string("an empty image") : "type " + std::to_string(g.type())));
    }
}

}  // namespace

cv::Rect FaceTracker::Impl::to_work(const cv::Rect& r) const {
    if (k == 1.0f) {
        return r;
    }
    return {static_cast<int>(std::lround(static_cast<float>(r.x) / k)),
            static_cast<int>(std::lround(static_cast<float>(r.y) / k)),
            std::max(1, static_cast<int>(std::lround(static_cast<float>(r.width) / k))),
            std::max(1, static_cast<int>(std::lround(static_cast<float>(r.height) / k)))};
}

namespace {

// The head frame (anchor, rotation, scale) as a map from face-signature thumbnail pixels to
// work pixels, with the region's bounding box.
detail::FaceSignature::Placement place_face(const cv::Rect2f& box, cv::Point2f anchor, float theta,
                                            float scale) {
    using Sig = detail::FaceSignature;
    const float c = std::cos(theta) * scale;
    const float s = std::sin(theta) * scale;
    const float sx = box.width / static_cast<float>(Sig::kWidth);
    const float sy = box.height / static_cast<float>(Sig::kHeight);
    const cv::Point2f o = anchor + cv::Point2f(c * box.x - s * box.y, s * box.x + c * box.y);
    Sig::Placement p;
    p.to_image = cv::Matx23f(c * sx, -s * sy, o.x, s * sx, c * sy, o.y);
    float x0 = o.x;
    float x1 = o.x;
    float y0 = o.y;
    float y1 = o.y;
    for (const cv::Point2f corner : {cv::Point2f(box.width, 0), cv::Point2f(0, box.height),
                                     cv::Point2f(box.width, box.height)}) {
        const cv::Point2f q =
                o + cv::Point2f(c * corner.x - s * corner.y, s * corner.x + c * corner.y);
        x0 = std::min(x0, q.x);
        x1 = std::max(x1, q.x);
        y0 = std::min(y0, q.y);
        y1 = std::max(y1, q.y);
    }
    p.bounds =
            cv::Rect(cv::Point(static_cast<int>(std::floor(x0)), static_cast<int>(std::floor(y0))),
                     cv::Point(static_cast<int>(std::ceil(x1)), static_cast<int>(std::ceil(y1))));
    return p;
}

}  // namespace

detail::FaceSignature::Placement FaceTracker::Impl::face_placement() const {
    return place_face(face_box0, anchor(), theta, scale);
}

detail::FaceSignature::Placement FaceTracker::Impl::face_placement_at(
        cv::Point2f nose_top_left) const {
    return place_face(face_box0, nose_top_left + anchor_off, 0, 1);
}

void FaceTracker::Impl::make_work(const cv::Mat& gray, float smoothing) {
    if (k == 1.0f) {
        scaled = gray;
    } else {
        cv::resize(gray, scaled, cv::Size(), 1.0 / k, 1.0 / k,
                   k > 1.0f ? cv::INTER_AREA : cv::INTER_LINEAR);
    }
    if (smoothing > 0) {
        intensity.update(scaled, face_box(), smoothing);
    }
    intensity.apply(scaled, work);
    if (denoise_sigma > 0) {
        cv::GaussianBlur(work, work, cv::Size(0, 0), denoise_sigma);
    }
}

namespace {

// Sensor noise (gray levels, standard deviation) of a region, after Immerkaer (1996, "Fast noise
// variance estimation"): the mean absolute response to a mask that cancels smooth image content.
float noise_sigma(const cv::Mat& gray, cv::Rect region) {
    region &= cv::Rect(1, 1, gray.cols - 2, gray.rows - 2);
    if (region.area() < 64) {
        return 0;
    }
    double sum = 0;
    for (int y = region.y; y < region.y + region.height; ++y) {
        const std::uint8_t* a = gray.ptr<std::uint8_t>(y - 1);
        const std::uint8_t* b = gray.ptr<std::uint8_t>(y);
        const std::uint8_t* c = gray.ptr<std::uint8_t>(y + 1);
        for (int x = region.x; x < region.x + region.width; ++x) {
            const int v = a[x - 1] - 2 * a[x] + a[x + 1] - 2 * b[x - 1] + 4 * b[x] - 2 * b[x + 1] +
                          c[x - 1] - 2 * c[x] + c[x + 1];
            sum += std::abs(v);
        }
    }
    return static_cast<float>(std::sqrt(CV_PI / 2) * sum / (6.0 * region.area()));
}

}  // namespace

void FaceTracker::Impl::learn(const cv::Mat& gray) {
    frame_size = gray.size();
    validate_init_boxes(boxes, frame_size);
    const float iod_img =
            norm(detail::center(boxes.left_pupil) - detail::center(boxes.right_pupil));
    // The stages are tuned for faces with about 55 px between the pupils (their windows, edge
    // widths and smoothness costs are in pixels): a face much smaller or bigger is tracked on a
    // copy resampled to that size, which also keeps the cost of a big face bounded.
    k = iod_img > kMaxNativeIod || iod_img < kMinNativeIod ? iod_img / kCanonicalIod : 1.0f;
    // The work image's size, as make_work's cv::resize gives it (the image is not made yet: its
    // intensity mapping needs the face region, which is placed from the nose).
    const double f = 1.0 / k;
    const cv::Size work_size(cv::saturate_cast<int>(frame_size.width * f),
                             cv::saturate_cast<int>(frame_size.height * f));
    const cv::Rect nose = to_work(boxes.nose) & cv::Rect(cv::Point(0, 0), work_size);
    nose_tl0 = nose_tl = {static_cast<float>(nose.x), static_cast<float>(nose.y)};
    anchor_off = detail::center(cv::Rect(0, 0, nose.width, nose.height));
    // The face region whose gray levels are normalised: brows to below the mouth, eye to eye.
    const cv::Rect face = to_work(boxes.left_brow | boxes.right_brow | boxes.left_pupil |
                                  boxes.right_pupil | boxes.nose | boxes.mouth);
    face_box0 =
            cv::Rect2f(cv::Point2f(face.tl()) - anchor(),
                       cv::Size2f(static_cast<float>(face.width), static_cast<float>(face.height)));
    make_work(gray, 1.0f);
    // Sensor noise breaks the pixel-wise edge and valley measures: a noisy video (clean and
    // compressed video are at 0.4-2 gray levels, sigma-10 sensor noise at 10) is tracked on a
    // lightly smoothed copy.
    if (noise_sigma(work, face_box()) > kNoisyVideo) {
        denoise_sigma = kDenoiseSigma;
        make_work(gray, 1.0f);
    }
    const cv::Mat& g = work;
    nose_templ = g(nose).clone();
    signature = detail::FaceSignature(g, face_placement());

    cv::Point2f pl;
    cv::Point2f pr;
    const float box_iod = norm(detail::center(to_work(boxes.left_pupil)) -
                               detail::center(to_work(boxes.right_pupil)));
    eyes[detail::kLeft].pupil = learn_pupil(g, to_work(boxes.left_pupil), box_iod, &pl);
    eyes[detail::kRight].pupil = learn_pupil(g, to_work(boxes.right_pupil), box_iod, &pr);
    iod0 = std::max(8.0f, norm(pl - pr));
    eye_angle0 = std::atan2(pl.y - pr.y, pl.x - pr.x);
    const cv::Point2f a0 = anchor();
    PointArray pts{};
    pts[idx(P::LeftPupil)] = pl;
    pts[idx(P::RightPupil)] = pr;
    learn_eye(detail::kLeft, pl, pts);
    learn_eye(detail::kRight, pr, pts);
    learn_nose_base(nose, pts);
    rigid = detail::RigidPatches(g, pl, pr, *pts[idx(P::NoseBase)]);
    learn_mouth(pts);

    for (std::size_t i = 0; i < kNumTrackedPoints; ++i) {
        rel0[i] = *pts[i] - a0;
    }
    rel = rel0;

    TrackResult n;
    n.state = TrackState::Tracking;
    n.left_eye = n.right_eye = EyeState::Open;
    n.confidence = 1;
    n.mouth_shape = "closed";
    neutral_result = to_output(pts, n);
}

// Nose base 9.15: the shadow under the nose tip, the darkest row of the nose's centre column.
cv::Point2f FaceTracker::Impl::learn_nose_base(const cv::Rect& nose, PointArray& pts) {
    const cv::Point2f nc = detail::center(nose);
    const float y = find_lash_line(
            work, nc.x, nc.y,
            static_cast<float>(nose.br().y) + 0.2f * static_cast<float>(nose.height));
    pts[idx(P::NoseBase)] = cv::Point2f(nc.x, y);
    return *pts[idx(P::NoseBase)];
}

// The neutral face the FAPs are measured against is what track() itself measures on the first
// frame: the init searches (boxes, whole-mouth line search) and the tracking stages (predicted
// windows, mouth energy) can disagree by several pixels, and any disagreement showed as a
// non-neutral avatar on a neutral face. The tracking state is restored afterwards, so the first
// track() call sees exactly the state this measurement saw; the internal neutral offsets (rel0,
// the search anchors) stay those of the init.
void FaceTracker::Impl::rebase(const cv::Mat& gray) {
    const auto saved_rel = rel;
    const MouthFit saved_mouth = last_mouth;
    const bool saved_have = have_mouth;
    const float saved_theta = theta;
    const float saved_scale = scale;
    const cv::Point2f saved_nose = nose_tl;
    measuring_neutral = true;
    const TrackResult r = step(gray);
    measuring_neutral = false;
    nose_tl = saved_nose;
    nose_vel = {0, 0};
    fail_count = 0;
    lost = false;
    // Roll and scale are measured against the pupil line that the tracking stage finds, so that
    // the first frame has none.
    const auto& lp = r.point(P::LeftPupil);
    const auto& rp = r.point(P::RightPupil);
    if (lp && rp && !r.held_left_eye && !r.held_right_eye) {
        const cv::Point2f v = (*lp - *rp) / k;
        iod0 = std::max(8.0f, norm(v));
        eye_angle0 = std::atan2(v.y, v.x);
    }
    rel = saved_rel;
    last_mouth = saved_mouth;
    have_mouth = saved_have;
    theta = saved_theta;
    scale = saved_scale;
    for (detail::EyeModel& e : eyes) {
        e.pupil_held_run = 0;
        e.brow_held_run = 0;
    }
    for (std::size_t i = 0; i < kNumTrackedPoints; ++i) {
        if (r.points[i]) {  // a closed eye keeps the init's pupil
            const cv::Point2f d = *r.points[i] - *neutral_result.points[i];
            rebase_shift = std::max(rebase_shift, norm(d));
            neutral_result.points[i] = r.points[i];
        }
    }
    neutral_result.mouth_shape = r.mouth_shape;
    neutral_result.eye_corners = r.eye_corners;
    neutral_result.nose_tip = r.nose_tip;
    rigid.reset({0, 0});
    // FAPU in image pixels, from the same neutral points.
    const auto o = [&](P p) { return *neutral_result.point(p); };
    const double es0 = std::abs(o(P::LeftPupil).x - o(P::RightPupil).x);
    const double irisd0 = 0.5 * (std::abs(o(P::LeftUpperLid).y - o(P::LeftLowerLid).y) +
                                 std::abs(o(P::RightUpperLid).y - o(P::RightLowerLid).y));
    const double ens0 = std::abs(0.5 * (o(P::LeftPupil).y + o(P::RightPupil).y) - o(P::NoseBase).y);
    const double mns0 = std::abs(o(P::NoseBase).y - o(P::UpperLipInner).y);
    const double mw0 = std::abs(o(P::LeftLipCorner).x - o(P::RightLipCorner).x);
    fapu = fap::Fapu::from_distances(std::max(1.0, irisd0), std::max(1.0, es0), std::max(1.0, ens0),
                                     std::max(1.0, mns0), std::max(1.0, mw0));
    // The head model: this neutral at a generic head's depths, seen by the assumed camera.
    const double focal = opt.focal_px > 0 ? opt.focal_px : static_cast<double>(frame_size.width);
    const cv::Point2d centre(0.5 * (frame_size.width - 1), 0.5 * (frame_size.height - 1));
    double yaw0 = 0;
    if (opt.neutral_yaw_deg) {
        yaw0 = *opt.neutral_yaw_deg * std::numbers::pi / 180.0;
    } else {
        const auto& neutral_corners = neutral_result.eye_corners;
        const auto& left_outer = neutral_corners[static_cast<std::size_t>(EyeCorner::LeftOuter)];
        const auto& right_outer = neutral_corners[static_cast<std::size_t>(EyeCorner::RightOuter)];
        if (left_outer && right_outer) {
            yaw0 = detail::measure_neutral_yaw(gray, o(P::LeftPupil), o(P::RightPupil), *left_outer,
                                               *right_outer);
        }
    }
    head_pose = detail::HeadPoseEstimator(
            detail::HeadModel(neutral_result.points, neutral_result.eye_corners,
                              neutral_result.nose_tip, fapu.es0, focal, centre, yaw0));
}

void FaceTracker::Impl::follow_pose(const HeadPose& pose) {
    if (pose.state != HeadPoseState::Measured) {
        return;
    }
    const detail::HeadModel& m = head_pose.model();
    std::array<std::optional<cv::Point2f>, kNumEyeCorners + 1> posed{};
    const auto posed_work = [&](const cv::Point3d& mp) {
        return in(cv::Point2f(m.project(pose, mp)));
    };
    for (std::size_t i = 0; i < kNumEyeCorners; ++i) {
        if (const auto& mp = m.point(static_cast<EyeCorner>(i))) {
            posed[i] = posed_work(*mp);
        }
    }
    if (m.nose_tip()) {
        posed[kNumEyeCorners] = posed_work(*m.nose_tip());
    }
    rigid.follow(posed);
}

TrackResult FaceTracker::Impl::to_output(const PointArray& pts, TrackResult r) const {
    for (std::size_t i = 0; i < kNumTrackedPoints; ++i) {
        r.points[i] = pts[i] ? std::optional<cv::Point2f>(out(*pts[i])) : std::nullopt;
    }
    r.head_translation = (anchor() - (nose_tl0 + anchor_off)) * k;
    r.head_roll_rad = -theta;
    r.head_scale = scale;
    return r;
}

TrackResult FaceTracker::Impl::lost_result() {
    TrackResult r;
    r.frame_index = frame;
    r.state = TrackState::Lost;
    r.confidence = 0;
    return r;
}

bool FaceTracker::Impl::reacquire() {
    // The nose texture's best matches over the whole frame, each checked against the face
    // signature: a nose-like patch elsewhere (a collar, a hand) is not the face.
    cv::matchTemplate(work, nose_templ, score_buf, cv::TM_CCOEFF_NORMED);
    float best_sim = -1;
    cv::Point2f best_tl;
    const int suppress = std::max(nose_templ.cols, nose_templ.rows);
    for (int candidate = 0; candidate < kReacquireCandidates; ++candidate) {
        double mv = 0;
        cv::Point mp;
        cv::minMaxLoc(score_buf, nullptr, &mv, nullptr, &mp);
        if (mv < opt.min_nose_score) {
            break;
        }
        const cv::Point2f tl(static_cast<float>(mp.x), static_cast<float>(mp.y));
        const float sim = signature.similarity(work, face_placement_at(tl));
        if (sim > best_sim) {
            best_sim = sim;
            best_tl = tl;
        }
        cv::rectangle(
                score_buf,
                cv::Rect(mp.x - suppress, mp.y - suppress, 2 * suppress + 1, 2 * suppress + 1),
                cv::Scalar(-1), cv::FILLED);
    }
    if (best_sim < kReacquireSimilarity) {
        return false;
    }
    lost = false;
    fail_count = 0;
    nose_tl = best_tl;
    nose_vel = {0, 0};
    rigid.reset(best_tl - nose_tl0);
    // The head's roll and scale as the face region now shows them: the best of a small grid
    // around the init's, so that the searches start where this person's features are.
    float best_grid = -1;
    for (const float th : {-0.12f, -0.06f, 0.0f, 0.06f, 0.12f}) {
        for (const float sc : {0.88f, 0.94f, 1.0f, 1.06f, 1.12f}) {
            const float sim =
                    signature.similarity(work, place_face(face_box0, best_tl + anchor_off, th, sc));
            if (sim > best_grid) {
                best_grid = sim;
                theta = th;
                scale = sc;
            }
        }
    }
    rel = rel0;
    have_mouth = false;
    for (detail::EyeModel& e : eyes) {
        e.pupil_held_run = 0;
        e.brow_held_run = 0;
    }
    return true;
}

TrackResult FaceTracker::Impl::step(const cv::Mat& gray) {
    // While lost the face region holds something else: the mapping stays the face's.
    make_work(gray, lost ? 0.0f : kIntensitySmoothing);
    const cv::Mat& g = work;
    if (lost && !reacquire()) {
        return lost_result();
    }
    const int rn = std::max(5, static_cast<int>(std::lround(0.3f * iod0 * opt.search_scale)));
    const TemplateMatch nm = match_template_near(g, nose_templ, nose_tl + nose_vel, rn, score_buf);
    const bool nose_found = nm.score >= opt.min_nose_score;
    cv::Point2f nose_shift(0, 0);
    if (nose_found) {
        nose_shift = nm.top_left - nose_tl;
        nose_vel = 0.5f * nose_shift;
        nose_tl = nm.top_left;
    }
    const int corner_radius = std::max(3, static_cast<int>(std::lround(0.15f * iod0)));
    const detail::RigidPoints rigid_now =
            rigid.track(g, nose_shift, nose_tl - nose_tl0, corner_radius, scale, theta);
    // The nose alone is a small patch that also matches a cheek or a hand; the whole face
    // region must still look like the person's face.
    const bool face_there = signature.similarity(g, face_placement()) >= kPresentSimilarity;
    if (!nose_found || !face_there) {
        if (++fail_count >= opt.lost_frames_to_reset) {
            lost = true;  // from the next frame on, the whole frame is searched
        }
        // No face, nothing to measure: this frame is Lost (neutral FAPs), whatever the nose
        // patch matched. A weak nose match alone is measured where the face was predicted.
        if (lost || !face_there) {
            return lost_result();
        }
    } else {
        fail_count = 0;
    }
    TrackResult r;
    r.frame_index = frame;
    r.confidence = std::clamp(nm.score, 0.0f, 1.0f);
    measure(r);
    for (std::size_t i = 0; i < kNumEyeCorners; ++i) {
        if (rigid_now.corners[i]) {
            r.eye_corners[i] = out(*rigid_now.corners[i]);
        }
    }
    if (rigid_now.nose_tip) {
        r.nose_tip = out(*rigid_now.nose_tip);
    }
    if (nose_found) {
        // The face region's scale, for the next frame: the pupil line alone drifts when a pupil
        // slides onto an eye corner (compressed video), and nothing else measures the face's size.
        const float mid = signature.similarity(g, face_placement());
        const float lo = signature.similarity(
                g, place_face(face_box0, anchor(), theta, scale * (1 - kScaleProbe)));
        const float hi = signature.similarity(
                g, place_face(face_box0, anchor(), theta, scale * (1 + kScaleProbe)));
        scale *= 1 + kScaleGain * kScaleProbe * probe_peak(lo, mid, hi);
    }
    return r;
}

void FaceTracker::Impl::measure(TrackResult& r) {
    PointArray pts{};
    // The IOD the searches are sized by is the one predicted at the start of the frame, before
    // the pupils update the scale.
    const float iod = iod0 * scale;
    const std::array<detail::EyeReading, 2> eye = measure_pupils(pts, r);
    for (const Side s : detail::kSides) {
        measure_brow_and_lids(s, eye[s], iod, pts, r);
    }
    const float corner_score = measure_mouth(iod, pts, r);

    const float eye_conf = 0.5f * (std::min(1.0f, std::max(0.0f, eye[0].fit.ratio)) +
                                   std::min(1.0f, std::max(0.0f, eye[1].fit.ratio)));
    r.confidence =
            std::clamp(r.confidence * (0.4f + 0.3f * eye_conf + 0.3f * corner_score), 0.0f, 1.0f);
    if (!eye[0].open || !eye[1].open) {
        r.state = TrackState::EyeClosed;
    } else if (eye[0].held || eye[1].held || r.held_brows || r.held_mouth) {
        r.state = TrackState::Held;
    } else {
        r.state = TrackState::Tracking;
    }
    r = to_output(pts, r);
}

FaceTracker::FaceTracker(const InitBoxes& boxes, const cv::Mat& first_gray,
                         const TrackerOptions& options)
    : impl_(std::make_unique<Impl>()) {
    require_gray(first_gray, "the first frame");
    impl_->boxes = boxes;
    if (impl_->boxes.above_lip.empty() || impl_->boxes.left_corner.empty()) {
        split_mouth_box(impl_->boxes);
    }
    impl_->opt = options;
    impl_->learn(first_gray);
    impl_->rebase(first_gray);
}

FaceTracker::~FaceTracker() = default;
FaceTracker::FaceTracker(FaceTracker&&) noexcept = default;
FaceTracker& FaceTracker::operator=(FaceTracker&&) noexcept = default;

TrackResult FaceTracker::track(const cv::Mat& gray) {
    require_gray(gray, "a frame");
    if (gray.size() != impl_->frame_size) {
        throw fap::InputError("tracker: frame size " + std::to_string(gray.cols) + "x" +
                              std::to_string(gray.rows) + " differs from the first frame's " +
                              std::to_string(impl_->frame_size.width) + "x" +
                              std::to_string(impl_->frame_size.height));
    }
    TrackResult r = impl_->step(gray);
    if (impl_->opt.head_pose) {
        const detail::HeadModel& m = impl_->head_pose.model();
        r.head_pose = impl_->head_pose.update(r);
        r.gaze_rad = impl_->head_pose.gaze(r, r.head_pose);
        impl_->follow_pose(r.head_pose);
        r.head_pose.focal_px = static_cast<float>(m.focal());
        r.head_pose.centre = cv::Point2f(m.centre());
    }
    ++impl_->frame;
    return r;
}

const fap::Fapu& FaceTracker::fapu() const { return impl_->fapu; }

fap::FeaturePointSet FaceTracker::neutral_points() const {
    fap::FeaturePointSet s;
    for (const TrackedPoint p : tracked_points()) {
        const auto& v = impl_->neutral_result.point(p);
        s.set(feature_point_of(p), fap::Vec3{v->x, v->y, 0});
    }
    return s;
}

const TrackResult& FaceTracker::neutral() const { return impl_->neutral_result; }
float FaceTracker::neutral_rebase_px() const { return impl_->rebase_shift; }
double FaceTracker::neutral_yaw_deg() const {
    return impl_->head_pose.model().neutral_yaw_rad() * 180.0 / std::numbers::pi;
}
const InitBoxes& FaceTracker::boxes() const { return impl_->boxes; }

}  // namespace tracker
