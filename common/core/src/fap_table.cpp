// SPDX-License-Identifier: MIT
// The FAP table data (mpeg4-fba.md §5, from ISO/IEC 14496-2 as restated by the reference codecs).
#include "fap/fap_table.hpp"

#include <stdexcept>
#include <string>

namespace fap {
namespace {

constexpr Vec3 kNone{0, 0, 0};
constexpr Vec3 kUp{0, 1, 0};
constexpr Vec3 kDown{0, -1, 0};
constexpr Vec3 kLeft{1, 0, 0};  // the face's own left is +x
constexpr Vec3 kRight{-1, 0, 0};
constexpr Vec3 kForward{0, 0, 1};
// Rotation axes (right-handed): +y turns the gaze to the left, +x pitches it down, +z rolls the
// top of the head to the subject's right.
constexpr Vec3 kAxisYawLeft{0, 1, 0};
constexpr Vec3 kAxisPitchDown{1, 0, 0};
constexpr Vec3 kAxisRollRight{0, 0, 1};

using K = FapuKind;
using M = FapMotion;
constexpr bool B = true;   // bidirectional
constexpr bool U = false;  // unidirectional

// clang-format off
constexpr std::array<FapInfo, kNumFaps> kTable{{
    {1, "viseme", K::None, U, M::HighLevel, kNone, 1, "", 1, 14, 14, "viseme: two visemes and a blend"},
    {2, "expression", K::None, U, M::HighLevel, kNone, 1, "", 1, 63, 63, "expression: two expressions with intensities"},
    {3, "open_jaw", K::MNS, U, M::Translation, kDown, 2, "2.1", 4, 1080, 360, "jaw, vertical displacement"},
    {4, "lower_t_midlip", K::MNS, B, M::Translation, kDown, 2, "2.2", 2, 600, 180, "top middle inner lip, vertical"},
    {5, "raise_b_midlip", K::MNS, B, M::Translation, kUp, 2, "2.3", 2, 1860, 600, "bottom middle inner lip, vertical"},
    {6, "stretch_l_cornerlip", K::MW, B, M::Translation, kLeft, 2, "2.4", 2, 600, 180, "left inner lip corner, horizontal"},
    {7, "stretch_r_cornerlip", K::MW, B, M::Translation, kRight, 2, "2.5", 2, 600, 180, "right inner lip corner, horizontal"},
    {8, "lower_t_lip_lm", K::MNS, B, M::Translation, kDown, 2, "2.6", 2, 600, 180, "top inner lip, left midpoint, vertical"},
    {9, "lower_t_lip_rm", K::MNS, B, M::Translation, kDown, 2, "2.7", 2, 600, 180, "top inner lip, right midpoint, vertical"},
    {10, "raise_b_lip_lm", K::MNS, B, M::Translation, kUp, 2, "2.8", 2, 1860, 600, "bottom inner lip, left midpoint, vertical"},
    {11, "raise_b_lip_rm", K::MNS, B, M::Translation, kUp, 2, "2.9", 2, 1860, 600, "bottom inner lip, right midpoint, vertical"},
    {12, "raise_l_cornerlip", K::MNS, B, M::Translation, kUp, 2, "2.4", 2, 600, 180, "left inner lip corner, vertical"},
    {13, "raise_r_cornerlip", K::MNS, B, M::Translation, kUp, 2, "2.5", 2, 600, 180, "right inner lip corner, vertical"},
    {14, "thrust_jaw", K::MNS, U, M::Translation, kForward, 2, "2.1", 1, 600, 180, "jaw, depth"},
    {15, "shift_jaw", K::MW, B, M::Translation, kRight, 2, "2.1", 1, 1080, 360, "jaw, side to side"},
    {16, "push_b_lip", K::MNS, B, M::Translation, kForward, 2, "2.3", 1, 1080, 360, "bottom middle lip, depth"},
    {17, "push_t_lip", K::MNS, B, M::Translation, kForward, 2, "2.2", 1, 1080, 360, "top middle lip, depth"},
    {18, "depress_chin", K::MNS, B, M::Translation, kUp, 2, "2.10", 1, 420, 180, "chin, upward compression"},
    {19, "close_t_l_eyelid", K::IRISD, B, M::Translation, kDown, 3, "3.1", 1, 1080, 600, "top left eyelid, vertical"},
    {20, "close_t_r_eyelid", K::IRISD, B, M::Translation, kDown, 3, "3.2", 1, 1080, 600, "top right eyelid, vertical"},
    {21, "close_b_l_eyelid", K::IRISD, B, M::Translation, kUp, 3, "3.3", 1, 600, 240, "bottom left eyelid, vertical"},
    {22, "close_b_r_eyelid", K::IRISD, B, M::Translation, kUp, 3, "3.4", 1, 600, 240, "bottom right eyelid, vertical"},
    {23, "yaw_l_eyeball", K::AU, B, M::Rotation, kAxisYawLeft, 3, "3.5", 128, 1200, 420, "left eyeball, horizontal rotation"},
    {24, "yaw_r_eyeball", K::AU, B, M::Rotation, kAxisYawLeft, 3, "3.6", 128, 1200, 420, "right eyeball, horizontal rotation"},
    {25, "pitch_l_eyeball", K::AU, B, M::Rotation, kAxisPitchDown, 3, "3.5", 128, 900, 300, "left eyeball, vertical rotation"},
    {26, "pitch_r_eyeball", K::AU, B, M::Rotation, kAxisPitchDown, 3, "3.6", 128, 900, 300, "right eyeball, vertical rotation"},
    {27, "thrust_l_eyeball", K::ES, B, M::Translation, kForward, 3, "3.5", 1, 600, 180, "left eyeball, depth"},
    {28, "thrust_r_eyeball", K::ES, B, M::Translation, kForward, 3, "3.6", 1, 600, 180, "right eyeball, depth"},
    {29, "dilate_l_pupil", K::IRISD, B, M::Dilation, kNone, 3, "3.5", 1, 420, 120, "left pupil, dilation"},
    {30, "dilate_r_pupil", K::IRISD, B, M::Dilation, kNone, 3, "3.6", 1, 420, 120, "right pupil, dilation"},
    {31, "raise_l_i_eyebrow", K::ENS, B, M::Translation, kUp, 4, "4.1", 2, 900, 360, "left inner eyebrow, vertical"},
    {32, "raise_r_i_eyebrow", K::ENS, B, M::Translation, kUp, 4, "4.2", 2, 900, 360, "right inner eyebrow, vertical"},
    {33, "raise_l_m_eyebrow", K::ENS, B, M::Translation, kUp, 4, "4.3", 2, 900, 360, "left middle eyebrow, vertical"},
    {34, "raise_r_m_eyebrow", K::ENS, B, M::Translation, kUp, 4, "4.4", 2, 900, 360, "right middle eyebrow, vertical"},
    {35, "raise_l_o_eyebrow", K::ENS, B, M::Translation, kUp, 4, "4.5", 2, 900, 360, "left outer eyebrow, vertical"},
    {36, "raise_r_o_eyebrow", K::ENS, B, M::Translation, kUp, 4, "4.6", 2, 900, 360, "right outer eyebrow, vertical"},
    {37, "squeeze_l_eyebrow", K::ES, B, M::Translation, kRight, 4, "4.1", 1, 900, 300, "left eyebrow, horizontal"},
    {38, "squeeze_r_eyebrow", K::ES, B, M::Translation, kLeft, 4, "4.2", 1, 900, 300, "right eyebrow, horizontal"},
    {39, "puff_l_cheek", K::ES, B, M::Translation, kLeft, 5, "5.1", 2, 900, 300, "left cheek, horizontal"},
    {40, "puff_r_cheek", K::ES, B, M::Translation, kRight, 5, "5.2", 2, 900, 300, "right cheek, horizontal"},
    {41, "lift_l_cheek", K::ENS, U, M::Translation, kUp, 5, "5.3", 2, 600, 180, "left cheek, vertical"},
    {42, "lift_r_cheek", K::ENS, U, M::Translation, kUp, 5, "5.4", 2, 600, 180, "right cheek, vertical"},
    {43, "shift_tongue_tip", K::MW, B, M::Translation, kRight, 6, "6.1", 1, 1080, 420, "tongue tip, horizontal"},
    {44, "raise_tongue_tip", K::MNS, B, M::Translation, kUp, 6, "6.1", 1, 1080, 420, "tongue tip, vertical"},
    {45, "thrust_tongue_tip", K::MW, B, M::Translation, kForward, 6, "6.1", 1, 1080, 420, "tongue tip, depth"},
    {46, "raise_tongue", K::MNS, B, M::Translation, kUp, 6, "6.2", 1, 1080, 420, "tongue body, vertical"},
    {47, "tongue_roll", K::AU, U, M::Roll, kUp, 6, "6.3", 512, 1080, 420, "tongue rolled into a U shape"},
    {48, "head_pitch", K::AU, B, M::Rotation, kAxisPitchDown, 7, "7.1", 170, 1860, 600, "head pitch, about the top of the spine"},
    {49, "head_yaw", K::AU, B, M::Rotation, kAxisYawLeft, 7, "7.1", 170, 1860, 600, "head yaw"},
    {50, "head_roll", K::AU, B, M::Rotation, kAxisRollRight, 7, "7.1", 170, 1860, 600, "head roll"},
    {51, "lower_t_midlip_o", K::MNS, B, M::Translation, kDown, 8, "8.1", 2, 600, 180, "top middle outer lip, vertical"},
    {52, "raise_b_midlip_o", K::MNS, B, M::Translation, kUp, 8, "8.2", 2, 1860, 600, "bottom middle outer lip, vertical"},
    {53, "stretch_l_cornerlip_o", K::MW, B, M::Translation, kLeft, 8, "8.3", 2, 600, 180, "left outer lip corner, horizontal"},
    {54, "stretch_r_cornerlip_o", K::MW, B, M::Translation, kRight, 8, "8.4", 2, 600, 180, "right outer lip corner, horizontal"},
    {55, "lower_t_lip_lm_o", K::MNS, B, M::Translation, kDown, 8, "8.5", 2, 600, 180, "top outer lip, left midpoint, vertical"},
    {56, "lower_t_lip_rm_o", K::MNS, B, M::Translation, kDown, 8, "8.6", 2, 600, 180, "top outer lip, right midpoint, vertical"},
    {57, "raise_b_lip_lm_o", K::MNS, B, M::Translation, kUp, 8, "8.7", 2, 1860, 600, "bottom outer lip, left midpoint, vertical"},
    {58, "raise_b_lip_rm_o", K::MNS, B, M::Translation, kUp, 8, "8.8", 2, 1860, 600, "bottom outer lip, right midpoint, vertical"},
    {59, "raise_l_cornerlip_o", K::MNS, B, M::Translation, kUp, 8, "8.3", 2, 600, 180, "left outer lip corner, vertical"},
    {60, "raise_r_cornerlip_o", K::MNS, B, M::Translation, kUp, 8, "8.4", 2, 600, 180, "right outer lip corner, vertical"},
    {61, "stretch_l_nose", K::ENS, B, M::Translation, kLeft, 9, "9.1", 1, 540, 120, "left side of the nose, horizontal"},
    {62, "stretch_r_nose", K::ENS, B, M::Translation, kRight, 9, "9.2", 1, 540, 120, "right side of the nose, horizontal"},
    {63, "raise_nose", K::ENS, B, M::Translation, kUp, 9, "9.3", 1, 680, 180, "nose tip, vertical"},
    {64, "bend_nose", K::ENS, B, M::Translation, kRight, 9, "9.3", 1, 900, 180, "nose tip, horizontal"},
    {65, "raise_l_ear", K::ENS, B, M::Translation, kUp, 10, "10.1", 1, 900, 240, "left ear, vertical"},
    {66, "raise_r_ear", K::ENS, B, M::Translation, kUp, 10, "10.2", 1, 900, 240, "right ear, vertical"},
    {67, "pull_l_ear", K::ENS, B, M::Translation, kLeft, 10, "10.3", 1, 900, 300, "left ear, horizontal"},
    {68, "pull_r_ear", K::ENS, B, M::Translation, kRight, 10, "10.4", 1, 900, 300, "right ear, horizontal"},
}};
// clang-format on

// First FAP of each group, and one past the last (the decoder's mask_index, 1-based).
constexpr std::array<int, kNumFapGroups + 1> kGroupStart{1, 3, 19, 31, 39, 43, 48, 51, 61, 65, 69};

constexpr bool table_is_consistent() {
    for (int i = 0; i < kNumFaps; ++i) {
        const FapInfo& f = kTable[static_cast<std::size_t>(i)];
        if (f.number != i + 1) {
            return false;
        }
        if (f.number < kGroupStart[static_cast<std::size_t>(f.group - 1)] ||
            f.number >= kGroupStart[static_cast<std::size_t>(f.group)]) {
            return false;
        }
    }
    return true;
}
static_assert(table_is_consistent(), "FAP rows must be numbered 1..68 and sit in their mask group");

constexpr std::array<std::string_view, kNumVisemes> kVisemes{
        "none", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "ih", "oh", "ou"};
constexpr std::array<std::string_view, kNumExpressions> kExpressions{
        "neutral", "joy", "sadness", "anger", "fear", "disgust", "surprise"};

}  // namespace

std::span<const FapInfo, kNumFaps> fap_table() { return kTable; }

const FapInfo& fap_info(int number) {
    if (number < 1 || number > kNumFaps) {
        throw std::out_of_range("FAP number must be in 1..68, got " + std::to_string(number));
    }
    return kTable[static_cast<std::size_t>(number - 1)];
}

std::optional<int> fap_number(std::string_view name) {
    for (const FapInfo& f : kTable) {
        if (f.name == name) {
            return f.number;
        }
    }
    return std::nullopt;
}

std::pair<int, int> fap_group_range(int group) {
    if (group < 1 || group > kNumFapGroups) {
        throw std::out_of_range("FAP group must be in 1..10, got " + std::to_string(group));
    }
    const auto g = static_cast<std::size_t>(group);
    return {kGroupStart[g - 1], kGroupStart[g] - 1};
}

std::string_view to_string(FapuKind unit) {
    switch (unit) {
        case FapuKind::IRISD:
            return "IRISD";
        case FapuKind::ES:
            return "ES";
        case FapuKind::ENS:
            return "ENS";
        case FapuKind::MNS:
            return "MNS";
        case FapuKind::MW:
            return "MW";
        case FapuKind::AU:
            return "AU";
        case FapuKind::None:
            return "none";
    }
    return "?";
}

std::string_view viseme_name(int select) {
    if (select < 0 || select >= kNumVisemes) {
        throw std::out_of_range("viseme select must be in 0..14, got " + std::to_string(select));
    }
    return kVisemes[static_cast<std::size_t>(select)];
}

std::string_view expression_name(int select) {
    if (select < 0 || select >= kNumExpressions) {
        throw std::out_of_range("expression select must be in 0..6, got " + std::to_string(select));
    }
    return kExpressions[static_cast<std::size_t>(select)];
}

}  // namespace fap
