// SPDX-License-Identifier: MIT
// glTF 2.0 reader/writer for FaceMesh (tinygltf), with the fapcast feature point / part schema.
#include "player/gltf_io.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/fapu.hpp"

namespace player {
namespace {

constexpr const char* kFpKey = "mpeg4_feature_points";
constexpr const char* kPartsKey = "fapcast_parts";
constexpr const char* kPartAttr = "_PART";
constexpr const char* kDetailAttr = "_DETAIL";  // FaceMesh::detail (hair, brow fields), VEC2

bool ends_with_glb(const std::filesystem::path& p) {
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext == ".glb";
}

/// Appends `bytes` to the single buffer as a new bufferView (4-byte aligned); returns its index.
int add_view(tinygltf::Model& model, const void* bytes, std::size_t size, int target) {
    auto& buf = model.buffers[0].data;
    while (buf.size() % 4 != 0) {
        buf.push_back(0);
    }
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.size();
    view.byteLength = size;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(bytes);
    buf.insert(buf.end(), p, p + size);
    model.bufferViews.push_back(view);
    return static_cast<int>(model.bufferViews.size() - 1);
}

int add_accessor(tinygltf::Model& model, int view, int component, int type, std::size_t count,
                 const std::vector<float>* minmax_src = nullptr) {
    tinygltf::Accessor acc;
    acc.bufferView = view;
    acc.componentType = component;
    acc.type = type;
    acc.count = count;
    if (minmax_src != nullptr && !minmax_src->empty()) {
        acc.minValues.assign(3, std::numeric_limits<double>::max());
        acc.maxValues.assign(3, std::numeric_limits<double>::lowest());
        for (std::size_t i = 0; i < minmax_src->size(); ++i) {
            acc.minValues[i % 3] = std::min(acc.minValues[i % 3], double((*minmax_src)[i]));
            acc.maxValues[i % 3] = std::max(acc.maxValues[i % 3], double((*minmax_src)[i]));
        }
    }
    model.accessors.push_back(acc);
    return static_cast<int>(model.accessors.size() - 1);
}

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
    throw fap::InputError("glTF '" + path.string() + "': " + what);
}

// What a face model may hold in all, checked from the accessors' counts before anything is read,
// so that a file of a few hundred bytes (accessors without a buffer read as zeros) cannot make the
// player allocate gigabytes. The default head has about 7k vertices and 12.5k triangles.
constexpr std::size_t kMaxVertices = 1U << 20;        // every primitive together
constexpr std::size_t kMaxIndices = 3U << 22;         // 4M triangles
constexpr std::size_t kMaxTargetVertices = 1U << 24;  // morph targets x vertices

/// `v` as an index below `limit`; nullopt for NaN, a fraction, a negative or a too large value
/// (which a cast to an integer would make undefined).
std::optional<std::size_t> whole_below(double v, std::size_t limit) {
    if (!(v >= 0 && v < static_cast<double>(limit)) || v != std::floor(v)) {
        return std::nullopt;
    }
    return static_cast<std::size_t>(v);
}

std::string number(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
}

const tinygltf::Accessor& accessor_at(const tinygltf::Model& model, int index,
                                      const std::filesystem::path& path, const std::string& what) {
    if (index < 0 || index >= static_cast<int>(model.accessors.size())) {
        fail(path, what + ": accessor " + std::to_string(index) + " does not exist");
    }
    return model.accessors[static_cast<std::size_t>(index)];
}

/// Reads accessor `index` as `ncomp` doubles per element (any numeric component type, strided,
/// normalised integers not rescaled).
std::vector<double> read_accessor(const tinygltf::Model& model, int index, int ncomp,
                                  const std::filesystem::path& path, const std::string& what) {
    const auto& acc = accessor_at(model, index, path, what);
    if (tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc.type)) != ncomp) {
        fail(path, what + ": expected " + std::to_string(ncomp) + " components per element");
    }
    // Nothing is allocated before the count is known to be backed by data (or, for an accessor
    // without a view, to be a face's size): a count of 2e9 is an error, not std::bad_alloc.
    constexpr std::size_t kMaxElements = 1U << 24;
    if (acc.count > kMaxElements) {
        fail(path, what + ": accessor count " + std::to_string(acc.count) + " is beyond the " +
                           std::to_string(kMaxElements) + " elements a face model may have");
    }
    if (acc.bufferView < 0) {
        // All zeros (sparse accessors without a base view are not used here).
        return std::vector<double>(acc.count * static_cast<std::size_t>(ncomp), 0.0);
    }
    if (acc.sparse.isSparse) {
        fail(path, what + ": sparse accessors are not supported");
    }
    if (static_cast<std::size_t>(acc.bufferView) >= model.bufferViews.size()) {
        fail(path, what + ": buffer view " + std::to_string(acc.bufferView) + " does not exist");
    }
    const auto& view = model.bufferViews[static_cast<std::size_t>(acc.bufferView)];
    if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size()) {
        fail(path, what + ": buffer " + std::to_string(view.buffer) + " does not exist");
    }
    const auto& buf = model.buffers[static_cast<std::size_t>(view.buffer)].data;
    const int csize =
            tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(acc.componentType));
    if (csize <= 0) {
        fail(path, what + ": unknown component type " + std::to_string(acc.componentType));
    }
    const std::size_t stride =
            view.byteStride != 0 ? view.byteStride : static_cast<std::size_t>(csize * ncomp);
    const std::size_t base = view.byteOffset + acc.byteOffset;
    if (acc.count > 0 &&
        base + stride * (acc.count - 1) + static_cast<std::size_t>(csize * ncomp) > buf.size()) {
        fail(path, what + ": accessor runs past the end of its buffer");
    }
    std::vector<double> out(acc.count * static_cast<std::size_t>(ncomp), 0.0);
    for (std::size_t i = 0; i < acc.count; ++i) {
        for (int c = 0; c < ncomp; ++c) {
            const unsigned char* p =
                    buf.data() + base + i * stride + static_cast<std::size_t>(c * csize);
            double v = 0;
            switch (acc.componentType) {
                case TINYGLTF_COMPONENT_TYPE_FLOAT: {
                    float f;
                    std::memcpy(&f, p, 4);
                    v = f;
                    break;
                }
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                    v = *p;
                    break;
                case TINYGLTF_COMPONENT_TYPE_BYTE:
                    v = static_cast<signed char>(*p);
                    break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                    std::uint16_t s;
                    std::memcpy(&s, p, 2);
                    v = s;
                    break;
                }
                case TINYGLTF_COMPONENT_TYPE_SHORT: {
                    std::int16_t s;
                    std::memcpy(&s, p, 2);
                    v = s;
                    break;
                }
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
                    std::uint32_t s;
                    std::memcpy(&s, p, 4);
                    v = s;
                    break;
                }
                default:
                    fail(path, what + ": unsupported component type");
            }
            out[i * static_cast<std::size_t>(ncomp) + static_cast<std::size_t>(c)] = v;
        }
    }
    return out;
}

/// read_accessor for a per-vertex attribute: one element per vertex of the primitive, or an
/// error (a shorter array would be read past its end by the deformer and renderer).
std::vector<double> read_vertex_attribute(const tinygltf::Model& model, int index, int ncomp,
                                          std::size_t vertices, const std::filesystem::path& path,
                                          const std::string& what) {
    auto values = read_accessor(model, index, ncomp, path, what);
    if (values.size() != vertices * static_cast<std::size_t>(ncomp)) {
        fail(path, what + ": " + std::to_string(values.size() / static_cast<std::size_t>(ncomp)) +
                           " elements, expected one per vertex (" + std::to_string(vertices) +
                           ", as POSITION)");
    }
    return values;
}

}  // namespace

std::string format_gltf(const FaceMesh& mesh, bool binary) {
    const std::size_t nv = mesh.vertex_count();
    FAP_REQUIRE(mesh.positions.size() == nv * 3 && mesh.parts.size() == nv,
                "FaceMesh sizes disagree: positions " << mesh.positions.size() << ", parts "
                                                      << mesh.parts.size());
    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = "fapcast player_asset";
    model.buffers.emplace_back();

    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    const int pos_view = add_view(model, mesh.positions.data(), mesh.positions.size() * 4,
                                  TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["POSITION"] = add_accessor(model, pos_view, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                               TINYGLTF_TYPE_VEC3, nv, &mesh.positions);
    if (mesh.normals.size() == nv * 3) {
        const int v = add_view(model, mesh.normals.data(), mesh.normals.size() * 4,
                               TINYGLTF_TARGET_ARRAY_BUFFER);
        prim.attributes["NORMAL"] =
                add_accessor(model, v, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
    }
    if (mesh.uvs.size() == nv * 2) {
        const int v =
                add_view(model, mesh.uvs.data(), mesh.uvs.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
        prim.attributes["TEXCOORD_0"] =
                add_accessor(model, v, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, nv);
    }
    if (mesh.detail.size() == nv * 2) {
        const int v = add_view(model, mesh.detail.data(), mesh.detail.size() * 4,
                               TINYGLTF_TARGET_ARRAY_BUFFER);
        prim.attributes[kDetailAttr] =
                add_accessor(model, v, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, nv);
    }
    {
        // glTF wants every vertex attribute element 4-byte aligned: one byte, then 3 of padding
        // (byteStride 4).
        std::vector<std::uint8_t> parts(nv * 4, 0);
        for (std::size_t i = 0; i < nv; ++i) {
            parts[i * 4] = static_cast<std::uint8_t>(mesh.parts[i]);
        }
        const int v = add_view(model, parts.data(), parts.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
        model.bufferViews[static_cast<std::size_t>(v)].byteStride = 4;
        prim.attributes[kPartAttr] = add_accessor(model, v, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                                  TINYGLTF_TYPE_SCALAR, nv);
    }
    const int idx_view = add_view(model, mesh.indices.data(), mesh.indices.size() * 4,
                                  TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    prim.indices = add_accessor(model, idx_view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                TINYGLTF_TYPE_SCALAR, mesh.indices.size());
    tinygltf::Value::Array names;
    tinygltf::Mesh gmesh;
    for (const auto& mt : mesh.morph_targets) {
        FAP_REQUIRE(mt.deltas.size() == nv * 3,
                    "morph target '" << mt.name << "' has " << mt.deltas.size() << " floats");
        const int v = add_view(model, mt.deltas.data(), mt.deltas.size() * 4,
                               TINYGLTF_TARGET_ARRAY_BUFFER);
        prim.targets.push_back({{"POSITION", add_accessor(model, v, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                          TINYGLTF_TYPE_VEC3, nv, &mt.deltas)}});
        names.emplace_back(mt.name);
        gmesh.weights.push_back(0.0);
    }
    gmesh.name = "fapcast_face";
    gmesh.primitives.push_back(prim);

    tinygltf::Value::Object fps;
    const auto infos = fap::feature_points();
    for (std::size_t i = 0; i < infos.size(); ++i) {
        if (mesh.feature_vertex[i] >= 0) {
            fps[infos[i].id.str()] = tinygltf::Value(static_cast<int>(mesh.feature_vertex[i]));
        }
    }
    tinygltf::Value::Array part_names;
    for (int p = 0; p < kNumParts; ++p) {
        part_names.emplace_back(std::string(part_name(static_cast<Part>(p))));
    }
    tinygltf::Value::Object extras;
    extras[kFpKey] = tinygltf::Value(std::move(fps));
    extras[kPartsKey] = tinygltf::Value(std::move(part_names));
    if (!names.empty()) {
        extras["targetNames"] = tinygltf::Value(std::move(names));
    }
    gmesh.extras = tinygltf::Value(std::move(extras));
    model.meshes.push_back(gmesh);
    tinygltf::Node node;
    node.mesh = 0;
    node.name = "fapcast_face";
    model.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes.push_back(0);
    model.scenes.push_back(scene);
    model.defaultScene = 0;

    std::ostringstream bytes;
    tinygltf::TinyGLTF writer;
    FAP_REQUIRE(writer.WriteGltfSceneToStream(&model, bytes, !binary, binary),
                "tinygltf could not serialise a model built in memory");
    return bytes.str();
}

void write_gltf(const FaceMesh& mesh, const std::filesystem::path& path) {
    // Serialised in memory (buffers embedded), then written through AtomicFile, which checks
    // every write: tinygltf's own file writer ignores a full disk.
    fap::write_file_atomically(path, format_gltf(mesh, ends_with_glb(path)));
}

namespace {

// fapcast takes no colours from a glTF: its images are left undecoded.
bool skip_image(tinygltf::Image* /*image*/, const int /*index*/, std::string* /*err*/,
                std::string* /*warn*/, int /*req_width*/, int /*req_height*/,
                const unsigned char* /*bytes*/, int /*size*/, void* /*user*/) {
    return true;
}

void skip_images(tinygltf::TinyGLTF& loader) { loader.SetImageLoader(&skip_image, nullptr); }

// A model read from memory names no files: a buffer outside it is an error, never a read. Every
// name "exists", so that tinygltf asks read_no_file, whose message says why it is refused.
bool any_file_exists(const std::string& /*path*/, void* /*user*/) { return true; }
std::string same_path(const std::string& path, void* /*user*/) { return path; }
bool read_no_file(std::vector<unsigned char>* /*out*/, std::string* err, const std::string& path,
                  void* /*user*/) {
    if (err != nullptr) {
        *err += "'" + path + "' is outside the bytes given (external files are not read)";
    }
    return false;
}
bool write_no_file(std::string* /*err*/, const std::string& /*path*/,
                   const std::vector<unsigned char>& /*bytes*/, void* /*user*/) {
    return false;
}

FaceMesh face_from_model(const tinygltf::Model& model, const std::filesystem::path& path) {
    const tinygltf::Mesh* gm = nullptr;
    for (const auto& m : model.meshes) {
        if (m.extras.IsObject() && m.extras.Has(kFpKey)) {
            gm = &m;
            break;
        }
    }
    if (gm == nullptr) {
        fail(path, std::string("no mesh carries the feature point map: expected mesh.extras.") +
                           kFpKey +
                           " = {\"3.5\": vertex_index, ...} with at least the FAPU points "
                           "3.1 3.3 3.5 3.6 9.15 2.2 8.3 8.4 (see docs/player-model.md)");
    }
    FaceMesh mesh;
    std::vector<std::string> target_names;
    if (gm->extras.Has("targetNames") && gm->extras.Get("targetNames").IsArray()) {
        const auto& arr = gm->extras.Get("targetNames");
        for (std::size_t i = 0; i < arr.ArrayLen(); ++i) {
            target_names.push_back(arr.Get(static_cast<int>(i)).IsString()
                                           ? arr.Get(static_cast<int>(i)).Get<std::string>()
                                           : std::string());
        }
    }
    // The part table in the file maps its _PART values to names (files from other tools may
    // number parts differently); without it the values are fapcast's own Part numbers.
    std::vector<Part> part_map;
    if (gm->extras.Has(kPartsKey) && gm->extras.Get(kPartsKey).IsArray()) {
        const auto& arr = gm->extras.Get(kPartsKey);
        for (std::size_t i = 0; i < arr.ArrayLen(); ++i) {
            const auto& v = arr.Get(static_cast<int>(i));
            const auto part = v.IsString() ? parse_part(v.Get<std::string>()) : std::nullopt;
            if (!part) {
                fail(path, std::string(kPartsKey) + "[" + std::to_string(i) +
                                   "] is not a known part name (Skin, Lips, ...)");
            }
            part_map.push_back(*part);
        }
    }
    for (std::size_t pi = 0; pi < gm->primitives.size(); ++pi) {
        const auto& prim = gm->primitives[pi];
        const std::string where = "mesh '" + gm->name + "' primitive " + std::to_string(pi);
        if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) {
            fail(path, where + ": mode " + std::to_string(prim.mode) + ", expected triangles (4)");
        }
        const auto pos_it = prim.attributes.find("POSITION");
        if (pos_it == prim.attributes.end()) {
            fail(path, where + ": no POSITION attribute");
        }
        if (accessor_at(model, pos_it->second, path, where + " POSITION").componentType !=
            TINYGLTF_COMPONENT_TYPE_FLOAT) {
            fail(path, where + ": POSITION must be float");
        }
        const std::size_t vertices =
                mesh.vertex_count() + accessor_at(model, pos_it->second, path, where).count;
        if (vertices > kMaxVertices) {
            fail(path, where + ": " + std::to_string(vertices) + " vertices in all, beyond the " +
                               std::to_string(kMaxVertices) + " a face model may have");
        }
        const std::size_t targets = std::max(mesh.morph_targets.size(), prim.targets.size());
        if (targets * vertices > kMaxTargetVertices) {
            fail(path, where + ": " + std::to_string(targets) + " morph targets of " +
                               std::to_string(vertices) + " vertices, beyond the " +
                               std::to_string(kMaxTargetVertices) +
                               " target vertices a face model may have");
        }
        const auto pos = read_accessor(model, pos_it->second, 3, path, where + " POSITION");
        const std::size_t base = mesh.vertex_count();
        const std::size_t nv = pos.size() / 3;
        for (const double v : pos) {
            mesh.positions.push_back(static_cast<float>(v));
        }
        if (const auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
            for (const double v :
                 read_vertex_attribute(model, it->second, 3, nv, path, where + " NORMAL")) {
                mesh.normals.push_back(static_cast<float>(v));
            }
        } else {
            mesh.normals.resize(mesh.positions.size(), 0.0f);
        }
        if (const auto it = prim.attributes.find("TEXCOORD_0"); it != prim.attributes.end()) {
            mesh.uvs.resize(base * 2, 0.0f);
            for (const double v :
                 read_vertex_attribute(model, it->second, 2, nv, path, where + " TEXCOORD_0")) {
                mesh.uvs.push_back(static_cast<float>(v));
            }
        } else if (!mesh.uvs.empty()) {
            mesh.uvs.resize(mesh.positions.size() / 3 * 2, 0.0f);
        }
        // Missing detail fields paint nothing (-1) on that primitive.
        if (const auto it = prim.attributes.find(kDetailAttr); it != prim.attributes.end()) {
            mesh.detail.resize(base * 2, -1.0f);
            for (const double v :
                 read_vertex_attribute(model, it->second, 2, nv, path, where + " _DETAIL")) {
                mesh.detail.push_back(static_cast<float>(v));
            }
        } else if (!mesh.detail.empty()) {
            mesh.detail.resize(mesh.positions.size() / 3 * 2, -1.0f);
        }
        if (const auto it = prim.attributes.find(kPartAttr); it != prim.attributes.end()) {
            for (const double v :
                 read_vertex_attribute(model, it->second, 1, nv, path, where + " _PART")) {
                if (!part_map.empty()) {
                    const auto k = whole_below(v, part_map.size());
                    if (!k) {
                        fail(path, where + ": _PART value " + number(v) + " has no entry in " +
                                           kPartsKey);
                    }
                    mesh.parts.push_back(part_map[*k]);
                } else {
                    const auto k = whole_below(v, kNumParts);
                    if (!k) {
                        fail(path, where + ": _PART value " + number(v) + " out of 0.." +
                                           std::to_string(kNumParts - 1));
                    }
                    mesh.parts.push_back(static_cast<Part>(*k));
                }
            }
        } else {
            mesh.parts.resize(mesh.positions.size() / 3, Part::Skin);
        }
        if (prim.indices >= 0) {
            const int type =
                    accessor_at(model, prim.indices, path, where + " indices").componentType;
            if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
                fail(path, where + ": indices of component type " + std::to_string(type) +
                                   ", expected unsigned integers (5121, 5123 or 5125)");
            }
            const std::size_t indices =
                    mesh.indices.size() + accessor_at(model, prim.indices, path, where).count;
            if (indices > kMaxIndices) {
                fail(path, where + ": " + std::to_string(indices) + " indices in all, beyond the " +
                                   std::to_string(kMaxIndices) + " a face model may have");
            }
            for (const double v : read_accessor(model, prim.indices, 1, path, where + " indices")) {
                const auto i = whole_below(v, nv);
                if (!i) {
                    fail(path, where + ": index " + number(v) + " out of range (" +
                                       std::to_string(nv) + " vertices)");
                }
                mesh.indices.push_back(static_cast<std::uint32_t>(base + *i));
            }
        } else {
            for (std::size_t i = 0; i < nv; ++i) {
                mesh.indices.push_back(static_cast<std::uint32_t>(base + i));
            }
        }
        if (mesh.indices.size() % 3 != 0) {
            fail(path, where + ": index count is not a multiple of 3");
        }
        for (std::size_t t = 0; t < prim.targets.size(); ++t) {
            if (pi == 0) {
                MorphTarget mt;
                mt.name = t < target_names.size() && !target_names[t].empty()
                                  ? target_names[t]
                                  : "target_" + std::to_string(t);
                mesh.morph_targets.push_back(mt);
            }
            if (t >= mesh.morph_targets.size()) {
                fail(path, where + ": more morph targets than the first primitive");
            }
            auto& deltas = mesh.morph_targets[t].deltas;
            deltas.resize(base * 3, 0.0f);
            if (const auto it = prim.targets[t].find("POSITION"); it != prim.targets[t].end()) {
                for (const double v :
                     read_vertex_attribute(model, it->second, 3, nv, path, where + " target")) {
                    deltas.push_back(static_cast<float>(v));
                }
            }
            deltas.resize(mesh.positions.size(), 0.0f);
        }
    }
    for (auto& mt : mesh.morph_targets) {
        mt.deltas.resize(mesh.positions.size(), 0.0f);
    }
    // Feature point map.
    const auto& map = gm->extras.Get(kFpKey);
    if (!map.IsObject()) {
        fail(path,
             std::string("mesh.extras.") + kFpKey + " must be an object {\"2.1\": index, ...}");
    }
    mesh.feature_vertex.fill(-1);
    const auto nvert = static_cast<long>(mesh.vertex_count());
    for (const auto& key : map.Keys()) {
        const auto id = fap::parse_feature_point(key);
        if (!id) {
            fail(path, std::string(kFpKey) + ": '" + key + "' is not an MPEG-4 feature point id");
        }
        const auto& v = map.Get(key);
        if (!v.IsNumber()) {
            fail(path, std::string(kFpKey) + "." + key + " must be a vertex index");
        }
        const auto idx = whole_below(v.GetNumberAsDouble(), mesh.vertex_count());
        if (!idx) {
            fail(path, std::string(kFpKey) + "." + key + " = " + number(v.GetNumberAsDouble()) +
                               " is not a vertex index (0.." + std::to_string(nvert - 1) + ")");
        }
        mesh.feature_vertex[static_cast<std::size_t>(*fap::feature_point_index(*id))] =
                static_cast<std::int32_t>(*idx);
    }
    std::string missing;
    for (const char* id : {"3.1", "3.3", "3.5", "3.6", "9.15", "2.2", "8.3", "8.4"}) {
        if (mesh.vertex_of(fap::fp(id)) < 0) {
            missing += missing.empty() ? id : std::string(" ") + id;
        }
    }
    if (!missing.empty()) {
        fail(path, std::string(kFpKey) + " lacks the FAPU feature point(s) " + missing +
                           " (needed for IRISD, ES, ENS, MNS, MW)");
    }
    if (mesh.normals.size() != mesh.positions.size() ||
        std::all_of(mesh.normals.begin(), mesh.normals.end(), [](float f) { return f == 0.0f; })) {
        mesh.normals.assign(mesh.positions.size(), 0.0f);
        compute_normals(mesh.positions, mesh.indices, mesh.normals);
    }
    return mesh;
}

}  // namespace

FaceMesh load_gltf(const std::filesystem::path& path) {
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    skip_images(loader);
    std::string err, warn;
    if (!std::filesystem::is_regular_file(path)) {
        fail(path, "no such file");
    }
    const bool ok = ends_with_glb(path)
                            ? loader.LoadBinaryFromFile(&model, &err, &warn, path.string())
                            : loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
    if (!ok) {
        fail(path, "not a valid glTF 2.0 file: " + (err.empty() ? warn : err));
    }
    return face_from_model(model, path);
}

FaceMesh parse_gltf(std::string_view bytes, const std::string& source) {
    if (bytes.size() > std::numeric_limits<unsigned int>::max()) {
        fail(source, std::to_string(bytes.size()) + " bytes are beyond glTF's 4 GiB");
    }
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    skip_images(loader);
    loader.SetFsCallbacks({&any_file_exists, &same_path, &read_no_file, &write_no_file, nullptr});
    std::string err, warn;
    const auto size = static_cast<unsigned int>(bytes.size());
    const bool ok =
            bytes.starts_with("glTF")
                    ? loader.LoadBinaryFromMemory(
                              &model, &err, &warn,
                              reinterpret_cast<const unsigned char*>(bytes.data()), size, "")
                    : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), size, "");
    if (!ok) {
        fail(source, "not a valid glTF 2.0 file: " + (err.empty() ? warn : err));
    }
    return face_from_model(model, source);
}

}  // namespace player
