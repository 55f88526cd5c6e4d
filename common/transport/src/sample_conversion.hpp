// SPDX-License-Identifier: MIT
// Conversion between fapcast's C++ types and the idlc-generated C samples (the only place both
// meet).
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "fap/fap_frame.hpp"
#include "fap/transport/face_description.hpp"
#include "fapcast.h"

namespace fap::transport::detail {

/// Number of FAP values carried per sample: FAPs 3..68 (FAP 1/2 travel as their own fields).
inline constexpr int kWireValues = 66;

/// Fills `out` from `frame`; `face_id` must already be valid (validate_face_id).
void to_sample(std::string_view face_id, const FapFrame& frame, fapcast_FapStream& out);
/// The frame in `in`, or nullopt when it breaks the wire format (mask bits beyond FAP 68).
/// Values whose mask bit is clear are returned as 0 (FapFrame's invariant).
[[nodiscard]] std::optional<FapFrame> from_sample(const fapcast_FapStream& in);

/// Checks `description` (face id, display name, FAPU, fps) and throws InputError naming the field.
void validate(const FaceDescription& description);
/// Fills `out` from a validated `description`; `out.neutral` points into `points`, which must
/// outlive `out`'s use.
void to_sample(const FaceDescription& description, fapcast_FaceDescription& out,
               std::vector<fapcast_NeutralPoint>& points);
/// The description in `in`; throws InputError naming the face and field when it is malformed.
[[nodiscard]] FaceDescription from_sample(const fapcast_FaceDescription& in);

/// The face id of a sample of any fapcast topic (all start with the FaceId key).
[[nodiscard]] std::string_view face_id_of(const char (&face_id)[sizeof(fapcast_FaceId)]);

}  // namespace fap::transport::detail
