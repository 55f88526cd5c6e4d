// SPDX-License-Identifier: MIT
// FapFrame/FaceDescription <-> fapcast_* C samples, with the wire-format checks of received data.
#include "sample_conversion.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "dds_entity.hpp"
#include "fap/error.hpp"

namespace fap::transport::detail {
namespace {

constexpr int kLowMaskBits = 64;
constexpr int kFirstWireFap = 3;  // values[0] of the sample is FAP 3

template <std::size_t N>
void copy_bounded(std::string_view text, char (&out)[N]) {
    const std::size_t n = std::min(text.size(), N - 1);
    std::memcpy(out, text.data(), n);
    out[n] = '\0';
}

template <std::size_t N>
std::string_view bounded_view(const char (&text)[N]) {
    return {text, ::strnlen(text, N)};
}

}  // namespace

std::string_view face_id_of(const char (&face_id)[sizeof(fapcast_FaceId)]) {
    return bounded_view(face_id);
}

void to_sample(std::string_view face_id, const FapFrame& frame, fapcast_FapStream& out) {
    copy_bounded(face_id, out.face_id);
    out.frame_number = frame.frame_number;
    out.timestamp_ns = frame.timestamp_ns;
    std::uint64_t lo = 0;
    std::uint8_t hi = 0;
    for (int bit = 0; bit < kNumFaps; ++bit) {
        if (!frame.mask.test(static_cast<std::size_t>(bit))) {
            continue;
        }
        if (bit < kLowMaskBits) {
            lo |= std::uint64_t{1} << bit;
        } else {
            hi = static_cast<std::uint8_t>(hi | (1U << (bit - kLowMaskBits)));
        }
    }
    out.mask_lo = lo;
    out.mask_hi = hi;
    for (int k = 0; k < kWireValues; ++k) {
        out.values[k] = frame.values[static_cast<std::size_t>(k + kFirstWireFap - 1)];
    }
    out.fap1 = {frame.viseme.select1, frame.viseme.select2, frame.viseme.blend, frame.viseme.def};
    out.fap2 = {frame.expression.select1,    frame.expression.intensity1, frame.expression.select2,
                frame.expression.intensity2, frame.expression.init_face,  frame.expression.def};
}

std::optional<FapFrame> from_sample(const fapcast_FapStream& in) {
    constexpr unsigned kHighBits = kNumFaps - kLowMaskBits;
    if ((in.mask_hi >> kHighBits) != 0U) {
        return std::nullopt;
    }
    FapFrame frame;
    frame.frame_number = in.frame_number;
    frame.timestamp_ns = in.timestamp_ns;
    for (int bit = 0; bit < kNumFaps; ++bit) {
        const bool set = bit < kLowMaskBits ? ((in.mask_lo >> bit) & 1U) != 0U
                                            : ((in.mask_hi >> (bit - kLowMaskBits)) & 1U) != 0U;
        frame.mask.set(static_cast<std::size_t>(bit), set);
    }
    for (int k = 0; k < kWireValues; ++k) {
        const auto index = static_cast<std::size_t>(k + kFirstWireFap - 1);
        frame.values[index] = frame.mask.test(index) ? in.values[k] : 0;
    }
    frame.viseme = {in.fap1.select1, in.fap1.select2, in.fap1.blend, in.fap1.viseme_def};
    frame.expression = {in.fap2.select1,    in.fap2.intensity1, in.fap2.select2,
                        in.fap2.intensity2, in.fap2.init_face,  in.fap2.expression_def};
    return frame;
}

void validate(const FaceDescription& d) {
    validate_face_id(d.face_id, "face description face id");
    if (d.display_name.size() > kMaxDisplayNameLength) {
        throw InputError("face '" + d.face_id + "': display name has " +
                         std::to_string(d.display_name.size()) + " bytes, expected at most " +
                         std::to_string(kMaxDisplayNameLength));
    }
    if (d.display_name.find('\0') != std::string::npos) {
        throw InputError("face '" + d.face_id + "': display name contains a NUL byte");
    }
    if (!std::isfinite(d.fps) || d.fps <= 0) {
        throw InputError("face '" + d.face_id + "': fps " + std::to_string(d.fps) +
                         ", expected a finite frame rate > 0");
    }
    try {
        (void)Fapu::from_distances(d.fapu.irisd0, d.fapu.es0, d.fapu.ens0, d.fapu.mns0, d.fapu.mw0);
    } catch (const InputError& e) {
        throw InputError("face '" + d.face_id + "': " + e.what());
    }
}

void to_sample(const FaceDescription& d, fapcast_FaceDescription& out,
               std::vector<fapcast_NeutralPoint>& points) {
    copy_bounded(d.face_id, out.face_id);
    copy_bounded(d.display_name, out.display_name);
    out.irisd0 = d.fapu.irisd0;
    out.es0 = d.fapu.es0;
    out.ens0 = d.fapu.ens0;
    out.mns0 = d.fapu.mns0;
    out.mw0 = d.fapu.mw0;
    out.fps = d.fps;
    points.clear();
    for (const auto& info : feature_points()) {
        if (const auto p = d.neutral.get(info.id)) {
            points.push_back({info.id.group, info.id.index, p->x, p->y, p->z});
        }
    }
    out.neutral._buffer = points.data();
    out.neutral._length = static_cast<std::uint32_t>(points.size());
    out.neutral._maximum = static_cast<std::uint32_t>(points.size());
    out.neutral._release = false;
}

FaceDescription from_sample(const fapcast_FaceDescription& in) {
    FaceDescription d;
    d.face_id = std::string(face_id_of(in.face_id));
    d.display_name = std::string(bounded_view(in.display_name));
    d.fapu = {in.irisd0, in.es0, in.ens0, in.mns0, in.mw0};
    d.fps = in.fps;
    validate(d);
    for (std::uint32_t i = 0; i < in.neutral._length; ++i) {
        const fapcast_NeutralPoint& p = in.neutral._buffer[i];
        const FeaturePointId id{p.fp_group, p.fp_index};
        if (!feature_point_index(id)) {
            throw InputError("face '" + d.face_id + "': neutral point " + id.str() +
                             " is not an MPEG-4 feature point");
        }
        if (d.neutral.has(id)) {
            throw InputError("face '" + d.face_id + "': neutral point " + id.str() +
                             " appears twice");
        }
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
            throw InputError("face '" + d.face_id + "': neutral point " + id.str() +
                             " has a non-finite coordinate");
        }
        d.neutral.set(id, {p.x, p.y, p.z});
    }
    return d;
}

}  // namespace fap::transport::detail
