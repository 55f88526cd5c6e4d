// SPDX-License-Identifier: MIT
// FAP rotations <-> Unity quaternions: axis-angle products in the MPEG-4 face axes, then the
// reflection x -> -x that takes them into Unity's left-handed frame.
#include "fap/avatar/unity_pose.hpp"

#include <algorithm>
#include <cmath>

#include "fap/fap_table.hpp"

namespace fap::avatar {
namespace {

constexpr double kRadPerAu = 1e-5;

Quaternion axis_angle(const Vec3& axis, double radians) {
    const double s = std::sin(radians / 2);
    return {axis.x * s, axis.y * s, axis.z * s, std::cos(radians / 2)};
}

Quaternion operator*(const Quaternion& a, const Quaternion& b) {
    return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
            a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

Quaternion fap_rotation(const FapFrame& frame, int fap) {
    return axis_angle(fap_info(fap).direction, frame.value(fap) * kRadPerAu);
}

// Unity's x is the MPEG-4 -x: S R S with S = diag(-1, 1, 1) is the rotation about (ax, -ay, -az)
// by the same angle. The map is its own inverse.
Quaternion reflect_x(const Quaternion& q) { return {q.x, -q.y, -q.z, q.w}; }

Quaternion normalised(Quaternion q) {
    const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    if (!(n > 1e-12) || !std::isfinite(n)) {
        return {};
    }
    return {q.x / n, q.y / n, q.z / n, q.w / n};
}

// R = Ry(yaw) * Rx(pitch) * Rz(roll) of a quaternion in the MPEG-4 axes.
struct Euler {
    double yaw, pitch, roll;
};
Euler yxz(const Quaternion& q) {
    const double r02 = 2 * (q.x * q.z + q.y * q.w);
    const double r22 = 1 - 2 * (q.x * q.x + q.y * q.y);
    const double r12 = 2 * (q.y * q.z - q.x * q.w);
    const double r10 = 2 * (q.x * q.y + q.z * q.w);
    const double r11 = 1 - 2 * (q.x * q.x + q.z * q.z);
    return {std::atan2(r02, r22), std::asin(std::clamp(-r12, -1.0, 1.0)), std::atan2(r10, r11)};
}

int au(double radians) { return static_cast<int>(std::lround(radians / kRadPerAu)); }

}  // namespace

Quaternion head_rotation(const FapFrame& frame) {
    return reflect_x(normalised(fap_rotation(frame, 49) * fap_rotation(frame, 48) *
                                fap_rotation(frame, 50)));
}

Quaternion eye_rotation(const FapFrame& frame, bool left) {
    return reflect_x(
            normalised(fap_rotation(frame, left ? 23 : 24) * fap_rotation(frame, left ? 25 : 26)));
}

HeadAngles head_angles(const Quaternion& unity) {
    const Euler e = yxz(reflect_x(normalised(unity)));
    return {au(e.pitch), au(e.yaw), au(e.roll)};
}

EyeAngles eye_angles(const Quaternion& unity) {
    const Euler e = yxz(reflect_x(normalised(unity)));
    return {au(e.yaw), au(e.pitch)};
}

}  // namespace fap::avatar
