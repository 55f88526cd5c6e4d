// SPDX-License-Identifier: MIT
// The rigid patches (see eye_corners.hpp).
#include "head/eye_corners.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "tracker/stages.hpp"

namespace tracker::detail {
namespace {

// A generic eye (player_node's built-in head): each corner 0.21 of the pupil separation from its
// pupil, along the pupil line.
constexpr float kCornerFromPupil = 0.21f;
// How far (pupil separations) init looks around that guess for the corner's texture.
constexpr float kCornerSearch = 0.07f;
// A corner's patch, in pupil separations: little of the eye (the iris moves in it with a glance)
// and more of the skin beyond the corner; as tall as the lids' ends meeting there. An outer
// corner's patch is the skin alone: the lids' long shallow angle there changes as the eye
// closes or looks down, and its patch slid along the lash line (franck 228-280: 8-15 px).
constexpr float kPatchEyeSide = 0.05f;
constexpr float kPatchSkinSide = 0.17f;
constexpr float kPatchHalfHeight = 0.1f;
// The nose tip's patch: centred this far (pupil separations) above the nose base, half as wide
// and half as tall as these: the tip's shading and the nostrils' tops.
constexpr float kTipAboveBase = 0.15f;
constexpr float kTipHalfWidth = 0.14f;
constexpr float kTipHalfHeight = 0.1f;
// Normalised correlation below which a match is not the point.
constexpr float kMinScore = 0.5f;
// Share of the prediction taken from the last frame's place (the rest from the neutral place
// moved with the nose): follows the head's turn, and cannot drift away for good.
constexpr float kFollowLast = 0.9f;
// A match at the search's edge must correlate this much better than one where the patch is
// expected. In a laugh or a squint the skin beside an eye corner bunches and a second, stronger
// match appears 8-12 px below the corner (franck 3973-4000, 4179-4200, 4470-4510); without a
// cost the patch jumped onto it in one frame and the pose followed (6-12 degrees of pitch). 0.5
// from franck 0-2499 (0.2-1.0 all help there).
constexpr float kJumpCost = 0.5f;

}  // namespace

RigidPatches::RigidPatches(const cv::Mat& work, cv::Point2f left_pupil, cv::Point2f right_pupil,
                           cv::Point2f nose_base) {
    const cv::Point2f along = left_pupil - right_pupil;  // towards the subject's left (image right)
    const float es = std::hypot(along.x, along.y);
    if (!(es > 4)) {
        return;
    }
    const cv::Point2f u = along / es;
    const int eye_side = std::max(2, static_cast<int>(std::lround(kPatchEyeSide * es)));
    const int skin_side = std::max(3, static_cast<int>(std::lround(kPatchSkinSide * es)));
    const int half_h = std::max(3, static_cast<int>(std::lround(kPatchHalfHeight * es)));
    const int reach = std::max(1, static_cast<int>(std::lround(kCornerSearch * es)));
    // The subject's left eye's outer corner is further along u, its inner corner back towards the
    // nose; the right eye's the other way round.
    const std::array<cv::Point2f, kNumEyeCorners> guess = {
            left_pupil + kCornerFromPupil * es * u, left_pupil - kCornerFromPupil * es * u,
            right_pupil + kCornerFromPupil * es * u, right_pupil - kCornerFromPupil * es * u};
    const cv::Rect frame(0, 0, work.cols, work.rows);
    const cv::Mat neutral = work.clone();  // the patches resample it as the face turns
    cv::Mat eig;
    for (std::size_t i = 0; i < kNumEyeCorners; ++i) {
        const cv::Point g(static_cast<int>(std::lround(guess[i].x)),
                          static_cast<int>(std::lround(guess[i].y)));
        const cv::Rect search(g.x - reach - 2, g.y - reach - 2, 2 * reach + 5, 2 * reach + 5);
        if ((search & frame) != search) {
            return;
        }
        // The strongest corner texture (Shi-Tomasi) near the guess: a patch centred on it
        // localises in both directions.
        cv::cornerMinEigenVal(work(search), eig, 3);
        const cv::Rect inner(2, 2, 2 * reach + 1, 2 * reach + 1);
        cv::Point best;
        cv::minMaxLoc(eig(inner), nullptr, nullptr, nullptr, &best);
        const cv::Point c = search.tl() + inner.tl() + best;
        // Image-left of the corner is the skin for the left eye's inner and the right eye's outer
        // corner (guess index 1 and 3: the guess lies on the image left of its pupil).
        const bool skin_left = i == 1 || i == 3;
        const bool outer = i == 0 || i == 3;
        const int eye_part = outer ? 0 : eye_side;
        const int left = skin_left ? skin_side : eye_part;
        const int right = skin_left ? eye_part : skin_side;
        const cv::Rect patch(c.x - left, c.y - half_h, left + right + 1, 2 * half_h + 1);
        if ((patch & frame) != patch) {
            return;
        }
        neutral_[i] = cv::Point2f(static_cast<float>(c.x), static_cast<float>(c.y));
        patch_[i] = NeutralPatch(neutral, patch, neutral_[i]);
    }
    const int hw = std::max(3, static_cast<int>(std::lround(kTipHalfWidth * es)));
    const int hh = std::max(3, static_cast<int>(std::lround(kTipHalfHeight * es)));
    const cv::Point t(static_cast<int>(std::lround(nose_base.x)),
                      static_cast<int>(std::lround(nose_base.y - kTipAboveBase * es)));
    const cv::Rect tip(t.x - hw, t.y - hh, 2 * hw + 1, 2 * hh + 1);
    if ((tip & frame) != tip) {
        return;
    }
    neutral_[kTip] = cv::Point2f(static_cast<float>(t.x), static_cast<float>(t.y));
    patch_[kTip] = NeutralPatch(neutral, tip, neutral_[kTip]);
    last_ = neutral_;
    valid_ = true;
}

RigidPoints RigidPatches::track(const cv::Mat& work, cv::Point2f shift, cv::Point2f from_neutral,
                                int radius, float scale, float roll) {
    RigidPoints out;
    if (!valid_) {
        return out;
    }
    for (std::size_t i = 0; i < kCount; ++i) {
        const cv::Point2f predicted =
                kFollowLast * (last_[i] + shift) + (1 - kFollowLast) * (neutral_[i] + from_neutral);
        const cv::Mat& templ = patch_[i].at(scale, roll);
        const cv::Point2f off = patch_[i].offset();
        // A jump costs unless it stays near the prediction or near the patch's own last match
        // moved by the nose: the prediction alone kept a corner on a wrong pose's guess (cap13
        // turning fast with an inner corner unmatched), its own match alone let it creep off a
        // closing eye's corner frame by frame.
        MatchPrior prior{predicted - off, kJumpCost, std::nullopt};
        if (matched_[i]) {
            prior.also_top_left = *matched_[i] + shift - off;
        }
        const TemplateMatch m =
                match_template_near(work, templ, predicted - off, radius, score_, prior);
        std::optional<cv::Point2f> found;
        if (m.score >= kMinScore) {
            found = m.top_left + off;
        }
        last_[i] = found.value_or(predicted);
        matched_[i] = found;
        if (i == kTip) {
            out.nose_tip = found;
        } else {
            out.corners[i] = found;
        }
    }
    return out;
}

void RigidPatches::follow(const std::array<std::optional<cv::Point2f>, kNumEyeCorners + 1>& posed) {
    for (std::size_t i = 0; i < kCount; ++i) {
        if (posed[i]) {
            last_[i] = *posed[i];
        }
    }
}

void RigidPatches::reset(cv::Point2f shift) {
    for (std::size_t i = 0; i < kCount; ++i) {
        last_[i] = neutral_[i] + shift;
        matched_[i].reset();
    }
}

}  // namespace tracker::detail
