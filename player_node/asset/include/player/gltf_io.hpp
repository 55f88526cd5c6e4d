// SPDX-License-Identifier: MIT
// FaceMesh <-> glTF 2.0 (.glb / .gltf) with the MPEG-4 feature point map in the mesh extras.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "player/face_mesh.hpp"

namespace player {

/// Writes `mesh` as one glTF mesh/node/scene: POSITION, NORMAL, TEXCOORD_0 (if uvs), `_PART`
/// (UNSIGNED_BYTE per vertex), uint32 indices, morph targets (POSITION deltas, names in
/// mesh.extras.targetNames) and mesh.extras {"mpeg4_feature_points": {"3.5": vertex, ...},
/// "fapcast_parts": ["Skin", ...]} (schema: docs/player-model.md). Binary when the extension is
/// .glb, else JSON with an embedded buffer. Writes to a temporary name and renames when done;
/// throws fap::InputError when the file cannot be written.
void write_gltf(const FaceMesh& mesh, const std::filesystem::path& path);
/// The bytes write_gltf writes: a .glb when `binary`, else .gltf JSON with the buffer embedded.
[[nodiscard]] std::string format_gltf(const FaceMesh& mesh, bool binary);

/// Reads a .glb/.gltf face. The first mesh whose extras hold "mpeg4_feature_points" is used; its
/// triangle primitives are concatenated (the map indexes that concatenation). Node transforms are
/// ignored: the file must be in metres, MPEG-4/glTF axes (+y up, face toward +z). Throws
/// fap::InputError naming the file for: unreadable/invalid glTF, no mesh with the map, an
/// unknown point id or vertex index out of range, any of the FAPU points missing, or a primitive
/// that is not an indexed or plain triangle list with float positions. Images in the file are
/// not decoded (a face's colours come from its parts or from --texture).
[[nodiscard]] FaceMesh load_gltf(const std::filesystem::path& path);
/// The same from memory: `bytes` are a .glb (they start with "glTF") or .gltf JSON whose buffers
/// are embedded (data: URIs); no file is read. `source` names them in errors.
[[nodiscard]] FaceMesh parse_gltf(std::string_view bytes, const std::string& source);

}  // namespace player
