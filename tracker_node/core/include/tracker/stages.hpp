// SPDX-License-Identifier: MIT
// The tracking stages of FaceTracker as free functions (nose, pupils, brows, lids, mouth, check).
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string_view>
#include <vector>

namespace tracker {

// ---- Global motion (4.1: the nose mask tracks the whole face) --------------------------------

/// Result of a template search: top-left corner of the best match (sub-pixel) and its score.
struct TemplateMatch {
    cv::Point2f top_left{0, 0};
    float score = -1;  ///< normalised correlation (TM_CCOEFF_NORMED), -1..1; -1 if not searched
};

/// Searches `templ` in `gray` with its top-left within +-radius px of `predicted_top_left`,
/// normalised cross-correlation, parabolic sub-pixel peak. `score_buf` is caller-owned scratch.
/// The window is clipped to the image; returns score -1 when nothing fits.
[[nodiscard]] TemplateMatch match_template_near(const cv::Mat& gray, const cv::Mat& templ,
                                                cv::Point2f predicted_top_left, int radius,
                                                cv::Mat& score_buf);

/// A preference for matches near where the template is expected (top-left corners, image px): a
/// match `radius` px from the nearer of `top_left` and `also_top_left` must correlate `cost`
/// better than one on it (the cost grows with the squared distance).
struct MatchPrior {
    cv::Point2f top_left{0, 0};
    float cost = 0;
    std::optional<cv::Point2f> also_top_left;
};

/// match_template_near with the peak picked as the highest score less the prior's cost there
/// (radius the window's); the score returned is the correlation itself.
[[nodiscard]] TemplateMatch match_template_near(const cv::Mat& gray, const cv::Mat& templ,
                                                cv::Point2f predicted_top_left, int radius,
                                                cv::Mat& score_buf, const MatchPrior& prior);

// ---- Pupils (4.3.1) ---------------------------------------------------------------------------

/// What initialisation learned about one pupil/iris.
struct PupilModel {
    float radius = 4;          ///< iris radius in pixels
    float dark_weight = 0.5f;  ///< weight of darkness against the lateral edge term
    float open_energy = 1;     ///< energy on the neutral (open) eye
};

/// Energy of a dark round pupil/iris centred on integer pixel `c`: the mean brightness step across
/// the left and right arcs of the circle (the parts an eyelid rarely covers, so the value hardly
/// changes when the lid half covers the pupil) plus dark_weight * (local mean - disc mean).
/// Returns a large negative value when the circle leaves the image.
[[nodiscard]] float pupil_energy(const cv::Mat& gray, cv::Point c, const PupilModel& m);

/// pupil_energy for many centres within `centres` on one image, for searches: the arcs' offsets
/// computed once and the disc and surround means from an integral image of the area, so each
/// centre costs 20 samples and 8 lookups instead of ~170 reads. Centres outside `centres` are not
/// allowed.
class PupilEnergyField {
public:
    PupilEnergyField(const cv::Mat& gray, const PupilModel& m, cv::Rect centres);
    [[nodiscard]] float operator()(cv::Point c) const;

private:
    // One bilinear sample of the arcs at a fixed offset from an integer centre: the same
    // fractions for every centre, so they are computed once.
    struct Tap {
        int dx = 0, dy = 0;    // whole-pixel offset of the top-left neighbour
        float fx = 0, fy = 0;  // fractions towards the right and lower neighbours
    };
    [[nodiscard]] float sample(const Tap& t, cv::Point c) const;
    [[nodiscard]] int box_sum(int x, int y, int w, int h) const;

    const cv::Mat& gray_;
    float dark_weight_;
    int reach_;
    int disc_half_;
    std::array<Tap, 10> outer_{}, inner_{};  // the arcs' samples just outside and inside the iris
    cv::Mat sums_;                           // integral image of area_
    cv::Rect area_;
};

struct PupilFit {
    cv::Point2f center{0, 0};
    float energy = 0;
    float ratio = 0;  ///< energy / open_energy: ~1 open, small when closed
};
/// Highest pupil energy within +-radius px of `predicted` (integer grid + parabolic sub-pixel).
[[nodiscard]] PupilFit find_pupil(const cv::Mat& gray, cv::Point2f predicted, int radius,
                                  const PupilModel& m);
/// Learns the radius and the open-eye energy from a pupil box on the neutral frame (4.1): the
/// radius with the best normalised energy near the box centre, within the iris sizes of a face
/// whose inter-ocular distance is `iod` pixels (the pupil boxes' distance).
[[nodiscard]] PupilModel learn_pupil(const cv::Mat& gray, cv::Rect box, float iod,
                                     cv::Point2f* center_out);

// ---- Eyebrows (4.3.2) -------------------------------------------------------------------------

struct BrowFit {
    cv::Point2f inner{0, 0}, middle{0, 0}, outer{0, 0};
    float depth = 0;  ///< darkness of the brow against the skin above and below it (gray levels)
    bool valid = false;
};
/// Where the brow ends are expected (image x), and how far (px) a found end may stray before the
/// prior costs as much as the brow's depth.
struct BrowPrior {
    float inner_x = 0, outer_x = 0;
    float prior_px = 8;
};
/// Vertical search down a column at `x` from `y_top` to `y_bottom` for the brow (the first strong
/// dark band, energy = edge + pixel value), then the darkest smooth path of the ridge is traced
/// towards the nose (`inner_dir` = +1 or -1 in x) and away, up to max_inner/max_outer px (+6). Each
/// end is where the ridge depth drops most sharply, moved outwards while the depth stays above
/// `end_fraction` of the ridge depth; `prior` (optional) pulls the ends towards expected places.
[[nodiscard]] BrowFit find_brow(const cv::Mat& gray, float x, float y_top, float y_bottom,
                                int inner_dir, float max_inner, float max_outer,
                                float end_fraction = 0.5f, const BrowPrior* prior = nullptr);

// ---- Eyelids (4.3.3) --------------------------------------------------------------------------

struct LidFit {
    float upper_y = 0, lower_y = 0;
    float upper_strength = 0, lower_strength = 0;  ///< edge strength, gray levels per pixel
};
/// Strongest bright-above/dark-below edge between `upper_min_y` and `upper_max_y` (the upper lid)
/// and strongest dark-above/bright-below edge between `lower_min_y` and `lower_max_y`, on a
/// 3-column profile at `x`. The caller narrows the ranges from the pupil energy and brow position.
[[nodiscard]] LidFit find_eyelids(const cv::Mat& gray, float x, float upper_min_y,
                                  float upper_max_y, float lower_min_y, float lower_max_y);
/// Darkest row (the lash line of a closed eye) between y0 and y1 at column x.
[[nodiscard]] float find_lash_line(const cv::Mat& gray, float x, float y0, float y1);

// ---- Mouth (4.2) ------------------------------------------------------------------------------

/// Mean gray level along the vertical line at `x` (averaged over 2*half_width+1 columns) from y0 to
/// y1 inclusive, into caller-owned `profile` (index 0 = y0). Rows outside the image repeat the
/// edge.
void vertical_profile(const cv::Mat& gray, float x, int y0, int y1, int half_width,
                      std::vector<float>& profile);

/// An edge crossing the vertical line: position (profile index, sub-pixel) and signed strength
/// (positive = brighter below).
struct Edge {
    float pos = 0;
    float strength = 0;
};
/// All local extrema of the smoothed derivative with |strength| >= min_strength.
void extract_edges(const std::vector<float>& profile, float min_strength, std::vector<Edge>& edges);

/// Mouth shapes of the generic database (Figure 4 of the paper).
enum class MouthShape : std::uint8_t { Closed, Open, OpenTeeth };
[[nodiscard]] std::string_view to_string(MouthShape s);

/// Edge appearance of the neutral (closed) mouth along the line, learned at initialisation.
struct MouthModel {
    float upper_outer = 0;  ///< profile index of the upper outer lip contour (8.1)
    float lip_line = 0;     ///< index of the closed lip line (2.2 = 2.3)
    float lower_outer = 0;  ///< index of the lower outer contour (8.2)
    float upper_sign = -1;  ///< sign of the edge at the upper contour
    float lower_sign = 1;   ///< sign at the lower contour
    float upper_strength = 1, lower_strength = 1, line_depth = 1;
};
/// Learns the model from a neutral profile: the deepest valley between the given index range is
/// the lip line, the strongest edges above/below it within `max_lip` are the outer contours.
/// `line_hint` >= 0 (a profile index, e.g. from find_lip_line) replaces the range by hint +-1.5.
[[nodiscard]] MouthModel learn_mouth(const std::vector<float>& profile, int line_min, int line_max,
                                     int max_lip, float line_hint = -1.0f);

/// The closed lip line near column `x` between rows y_min and y_max: of the rows darker than their
/// surroundings, the one whose darkest smooth path, traced `half_len` px to both sides, is darkest
/// on average. The line between the lips runs across the whole mouth, while the shading of the
/// upper lip or the nose is short or fades; a single profile cannot tell them apart. Returns
/// the image row (sub-pixel), or nullopt when no row qualifies.
[[nodiscard]] std::optional<float> find_lip_line(const cv::Mat& gray, float x, float y_min,
                                                 float y_max, int half_len, float slope = 0.0f);

struct MouthFit {
    MouthShape shape = MouthShape::Closed;
    float upper_outer = 0, upper_inner = 0, lower_inner = 0, lower_outer = 0;  ///< profile index
    float energy = 0;
};
/// Energy of every combination of edges against the shape database; the highest wins. `shift` is
/// the predicted displacement (profile indices) of the neutral lip line this frame, `prev` the
/// last fit (temporal prior), `max_open` the largest plausible opening in indices.
[[nodiscard]] MouthFit fit_mouth(const std::vector<float>& profile, const MouthModel& m,
                                 float shift, const MouthFit* prev, float max_open);

/// The person's closed lips along the mouth profile, learned on a closed frame: the gray levels of
/// the upper lip just above the lip line and of the lower lip and chin just below it. The mouth
/// opening is where these two profiles are found apart: the lips keep their look while the dark
/// line or cavity between them changes with blur, noise, teeth and the opening itself.
struct LipProfiles {
    std::vector<float> upper;  ///< samples line - n .. line - 1
    std::vector<float> lower;  ///< samples line + 1 .. line + n
    float line_depth = 0;      ///< valley depth of the lip line where they were learned
    float line_width = 0;      ///< its width, between where the profile climbs back out of it
    float line_above = 0;      ///< of which above the line
};
/// Samples both profiles around the (sub-pixel) lip line `line` of a closed-mouth profile and
/// measures the line there.
[[nodiscard]] LipProfiles learn_lip_profiles(const std::vector<float>& profile, float line,
                                             int upper_len, int lower_len);
/// Where the two lips are now: `upper_line` is the lip line as the upper lip places it, searched
/// within `upper_range` of `line` (profile indices), `lower_line` as the lower lip places it, from
/// 3 above that to `lower_range` below; sub-pixel, by mean-removed squared differences (gray
/// offsets do not count), with the learned profiles stretched by `scale`.
struct LipOpening {
    float upper_line = 0, lower_line = 0;
};
[[nodiscard]] LipOpening match_lip_profiles(const std::vector<float>& profile, const LipProfiles& m,
                                            float line, float scale, int upper_range,
                                            int lower_range);

/// Follows the dark lip line from `start` in direction `dir` (+1/-1 in x) until its depth falls
/// below `end_fraction` of the depth at the start for two columns; returns the lip corner (at
/// most max_len px). `slope` is the expected dy/dx of the line (head roll), in image axes.
[[nodiscard]] cv::Point2f follow_lip_line(const cv::Mat& gray, cv::Point2f start, int dir,
                                          float max_len, float end_fraction = 0.35f,
                                          float slope = 0.0f);

/// A lip corner found as the end of the dark line between the lips.
struct LipCornerFit {
    cv::Point2f corner{0, 0};
    float line_depth = 0;  ///< mean valley depth of the line just inside the corner (gray levels)
    float step = 0;        ///< depth inside minus depth outside the corner (gray levels)
    bool valid = false;    ///< false when no dark line leads to a corner in the search range
};
/// Finds one lip corner (4.2) in two steps. First the darkest path of the inter-lip line is traced
/// from `start` (a point on the line, usually the mouth centre) in x direction `dir` (+1/-1) for
/// `max_len` columns, by dynamic programming over rows (valley depth = darker than the rows
/// `half_gap` px above and below; 1 px of y per column at most, a cost per y change; `slope` is the
/// expected dy/dx of a straight line, from head roll). Then along that path the corner is the
/// column where the depth steps down most sharply, over windows of `window` columns, with a
/// quadratic prior that pulls towards `predicted_x` (`prior_px` = distance at which the prior
/// costs as much as the neutral line's depth, `ref_depth`; `ref_depth` <= 0 measures it on the
/// path's inner 70 % up to `predicted_x`, as initialisation does). Invalid when the path is too
/// short or the step is not positive.
[[nodiscard]] LipCornerFit find_lip_corner(const cv::Mat& gray, cv::Point2f start, int dir,
                                           int max_len, float slope, float predicted_x,
                                           float prior_px, float ref_depth, int window = 5,
                                           int half_gap = 3);

// ---- Data check (4.3.4) -----------------------------------------------------------------------

/// Plausible movement of a feature against its neutral position, in units of the neutral
/// inter-ocular distance, in the head's frame: x and y ranges, and the largest jump per frame.
struct MotionLimits {
    float min_dx, max_dx, min_dy, max_dy, max_step;
};
/// True when displacement `d` (neutral-relative) and the step from the last accepted value `step`
/// (both in IOD units) are within `lim`.
[[nodiscard]] bool plausible(cv::Point2f d, cv::Point2f step, const MotionLimits& lim);

}  // namespace tracker
