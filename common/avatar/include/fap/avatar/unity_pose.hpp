// SPDX-License-Identifier: MIT
// Head and eye rotations from FAPs 48-50 / 23-26 as Unity quaternions (left-handed, Y up, the
// avatar facing +Z), what VMC's /VMC/Ext/Bone/Pos carries, and back.
#pragma once

#include "fap/fap_frame.hpp"

namespace fap::avatar {

/// A unit quaternion x, y, z, w (Unity's order on the VMC wire).
struct Quaternion {
    double x = 0, y = 0, z = 0, w = 1;
};

/// The rotation yaw(49) * pitch(48) * roll(50) of the MPEG-4 face axes (as the player's
/// deformer applies it), in Unity's frame: Unity x = -MPEG-4 x (the avatar's own left is -X in
/// Unity, +x in MPEG-4), y and z the same. A reflection, so the quaternion becomes
/// (qx, -qy, -qz, qw). +20 degrees of head_yaw (to the face's own left) is Unity yaw -20.
[[nodiscard]] Quaternion head_rotation(const FapFrame& frame);
/// The left (`left` true: FAPs 23, 25) or right (24, 26) eyeball: yaw * pitch, same frame.
[[nodiscard]] Quaternion eye_rotation(const FapFrame& frame, bool left);

/// The inverse: the FAP values (AU) of a Unity head rotation, {pitch 48, yaw 49, roll 50}.
struct HeadAngles {
    int pitch = 0, yaw = 0, roll = 0;
};
[[nodiscard]] HeadAngles head_angles(const Quaternion& unity);
/// The eyeball's {yaw, pitch} FAP values (AU) of a Unity eye rotation (roll dropped).
struct EyeAngles {
    int yaw = 0, pitch = 0;
};
[[nodiscard]] EyeAngles eye_angles(const Quaternion& unity);

}  // namespace fap::avatar
