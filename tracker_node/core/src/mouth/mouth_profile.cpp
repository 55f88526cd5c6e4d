// SPDX-License-Identifier: MIT
// The mouth (4.2): the profile model (lip line, outer and inner lip contours) and the lip corners.
#include <algorithm>
#include <cmath>

#include "face_tracker_state.hpp"

namespace tracker {

namespace {

using detail::idx;
using detail::kSides;
using detail::norm;
using detail::P;

// Lip-corner prior widths in IOD units: init trusts the corner boxes, tracking the prediction.
constexpr float kCornerPriorInit = 0.15f;
constexpr float kCornerPriorTrack = 0.12f;
// Share of the corners' vertical motion (head frame) that moves the predicted lip line.
constexpr float kMouthFromCorners = 0.6f;
// An opening wider than this (IOD) has three lines running to each corner: the upper lip's inner
// edge, the lower's, and the teeth's gap between them. The corner is the outermost of their ends:
// traced from the opening's middle alone the path followed a smile's teeth and ended 6-12 px short
// of the corner (franck 64-76; held out, the laugh at 4100-4240).
constexpr float kOpenForThreeLines = 0.08f;
// The lips' profiles (IOD units): the upper lip above the line, the lower lip with the chin
// under it (long enough that teeth or the cavity cannot pass for it), the upper lip's search
// range about the predicted line and how far the lower lip is searched below it.
constexpr float kUpperLipLen = 0.15f;
constexpr float kLowerLipLen = 0.3f;
constexpr float kUpperLipRange = 0.15f;
constexpr float kLowerLipRange = 0.4f;
// Share of the lower lip-and-chin profile's drop that opens the inner lips: the lower lip
// stretches as the jaw drops (tuned on franck 0-2499 across the range of openings).
constexpr float kLowerLipGain = 0.85f;
// Share of the edge fit's centre in where the inner lips sit (tuned on franck 0-2499, points
// 2.2 and 2.3).
constexpr float kFitCentre = 0.5f;
// The closed line's width at init is the closed mouth's inner-lip gap, but a blurred or noisy
// init frame widens it; at most this (IOD; franck's clean line is 0.030).
constexpr float kMaxClosedGap = 0.03f;
// A lip line fainter than this at init (gray levels, on the normalised face) was blurred away
// (a compressed first frame); the lips are then learned again on the first closed frame whose
// line is kRelearnDepth times as deep and at most kRelearnWidth (IOD) wide.
constexpr float kWeakLipLine = 10.0f;
constexpr float kRelearnDepth = 2.0f;
constexpr float kRelearnWidth = 0.04f;
// An open lower lip is about this thick (IOD; franck's annotated one 0.08-0.10 as it opens) or
// its neutral thickness (a blurred face's lips look thicker: cap13 0.21). Thicker than that by
// more than kThickLipSlack, the lips' profiles took something else for the lower lip's inner edge.
constexpr float kOpenLowerLip = 0.09f;
constexpr float kThickLipSlack = 0.12f;

// Image x direction from the mouth centre to a corner (the subject's left corner is on the
// image right).
int corner_dir(detail::Side s) { return s == detail::kLeft ? 1 : -1; }

// A lip corner lies this far (IOD) beyond the end of the dark line between the lips, where the
// line has thinned out: on franck 0-2499 the line's ends sat 0.025 IOD inside the annotated
// corners on both sides, with either init. The search looks for the line's end where the corner's
// prediction minus this puts it, and the corner is the end plus this, along the lip line.
constexpr float kCornerOutset = 0.015f;
// How far (IOD) an inner lip may lie beyond its outer contour before the data check rejects the
// lips' profiles for the frame (0.02 and 0.05 tried on 0-2499: 0.02 gave the lower gap errors).
constexpr float kInnerBeyondOuter = 0.02f;

cv::Point2f corner_outset(detail::Side s, float iod, float slope = 0.0f) {
    const float dx = static_cast<float>(corner_dir(s)) * kCornerOutset * iod;
    return {dx, slope * dx};
}

}  // namespace

// Profile from just under the nose base to below the mouth box: lip line, lip contours, corners
// and their fallback textures.
void FaceTracker::Impl::learn_mouth(PointArray& pts) {
    const cv::Mat& g = work;
    const cv::Point2f nose_base = *pts[idx(P::NoseBase)];
    const cv::Rect mb = to_work(boxes.mouth);
    const float mcx = detail::center(mb).x;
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
    mouth_model = tracker::learn_mouth(profile, line_min, std::max(line_min, line_max),
                                       std::max(4, static_cast<int>(std::lround(0.2f * iod0))),
                                       line_row ? *line_row - static_cast<float>(y0) : -1.0f);
    float line_y = static_cast<float>(y0) + mouth_model.lip_line;
    const cv::Point2f start(mcx, line_y);
    const float slope = std::tan(eye_angle0);
    // Corners: the end of the dark line between the lips, pulled towards the corner boxes (which
    // the user places on the corners); the old line walk is the fallback.
    const int corner_len = static_cast<int>(std::lround(0.75f * static_cast<float>(mb.width)));
    std::array<cv::Point2f, 2> corner;
    for (const Side s : kSides) {
        corner[s] = follow_lip_line(g, start, corner_dir(s), 0.7f * static_cast<float>(mb.width),
                                    0.35f, slope);
    }
    for (const Side s : kSides) {
        const cv::Rect cb = to_work(s == detail::kLeft ? boxes.left_corner : boxes.right_corner);
        const LipCornerFit cf = find_lip_corner(g, start, corner_dir(s), corner_len, slope,
                                                detail::center(cb).x - corner_outset(s, iod0).x,
                                                kCornerPriorInit * iod0, -1.0f);
        if (cf.valid) {
            corner[s] = cf.corner + corner_outset(s, iod0, slope);
        }
        corners[s].line_depth = cf.valid ? std::max(2.0f, cf.line_depth) : mouth_model.line_depth;
        pts[idx(detail::corner_id(s))] = corner[s];
    }
    const float mx = 0.5f * (corner[0].x + corner[1].x);
    // track() reads the profile midway between the corners; learning it at the box centre (a few
    // px off on auto_init boxes) gave a model of a different profile, and the first tracked frame
    // then read a closed mouth as open.
    if (std::abs(mx - mcx) > 0.5f) {
        vertical_profile(g, mx, y0, y1, 2, profile);
        const float hint = line_y + slope * (mx - mcx);
        const std::optional<float> row2 = find_lip_line(
                g, mx, hint - 2.0f, hint + 2.0f, static_cast<int>(std::lround(0.3f * iod0)), slope);
        mouth_model = tracker::learn_mouth(profile, line_min, std::max(line_min, line_max),
                                           std::max(4, static_cast<int>(std::lround(0.2f * iod0))),
                                           (row2 ? *row2 : hint) - static_cast<float>(y0));
    }
    line_y = static_cast<float>(y0) + mouth_model.lip_line;
    lips = learn_lip_profiles(profile, mouth_model.lip_line,
                              std::max(3, static_cast<int>(std::lround(kUpperLipLen * iod0))),
                              std::max(5, static_cast<int>(std::lround(kLowerLipLen * iod0))));
    relearn_lips = lips.line_depth < kWeakLipLine;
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
    closed_gap = std::clamp(lips.line_width, 0.0f, kMaxClosedGap * iod0);
    closed_above = lips.line_width > 0 ? lips.line_above * closed_gap / lips.line_width : 0.0f;

    const int cw = std::max(7, static_cast<int>(std::lround(0.32f * iod0))) | 1;
    const int ch = std::max(5, static_cast<int>(std::lround(0.22f * iod0))) | 1;
    for (const Side s : kSides) {
        const cv::Point2f c = corner[s];
        // The patch sits mostly inside the mouth so the corner's own texture dominates.
        const int dx = s == detail::kLeft ? -cw * 2 / 3 : -cw / 3;
        cv::Rect patch(static_cast<int>(std::lround(c.x)) + dx,
                       static_cast<int>(std::lround(c.y)) - ch / 2, cw, ch);
        patch &= cv::Rect(0, 0, g.cols, g.rows);
        corners[s].templ = g(patch).clone();
        corners[s].templ_off =
                c - cv::Point2f(static_cast<float>(patch.x), static_cast<float>(patch.y));
    }
}

// The vertical edge line at the predicted mouth centre gives the lip line, the corners are the
// ends of the dark line traced from there; corner texture is the fallback.
float FaceTracker::Impl::measure_mouth(float iod, PointArray& pts, TrackResult& r) {
    const cv::Mat& g = work;
    std::array<cv::Point2f, 2> corner_pred;
    for (const Side s : kSides) {
        const P c = detail::corner_id(s);
        corner_pred[s] = from_rel(0.5f * (rel0[idx(c)] + rel[idx(c)]));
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
    std::array<cv::Point2f, 2> corner;
    // The corners are traced from the opening's middle (and, open, from both inner lips).
    const float line_mid = static_cast<float>(y0) + 0.5f * (mf.upper_inner + mf.lower_inner);
    const float slope = std::tan(eye_angle0 + theta);
    for (const Side s : kSides) {
        const detail::CornerModel& model = corners[s];
        const float reach = std::abs(corner_pred[s].x - mx) + 0.3f * iod;
        const auto corner_from = [&](float y) {
            return find_lip_corner(g, cv::Point2f(mx, y), corner_dir(s),
                                   static_cast<int>(std::lround(reach)), slope,
                                   corner_pred[s].x - corner_outset(s, iod).x,
                                   kCornerPriorTrack * iod, model.line_depth);
        };
        const auto found = [&](const LipCornerFit& f) {
            return f.valid && f.line_depth > 0.3f * model.line_depth;
        };
        LipCornerFit cf = corner_from(line_mid);
        if (mf.lower_inner - mf.upper_inner > kOpenForThreeLines * iod) {
            const auto dir = static_cast<float>(corner_dir(s));
            for (const float lip : {mf.upper_inner, mf.lower_inner}) {
                const LipCornerFit edge = corner_from(static_cast<float>(y0) + lip);
                if (found(edge) && (!found(cf) || (edge.corner.x - cf.corner.x) * dir > 0)) {
                    cf = edge;
                }
            }
        }
        if (found(cf)) {
            corner[s] = cf.corner + corner_outset(s, iod, slope);
            corner_score += 0.5f * std::min(1.0f, cf.line_depth / model.line_depth);
            continue;
        }
        const TemplateMatch cm = match_template_near(
                g, model.templ, corner_pred[s] - model.templ_off, rc, score_buf);
        corner[s] = cm.score > 0.4f ? cm.top_left + model.templ_off : corner_pred[s];
        corner_score += 0.5f * std::max(0.0f, cm.score);
    }
    const P left = detail::corner_id(detail::kLeft);
    const P right = detail::corner_id(detail::kRight);
    // Head pitch and yaw move the mouth against the nose template; the corners measure where the
    // mouth really is. When the lip line they imply differs from the nose-based prediction, fit
    // the profile again around the corner-based place.
    {
        const float corners_dy =
                0.5f * (corner[0].y + corner[1].y) -
                0.5f * (from_rel(rel0[idx(left)]).y + from_rel(rel0[idx(right)]).y);
        const float shift2 = shift + kMouthFromCorners * corners_dy;
        if (std::abs(shift2 - shift) > 1.5f) {
            mf = fit_mouth(profile, mouth_model, shift2, prev, 0.5f * iod);
            last_mouth = mf;
        }
    }
    const float width = norm(to_rel(corner[0]) - to_rel(corner[1]));
    const float width0 = norm(rel0[idx(left)] - rel0[idx(right)]);
    if (width < 0.6f * width0 || width > 1.6f * width0) {
        r.held_mouth = true;
        corner[0] = pred(left);
        corner[1] = pred(right);
    }
    // The inner lips from where the two lips' own profiles are found: the edge fit's inner
    // contours are where the dark line between the lips ends, and blur, noise, teeth and a wide
    // cavity move those (its closed line read 0.026 IOD too wide, wide openings 0.03 too narrow).
    const MouthFit fit = mf;
    {
        const LipOpening o = match_lip_profiles(
                profile, lips, mouth_model.lip_line + shift, scale,
                std::max(1, static_cast<int>(std::lround(kUpperLipRange * iod))),
                std::max(1, static_cast<int>(std::lround(kLowerLipRange * iod))));
        // The closed mouth's inner lips are the edges of its line: on the init frame (rebase) where
        // the edge fit puts them, so the neutral, and a clone made from it, stay as they were.
        if (measuring_neutral && fit.shape == MouthShape::Closed) {
            const float line_w = fit.lower_inner - fit.upper_inner;
            closed_open = (o.lower_line - o.upper_line) / scale;
            closed_gap = std::clamp(line_w / scale, 0.0f, kMaxClosedGap * iod0);
            closed_above = line_w > 0 ? std::clamp(o.upper_line - fit.upper_inner, 0.0f, line_w) *
                                                closed_gap / line_w
                                      : 0.0f;
        }
        const float g0 = closed_gap * scale;
        mf.upper_inner = o.upper_line - closed_above * scale;
        mf.lower_inner =
                mf.upper_inner + std::max(0.0f, g0 + kLowerLipGain * (o.lower_line - o.upper_line -
                                                                      closed_open * scale));
        // Where the opening sits: half the edge fit's centre. The upper lip's profile alone put
        // both inner lips about 1.4 px high on an open mouth (franck 0-2499), the edge fit is
        // right on average but jumps between hypotheses. On the init frame both agree.
        const float gap = mf.lower_inner - mf.upper_inner;
        const float centre = (1 - kFitCentre) * (mf.upper_inner + 0.5f * gap) +
                             kFitCentre * 0.5f * (fit.upper_inner + fit.lower_inner);
        mf.upper_inner = centre - 0.5f * gap;
        mf.lower_inner = centre + 0.5f * gap;
        // The data check: inner lips beyond the outer contours are no mouth. The lips' profiles
        // then matched something else (a turned, downcast face's shadows); the edge fit's own
        // inner contours, which lie inside its outer ones, stand instead.
        const float slack = kInnerBeyondOuter * iod;
        if (mf.lower_inner > mf.lower_outer + slack || mf.upper_inner < mf.upper_outer - slack) {
            mf.upper_inner = fit.upper_inner;
            mf.lower_inner = fit.lower_inner;
        }
        if (measuring_neutral) {
            lower_lip0 = std::max(0.0f, fit.lower_outer - mf.lower_inner) / scale;
        }
        // The data check's other side: an open mouth's lower lip far thicker than a lip. On a wide
        // opening the profiles can take the tongue's upper edge for its inner edge (cap13 395-415:
        // 0.38 IOD, the avatar's mouth a third as open). The edge fit's outer contour is the lower
        // lip's bottom; the inner edge is a lip's thickness above it. Only on a mouth read open: a
        // closed one's outer contour on a pitched-down face's chin shadow opened the clone's mouth
        // (closed loop at 360x288, open_jaw r 0.86 -> 0.66).
        const float lip = std::max(lower_lip0 * scale, kOpenLowerLip * iod);
        if (mf.lower_inner - mf.upper_inner > kOpenForThreeLines * iod &&
            fit.lower_outer - mf.lower_inner > lip + kThickLipSlack * iod) {
            mf.lower_inner = fit.lower_outer - lip;
        }
    }
    // A faint line at init: learn the lips again on a clearly closed frame.
    if (relearn_lips && fit.shape == MouthShape::Closed &&
        fit.lower_inner - fit.upper_inner < kRelearnWidth * iod) {
        const LipProfiles again = learn_lip_profiles(
                profile, 0.5f * (fit.upper_inner + fit.lower_inner),
                static_cast<int>(lips.upper.size()), static_cast<int>(lips.lower.size()));
        if (again.line_depth > kRelearnDepth * lips.line_depth) {
            lips = again;
        }
    }
    const float fy = static_cast<float>(y0);
    pts[idx(P::UpperLipOuter)] = cv::Point2f(mx, fy + mf.upper_outer);
    pts[idx(P::UpperLipInner)] = cv::Point2f(mx, fy + mf.upper_inner);
    pts[idx(P::LowerLipInner)] = cv::Point2f(mx, fy + mf.lower_inner);
    pts[idx(P::LowerLipOuter)] = cv::Point2f(mx, fy + mf.lower_outer);
    pts[idx(left)] = corner[0];
    pts[idx(right)] = corner[1];
    // The chin drops with the jaw, which opens the gap between the inner lips (the jaw carries
    // the lower lip). A closed mouth has no gap, so open_jaw is 0 there; the lower outer contour
    // used before moved with head pitch and its noise, clamped at 0, gave a standing open jaw.
    const float gap = std::max(0.0f, mf.lower_inner - mf.upper_inner) / scale;
    pts[idx(P::Chin)] = from_rel(rel0[idx(P::Chin)] + cv::Point2f(0, gap));
    for (P p :
         {P::UpperLipOuter, P::UpperLipInner, P::LowerLipInner, P::LowerLipOuter, left, right}) {
        rel[idx(p)] = to_rel(*pts[idx(p)]);
    }
    r.mouth_shape = to_string(mf.shape);
    return corner_score;
}

}  // namespace tracker
