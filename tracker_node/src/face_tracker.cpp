// SPDX-License-Identifier: MIT
// FaceTracker: learns the neutral face from the init boxes, then runs the stages on each frame.
#include "tracker/face_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "fap/error.hpp"
#include "stage_util.hpp"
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

fap::FeaturePointId feature_point_of(TrackedPoint p) {
    static constexpr std::array<fap::FeaturePointId, kNumTrackedPoints> kIds = {
            {{3, 5}, {3, 6}, {3, 1}, {3, 2}, {3, 3}, {3, 4}, {4, 1}, {4, 2}, {4, 3},  {4, 4},
             {4, 5}, {4, 6}, {8, 1}, {8, 2}, {8, 3}, {8, 4}, {2, 2}, {2, 3}, {9, 15}, {2, 1}}};
    return kIds[static_cast<std::size_t>(p)];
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

using P = TrackedPoint;
// Lip-corner prior widths in IOD units: init trusts the corner boxes, tracking the prediction.
constexpr float kCornerPriorInit = 0.15f;
constexpr float kCornerPriorTrack = 0.12f;
// Held frames after which a pupil's step check is dropped (its last accepted value is stale).
constexpr int kMaxHeldSteps = 5;
// Share of the corners' vertical motion (head frame) that moves the predicted lip line.
constexpr float kMouthFromCorners = 0.6f;
// Brow ends: prior width (IOD) towards the predicted ends, and the fading-ridge fraction.
constexpr float kBrowPrior = 0.2f;
constexpr float kBrowEndFraction = 0.5f;
constexpr float kBrowMidFromEnds = 0.5f;  // share of the brow centre's x taken from the ends
constexpr float kBrowReach = 1.2f;        // search reach against the neutral brow half-lengths
constexpr std::size_t idx(P p) { return static_cast<std::size_t>(p); }

cv::Point2f center(const cv::Rect& r) {
    return {static_cast<float>(r.x) + 0.5f * static_cast<float>(r.width - 1),
            static_cast<float>(r.y) + 0.5f * static_cast<float>(r.height - 1)};
}

cv::Point2f rotate(cv::Point2f v, float a) {
    const float c = std::cos(a);
    const float s = std::sin(a);
    return {c * v.x - s * v.y, s * v.x + c * v.y};
}

float norm(cv::Point2f v) { return std::hypot(v.x, v.y); }

void require_gray(const cv::Mat& g, const char* what) {
    if (g.empty() || g.type() != CV_8UC1) {
        throw fap::InputError(
                std::string("tracker: ") + what +
                " must be a non-empty 8-bit single-channel (CV_8UC1) image, got " +
                (g.empty() ? std::string("an empty image") : "type " + std::to_string(g.type())));
    }
}

}  // namespace

struct FaceTracker::Impl {
    InitBoxes boxes;
    TrackerOptions opt;
    cv::Size frame_size;
    float k = 1;  // image pixels per work pixel
    cv::Mat work;

    // Neutral face, work coordinates.
    cv::Mat nose_templ;
    cv::Point2f nose_tl0;
    cv::Point2f anchor_off;  // anchor (nose centre) relative to the template's top-left
    float iod0 = 1;
    float eye_angle0 = 0;
    PupilModel pupil_model[2];  // 0 = left (image right), 1 = right
    float brow_len_inner[2] = {0, 0}, brow_len_outer[2] = {0, 0};
    float brow_mid_off[2] = {0, 0};  // neutral brow centre x minus the mid-point of its ends
    MouthModel mouth_model;
    float mouth_y0_off = 0;  // profile start relative to the nose base, head frame
    int mouth_len = 0;
    cv::Mat corner_templ[2];         // 0 = left corner (image right)
    float corner_depth[2] = {4, 4};  // depth of the lip line just inside each neutral corner
    cv::Point2f corner_templ_off[2];
    std::array<cv::Point2f, kNumTrackedPoints> rel0{};  // neutral offsets from the anchor
    TrackResult neutral_result;
    float rebase_shift = 0;  // largest init-vs-track disagreement on the first frame (px)
    fap::Fapu fapu;

    // Running state.
    cv::Point2f nose_tl;
    cv::Point2f nose_vel{0, 0};
    float theta = 0;  // image-axes rotation (clockwise on screen positive)
    float scale = 1;
    std::array<cv::Point2f, kNumTrackedPoints> rel{};
    MouthFit last_mouth;
    bool have_mouth = false;
    int fail_count = 0;
    int held_run[2] = {0, 0};       // consecutive frames each pupil was held
    int brow_held_run[2] = {0, 0};  // and each brow
    bool lost = false;
    std::uint32_t frame = 0;
    cv::Mat score_buf;
    std::vector<float> profile;

    cv::Point2f anchor() const { return nose_tl + anchor_off; }
    cv::Point2f to_rel(cv::Point2f p) const { return rotate(p - anchor(), -theta) / scale; }
    cv::Point2f from_rel(cv::Point2f r) const { return anchor() + rotate(r * scale, theta); }
    cv::Point2f out(cv::Point2f w) const {  // work -> image pixel (pixel-centre convention)
        return {(w.x + 0.5f) * k - 0.5f, (w.y + 0.5f) * k - 0.5f};
    }
    cv::Rect to_work(const cv::Rect& r) const {
        if (k == 1.0f) {
            return r;
        }
        return {static_cast<int>(std::lround(static_cast<float>(r.x) / k)),
                static_cast<int>(std::lround(static_cast<float>(r.y) / k)),
                std::max(1, static_cast<int>(std::lround(static_cast<float>(r.width) / k))),
                std::max(1, static_cast<int>(std::lround(static_cast<float>(r.height) / k)))};
    }

    void make_work(const cv::Mat& gray) {
        if (k == 1.0f) {
            work = gray;
        } else {
            cv::resize(gray, work, cv::Size(), 1.0 / k, 1.0 / k, cv::INTER_AREA);
        }
    }

    void learn(const cv::Mat& gray);
    void rebase(const cv::Mat& gray);
    TrackResult step(const cv::Mat& gray);
    void measure(TrackResult& r);
    TrackResult lost_result();
    TrackResult to_output(const std::array<std::optional<cv::Point2f>, kNumTrackedPoints>& pts,
                          TrackResult r) const;
};

void FaceTracker::Impl::learn(const cv::Mat& gray) {
    frame_size = gray.size();
    validate_init_boxes(boxes, frame_size);
    const float iod_img = norm(center(boxes.left_pupil) - center(boxes.right_pupil));
    // The stages are tuned for faces with about 55 px between the pupils; bigger faces are
    // processed on a reduced copy so the per-frame cost stays bounded.
    k = iod_img > 80.0f ? iod_img / 55.0f : 1.0f;
    make_work(gray);
    const cv::Mat& g = work;

    const cv::Rect nose = to_work(boxes.nose) & cv::Rect(0, 0, g.cols, g.rows);
    nose_templ = g(nose).clone();
    nose_tl0 = nose_tl = {static_cast<float>(nose.x), static_cast<float>(nose.y)};
    anchor_off = center(cv::Rect(0, 0, nose.width, nose.height));

    cv::Point2f pl;
    cv::Point2f pr;
    pupil_model[0] = learn_pupil(g, to_work(boxes.left_pupil), &pl);
    pupil_model[1] = learn_pupil(g, to_work(boxes.right_pupil), &pr);
    iod0 = std::max(8.0f, norm(pl - pr));
    eye_angle0 = std::atan2(pl.y - pr.y, pl.x - pr.x);
    const cv::Point2f a0 = anchor();
    std::array<std::optional<cv::Point2f>, kNumTrackedPoints> pts{};
    pts[idx(P::LeftPupil)] = pl;
    pts[idx(P::RightPupil)] = pr;

    // Brows: inner end points towards the nose (image left for the subject's left brow).
    for (int side = 0; side < 2; ++side) {
        const cv::Rect bb = to_work(side == 0 ? boxes.left_brow : boxes.right_brow);
        const cv::Point2f pupil = side == 0 ? pl : pr;
        const float r = pupil_model[side].radius;
        const int inner_dir = side == 0 ? -1 : 1;
        const float top = static_cast<float>(bb.y) - 0.15f * iod0;
        const float bottom =
                std::min(static_cast<float>(bb.br().y) + 0.1f * iod0, pupil.y - 1.6f * r);
        BrowFit bf = find_brow(g, center(bb).x, top, bottom, inner_dir, 0.38f * iod0, 0.5f * iod0,
                               kBrowEndFraction);
        if (!bf.valid) {
            const cv::Point2f c = center(bb);
            bf.middle = c;
            bf.inner = c + cv::Point2f(static_cast<float>(inner_dir) * 0.2f * iod0, 0);
            bf.outer = c - cv::Point2f(static_cast<float>(inner_dir) * 0.25f * iod0, 0);
        }
        brow_len_inner[side] = std::abs(bf.inner.x - bf.middle.x);
        brow_mid_off[side] = bf.middle.x - 0.5f * (bf.inner.x + bf.outer.x);
        brow_len_outer[side] = std::abs(bf.outer.x - bf.middle.x);
        pts[idx(side == 0 ? P::LeftBrowInner : P::RightBrowInner)] = bf.inner;
        pts[idx(side == 0 ? P::LeftBrowMiddle : P::RightBrowMiddle)] = bf.middle;
        pts[idx(side == 0 ? P::LeftBrowOuter : P::RightBrowOuter)] = bf.outer;
        const LidFit lf = find_eyelids(g, pupil.x, std::max(bf.middle.y + 2, pupil.y - 2.2f * r),
                                       pupil.y - 0.2f * r, pupil.y + 0.3f * r, pupil.y + 2.0f * r);
        pts[idx(side == 0 ? P::LeftUpperLid : P::RightUpperLid)] = cv::Point2f(pupil.x, lf.upper_y);
        pts[idx(side == 0 ? P::LeftLowerLid : P::RightLowerLid)] = cv::Point2f(pupil.x, lf.lower_y);
    }

    // Nose base 9.15: the shadow under the nose tip, the darkest row of the nose's centre column.
    {
        const cv::Point2f nc = center(nose);
        const float y = find_lash_line(
                g, nc.x, nc.y,
                static_cast<float>(nose.br().y) + 0.2f * static_cast<float>(nose.height));
        pts[idx(P::NoseBase)] = cv::Point2f(nc.x, y);
    }
    const cv::Point2f nose_base = *pts[idx(P::NoseBase)];

    // Mouth: profile from just under the nose base to below the mouth box.
    const cv::Rect mb = to_work(boxes.mouth);
    const float mcx = center(mb).x;
    mouth_y0_off = 2.0f;
    const int y0 = static_cast<int>(std::lround(nose_base.y + mouth_y0_off));
    const int y1 = std::max(
            y0 + 10, static_cast<int>(std::lround(static_cast<float>(mb.br().y) + 0.15f * iod0)));
    mouth_len = y1 - y0;
    vertical_profile(g, mcx, y0, y1, 2, profile);
    const cv::Rect ul = to_work(boxes.upper_lip);
    const cv::Rect ll = to_work(boxes.lower_lip);
    const int line_min = std::max(3, ul.y + ul.height / 3 - y0);
    const int line_max = std::min(mouth_len - 3, ll.y + 2 * ll.height / 3 - y0);
    // The lip line is searched over most of the mouth box: auto_init's boxes come from face
    // proportions, and their lip sub-boxes may miss the line; the long-dark-row test tells it
    // from the nostril shadow and the chin crease.
    const std::optional<float> line_row =
            find_lip_line(g, mcx, static_cast<float>(mb.y) + 0.12f * static_cast<float>(mb.height),
                          static_cast<float>(mb.y) + 0.75f * static_cast<float>(mb.height),
                          static_cast<int>(std::lround(0.3f * iod0)), std::tan(eye_angle0));
    mouth_model = learn_mouth(profile, line_min, std::max(line_min, line_max),
                              std::max(4, static_cast<int>(std::lround(0.2f * iod0))),
                              line_row ? *line_row - static_cast<float>(y0) : -1.0f);
    float line_y = static_cast<float>(y0) + mouth_model.lip_line;
    const cv::Point2f start(mcx, line_y);
    const float slope = std::tan(eye_angle0);
    // Corners: the end of the dark line between the lips, pulled towards the corner boxes (which
    // the user places on the corners); the old line walk is the fallback.
    const int corner_len = static_cast<int>(std::lround(0.75f * static_cast<float>(mb.width)));
    cv::Point2f cl =
            follow_lip_line(g, start, +1, 0.7f * static_cast<float>(mb.width), 0.35f, slope);
    cv::Point2f cr =
            follow_lip_line(g, start, -1, 0.7f * static_cast<float>(mb.width), 0.35f, slope);
    for (int side = 0; side < 2; ++side) {
        const cv::Rect cb = to_work(side == 0 ? boxes.left_corner : boxes.right_corner);
        const LipCornerFit cf = find_lip_corner(g, start, side == 0 ? 1 : -1, corner_len, slope,
                                                center(cb).x, kCornerPriorInit * iod0, -1.0f);
        cv::Point2f& c = side == 0 ? cl : cr;
        if (cf.valid) {
            c = cf.corner;
        }
        corner_depth[side] = cf.valid ? std::max(2.0f, cf.line_depth) : mouth_model.line_depth;
    }
    // The corner boxes are placed on the corners: a lip line that fades early or runs on into a
    // crease is held to the central half of its box (in x; roll moves the corners in y).
    pts[idx(P::LeftLipCorner)] = cl;
    pts[idx(P::RightLipCorner)] = cr;
    const float mx = 0.5f * (cl.x + cr.x);
    // track() reads the profile midway between the corners; learning it at the box centre (a few
    // px off on auto_init boxes) gave a model of a different profile, and the first tracked frame
    // then read a closed mouth as open.
    if (std::abs(mx - mcx) > 0.5f) {
        vertical_profile(g, mx, y0, y1, 2, profile);
        const float hint = line_y + slope * (mx - mcx);
        const std::optional<float> row2 = find_lip_line(
                g, mx, hint - 2.0f, hint + 2.0f, static_cast<int>(std::lround(0.3f * iod0)), slope);
        mouth_model = learn_mouth(profile, line_min, std::max(line_min, line_max),
                                  std::max(4, static_cast<int>(std::lround(0.2f * iod0))),
                                  (row2 ? *row2 : hint) - static_cast<float>(y0));
    }
    line_y = static_cast<float>(y0) + mouth_model.lip_line;
    pts[idx(P::UpperLipOuter)] = cv::Point2f(mx, static_cast<float>(y0) + mouth_model.upper_outer);
    pts[idx(P::LowerLipOuter)] = cv::Point2f(mx, static_cast<float>(y0) + mouth_model.lower_outer);
    pts[idx(P::UpperLipInner)] = cv::Point2f(mx, line_y);
    pts[idx(P::LowerLipInner)] = cv::Point2f(mx, line_y);
    pts[idx(P::Chin)] =
            cv::Point2f(mx, static_cast<float>(y0) + mouth_model.lower_outer + 0.85f * iod0);
    MouthFit mf;
    mf.upper_outer = mouth_model.upper_outer;
    mf.upper_inner = mf.lower_inner = mouth_model.lip_line;
    mf.lower_outer = mouth_model.lower_outer;
    last_mouth = mf;
    have_mouth = true;

    const int cw = std::max(7, static_cast<int>(std::lround(0.32f * iod0))) | 1;
    const int ch = std::max(5, static_cast<int>(std::lround(0.22f * iod0))) | 1;
    for (int side = 0; side < 2; ++side) {
        const cv::Point2f c = side == 0 ? cl : cr;
        // The patch sits mostly inside the mouth so the corner's own texture dominates.
        const int dx = side == 0 ? -cw * 2 / 3 : -cw / 3;
        cv::Rect pr_rect(static_cast<int>(std::lround(c.x)) + dx,
                         static_cast<int>(std::lround(c.y)) - ch / 2, cw, ch);
        pr_rect &= cv::Rect(0, 0, g.cols, g.rows);
        corner_templ[side] = g(pr_rect).clone();
        corner_templ_off[side] =
                c - cv::Point2f(static_cast<float>(pr_rect.x), static_cast<float>(pr_rect.y));
    }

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
    const TrackResult r = step(gray);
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
    held_run[0] = held_run[1] = 0;
    brow_held_run[0] = brow_held_run[1] = 0;
    for (std::size_t i = 0; i < kNumTrackedPoints; ++i) {
        if (r.points[i]) {  // a closed eye keeps the init's pupil
            const cv::Point2f d = *r.points[i] - *neutral_result.points[i];
            rebase_shift = std::max(rebase_shift, norm(d));
            neutral_result.points[i] = r.points[i];
        }
    }
    neutral_result.mouth_shape = r.mouth_shape;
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
}

TrackResult FaceTracker::Impl::to_output(
        const std::array<std::optional<cv::Point2f>, kNumTrackedPoints>& pts, TrackResult r) const {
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

TrackResult FaceTracker::Impl::step(const cv::Mat& gray) {
    make_work(gray);
    const cv::Mat& g = work;
    if (lost) {
        // Recovery: search the whole frame for the nose texture; the face returns at its size.
        cv::matchTemplate(g, nose_templ, score_buf, cv::TM_CCOEFF_NORMED);
        double mv = 0;
        cv::Point mp;
        cv::minMaxLoc(score_buf, nullptr, &mv, nullptr, &mp);
        if (mv < opt.min_nose_score + 0.15) {
            return lost_result();
        }
        lost = false;
        fail_count = 0;
        nose_tl = {static_cast<float>(mp.x), static_cast<float>(mp.y)};
        nose_vel = {0, 0};
        theta = 0;
        scale = 1;
        rel = rel0;
        have_mouth = false;
    }
    const int rn = std::max(5, static_cast<int>(std::lround(0.3f * iod0 * opt.search_scale)));
    const TemplateMatch nm = match_template_near(g, nose_templ, nose_tl + nose_vel, rn, score_buf);
    if (nm.score < opt.min_nose_score) {
        if (++fail_count >= opt.lost_frames_to_reset) {
            lost = true;
            return lost_result();
        }
    } else {
        fail_count = 0;
        nose_vel = 0.5f * (nm.top_left - nose_tl);
        nose_tl = nm.top_left;
    }
    TrackResult r;
    r.frame_index = frame;
    r.confidence = std::clamp(nm.score, 0.0f, 1.0f);
    measure(r);
    return r;
}

void FaceTracker::Impl::measure(TrackResult& r) {
    const cv::Mat& g = work;
    std::array<std::optional<cv::Point2f>, kNumTrackedPoints> pts{};
    // Predictions lean on the neutral face so that a wrong measurement cannot drag the search
    // away for good (no drift): pupils and brows from the neutral offsets, the mouth half-way.
    const auto pred = [&](P p) { return from_rel(rel[idx(p)]); };
    const auto pred0 = [&](P p) { return from_rel(0.7f * rel0[idx(p)] + 0.3f * rel[idx(p)]); };
    const float iod = iod0 * scale;

    // Pupils (4.3.1) and the eye data check (4.3.4).
    PupilFit pf[2];
    bool open[2] = {false, false};
    const P pupil_id[2] = {P::LeftPupil, P::RightPupil};
    const int rp = std::max(3, static_cast<int>(std::lround(0.14f * iod * opt.search_scale)));
    for (int s = 0; s < 2; ++s) {
        pf[s] = find_pupil(g, pred0(pupil_id[s]), rp, pupil_model[s]);
        open[s] = pf[s].ratio > 0.35f;
    }
    const MotionLimits pupil_lim{-0.25f, 0.25f, -0.25f, 0.25f, 0.15f};
    bool held[2] = {false, false};
    cv::Point2f d[2];
    for (int s = 0; s < 2; ++s) {
        const cv::Point2f rp_new = to_rel(pf[s].center);
        d[s] = (rp_new - rel0[idx(pupil_id[s])]) / iod0;
        const cv::Point2f st = (rp_new - rel[idx(pupil_id[s])]) / iod0;
        // The step is measured from the last accepted value; after a few held frames that value is
        // stale, and only the displacement from neutral is checked.
        const cv::Point2f st_used = held_run[s] >= kMaxHeldSteps ? cv::Point2f(0, 0) : st;
        if (open[s] && !plausible(d[s], st_used, pupil_lim)) {
            held[s] = true;
        }
    }
    // Head pitch and yaw move both pupils against the nose template by the same amount: when the
    // two eyes agree, a wider common displacement is head motion, not a wrong pupil.
    if (open[0] && open[1] && (held[0] || held[1]) && norm(d[0] - d[1]) < 0.06f) {
        const MotionLimits common_lim{-0.5f, 0.5f, -0.5f, 0.5f, 0.15f};
        for (int s = 0; s < 2; ++s) {
            const cv::Point2f st = (to_rel(pf[s].center) - rel[idx(pupil_id[s])]) / iod0;
            held[s] = !plausible(d[s], st, common_lim);
        }
    }
    // Both eyes move together: if they moved apart by a lot, recompute the weaker one near the
    // position the stronger one implies (4.3.4: "if the eyes moved to the opposite direction").
    if (open[0] && open[1] && !held[0] && !held[1] && norm(d[0] - d[1]) > 0.1f) {
        const int weak = pf[0].ratio < pf[1].ratio ? 0 : 1;
        const int strong = 1 - weak;
        const cv::Point2f guess = from_rel(rel0[idx(pupil_id[weak])] + d[strong] * iod0);
        pf[weak] = find_pupil(g, guess, std::max(2, rp / 3), pupil_model[weak]);
        open[weak] = pf[weak].ratio > 0.35f;
    }
    for (int s = 0; s < 2; ++s) {
        if (open[s] && !held[s]) {
            pts[idx(pupil_id[s])] = pf[s].center;
        } else if (open[s]) {
            pts[idx(pupil_id[s])] = pred(pupil_id[s]);  // held: keep the last accepted offset
        }
    }
    // Roll and scale from the pupil line (the nose patch alone cannot see rotation well).
    if (pts[idx(P::LeftPupil)] && pts[idx(P::RightPupil)] && !held[0] && !held[1]) {
        const cv::Point2f v = *pts[idx(P::LeftPupil)] - *pts[idx(P::RightPupil)];
        const float th = std::atan2(v.y, v.x) - eye_angle0;
        const float sc = norm(v) / iod0;
        if (std::abs(th) < 0.5f && sc > 0.7f && sc < 1.4f) {
            theta = 0.5f * theta + 0.5f * th;
            scale = 0.8f * scale + 0.2f * sc;
        }
    }
    for (int s = 0; s < 2; ++s) {
        if (pts[idx(pupil_id[s])]) {
            rel[idx(pupil_id[s])] = to_rel(*pts[idx(pupil_id[s])]);
        }
    }
    r.left_eye = open[0] ? EyeState::Open : EyeState::Closed;
    r.right_eye = open[1] ? EyeState::Open : EyeState::Closed;
    for (int s = 0; s < 2; ++s) {
        held_run[s] = held[s] ? held_run[s] + 1 : 0;
    }
    r.held_left_eye = held[0];
    r.held_right_eye = held[1];

    // Brows (4.3.2) and lids (4.3.3).
    const MotionLimits brow_lim{-0.15f, 0.15f, -0.2f, 0.3f, 0.12f};
    for (int s = 0; s < 2; ++s) {
        const P mid = s == 0 ? P::LeftBrowMiddle : P::RightBrowMiddle;
        const P inner = s == 0 ? P::LeftBrowInner : P::RightBrowInner;
        const P outer = s == 0 ? P::LeftBrowOuter : P::RightBrowOuter;
        // The search column comes from the neutral offset alone: the measured centre follows the
        // ends and must not feed back into where the next frame searches.
        const cv::Point2f pm(from_rel(rel0[idx(mid)]).x, pred0(mid).y);
        const cv::Point2f eye = pts[idx(pupil_id[s])] ? *pts[idx(pupil_id[s])] : pred(pupil_id[s]);
        const float pr = pupil_model[s].radius * scale;
        const BrowPrior bp{pred0(inner).x, pred0(outer).x, kBrowPrior * iod};
        const BrowFit bf = find_brow(
                g, pm.x, pm.y - 0.18f * iod, std::min(pm.y + 0.15f * iod, eye.y - 1.6f * pr),
                s == 0 ? -1 : 1, kBrowReach * brow_len_inner[s] * scale + 2,
                kBrowReach * brow_len_outer[s] * scale + 2, kBrowEndFraction, &bp);
        // The brow centre moves with the ends (yaw shifts the whole brow); the vertical search
        // column only has to hit the brow. The data check looks at the centre as output.
        const float ends_x = 0.5f * (bf.inner.x + bf.outer.x) + brow_mid_off[s] * scale;
        const cv::Point2f mid_out((1 - kBrowMidFromEnds) * bf.middle.x + kBrowMidFromEnds * ends_x,
                                  bf.middle.y);
        bool ok = bf.valid;
        if (ok) {
            const cv::Point2f dm = (to_rel(mid_out) - rel0[idx(mid)]) / iod0;
            const cv::Point2f st = brow_held_run[s] >= kMaxHeldSteps
                                           ? cv::Point2f(0, 0)
                                           : (to_rel(mid_out) - rel[idx(mid)]) / iod0;
            ok = plausible(dm, st, brow_lim);
        }
        brow_held_run[s] = ok ? 0 : brow_held_run[s] + 1;
        if (ok) {
            pts[idx(mid)] = mid_out;
            pts[idx(inner)] = bf.inner;
            pts[idx(outer)] = bf.outer;
            for (P p : {mid, inner, outer}) {
                rel[idx(p)] = to_rel(*pts[idx(p)]);
            }
        } else {
            r.held_brows = true;
            for (P p : {mid, inner, outer}) {
                pts[idx(p)] = pred(p);
            }
        }
        const P up = s == 0 ? P::LeftUpperLid : P::RightUpperLid;
        const P lo = s == 0 ? P::LeftLowerLid : P::RightLowerLid;
        const float brow_y = pts[idx(mid)]->y;
        if (open[s]) {
            // Pupil energy near its open value: the upper lid lies in the upper half of the iris
            // band; a lowered brow or a weak pupil lets the search reach further down.
            const float low_reach = pf[s].ratio > 0.8f ? 0.2f : 0.6f;
            const LidFit lf = find_eyelids(
                    g, eye.x, std::max(brow_y + 0.08f * iod, eye.y - 2.2f * pr),
                    eye.y + low_reach * pr - 0.4f * pr, eye.y + 0.3f * pr, eye.y + 2.0f * pr);
            pts[idx(up)] = cv::Point2f(eye.x, lf.upper_y);
            pts[idx(lo)] = cv::Point2f(eye.x, lf.lower_y);
        } else {
            const float y = find_lash_line(g, eye.x, eye.y - pr, eye.y + pr);
            pts[idx(up)] = cv::Point2f(eye.x, y);
            pts[idx(lo)] = cv::Point2f(eye.x, y);
        }
        rel[idx(up)] = to_rel(*pts[idx(up)]);
        rel[idx(lo)] = to_rel(*pts[idx(lo)]);
    }

    // Mouth (4.2): the vertical edge line at the predicted mouth centre gives the lip line, the
    // corners are the ends of the dark line traced from there; corner texture is the fallback.
    const P corner_id[2] = {P::LeftLipCorner, P::RightLipCorner};
    cv::Point2f corner_pred[2];
    for (int s = 0; s < 2; ++s) {
        corner_pred[s] = from_rel(0.5f * (rel0[idx(corner_id[s])] + rel[idx(corner_id[s])]));
    }
    const float mx = 0.5f * (corner_pred[0].x + corner_pred[1].x);
    const cv::Point2f nose_base = pred(P::NoseBase);
    pts[idx(P::NoseBase)] = nose_base;
    const int y0 = static_cast<int>(std::lround(nose_base.y + mouth_y0_off * scale));
    const int len =
            static_cast<int>(std::lround(static_cast<float>(mouth_len) * scale + 0.4f * iod));
    vertical_profile(g, mx, y0, y0 + len, 2, profile);
    // Where the neutral lip line would be now, as a profile index.
    const float line_pred = from_rel(rel0[idx(P::UpperLipInner)]).y - static_cast<float>(y0);
    const float shift = line_pred - mouth_model.lip_line;
    const MouthFit prev_mouth = last_mouth;
    const MouthFit* prev = have_mouth ? &prev_mouth : nullptr;
    MouthFit mf = fit_mouth(profile, mouth_model, shift, prev, 0.5f * iod);
    last_mouth = mf;
    have_mouth = true;
    const int rc = std::max(3, static_cast<int>(std::lround(0.15f * iod * opt.search_scale)));
    float corner_score = 0;
    cv::Point2f corner[2];
    const cv::Point2f line_start(mx,
                                 static_cast<float>(y0) + 0.5f * (mf.upper_inner + mf.lower_inner));
    const float slope = std::tan(eye_angle0 + theta);
    for (int s = 0; s < 2; ++s) {
        const int dir = s == 0 ? 1 : -1;
        const float reach = std::abs(corner_pred[s].x - mx) + 0.3f * iod;
        const LipCornerFit cf =
                find_lip_corner(g, line_start, dir, static_cast<int>(std::lround(reach)), slope,
                                corner_pred[s].x, kCornerPriorTrack * iod, corner_depth[s]);
        if (cf.valid && cf.line_depth > 0.3f * corner_depth[s]) {
            corner[s] = cf.corner;
            corner_score += 0.5f * std::min(1.0f, cf.line_depth / corner_depth[s]);
            continue;
        }
        const TemplateMatch cm = match_template_near(
                g, corner_templ[s], corner_pred[s] - corner_templ_off[s], rc, score_buf);
        corner[s] = cm.score > 0.4f ? cm.top_left + corner_templ_off[s] : corner_pred[s];
        corner_score += 0.5f * std::max(0.0f, cm.score);
    }
    // Head pitch and yaw move the mouth against the nose template; the corners measure where the
    // mouth really is. When the lip line they imply differs from the nose-based prediction, fit
    // the profile again around the corner-based place.
    {
        const float corners_dy =
                0.5f * (corner[0].y + corner[1].y) -
                0.5f * (from_rel(rel0[idx(corner_id[0])]).y + from_rel(rel0[idx(corner_id[1])]).y);
        const float shift2 = shift + kMouthFromCorners * corners_dy;
        if (std::abs(shift2 - shift) > 1.5f) {
            mf = fit_mouth(profile, mouth_model, shift2, prev, 0.5f * iod);
            last_mouth = mf;
        }
    }
    const float width = norm(to_rel(corner[0]) - to_rel(corner[1]));
    const float width0 = norm(rel0[idx(P::LeftLipCorner)] - rel0[idx(P::RightLipCorner)]);
    if (width < 0.6f * width0 || width > 1.6f * width0) {
        r.held_mouth = true;
        corner[0] = pred(corner_id[0]);
        corner[1] = pred(corner_id[1]);
    }
    const float fy = static_cast<float>(y0);
    pts[idx(P::UpperLipOuter)] = cv::Point2f(mx, fy + mf.upper_outer);
    pts[idx(P::UpperLipInner)] = cv::Point2f(mx, fy + mf.upper_inner);
    pts[idx(P::LowerLipInner)] = cv::Point2f(mx, fy + mf.lower_inner);
    pts[idx(P::LowerLipOuter)] = cv::Point2f(mx, fy + mf.lower_outer);
    pts[idx(corner_id[0])] = corner[0];
    pts[idx(corner_id[1])] = corner[1];
    // The chin drops with the jaw, which opens the gap between the inner lips (the jaw carries
    // the lower lip). A closed mouth has no gap, so open_jaw is 0 there; the lower outer contour
    // used before moved with head pitch and its noise, clamped at 0, gave a standing open jaw.
    const float gap = std::max(0.0f, mf.lower_inner - mf.upper_inner) / scale;
    pts[idx(P::Chin)] = from_rel(rel0[idx(P::Chin)] + cv::Point2f(0, gap));
    for (P p : {P::UpperLipOuter, P::UpperLipInner, P::LowerLipInner, P::LowerLipOuter,
                P::LeftLipCorner, P::RightLipCorner}) {
        rel[idx(p)] = to_rel(*pts[idx(p)]);
    }
    r.mouth_shape = to_string(mf.shape);

    const float eye_conf = 0.5f * (std::min(1.0f, std::max(0.0f, pf[0].ratio)) +
                                   std::min(1.0f, std::max(0.0f, pf[1].ratio)));
    r.confidence =
            std::clamp(r.confidence * (0.4f + 0.3f * eye_conf + 0.3f * corner_score), 0.0f, 1.0f);
    if (!open[0] || !open[1]) {
        r.state = TrackState::EyeClosed;
    } else if (held[0] || held[1] || r.held_brows || r.held_mouth) {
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
const InitBoxes& FaceTracker::boxes() const { return impl_->boxes; }

}  // namespace tracker
