// SPDX-License-Identifier: MIT
// OSMesa + GL 3.3 core implementation of OffscreenRenderer; the only file that includes GL headers.
#include "player/offscreen_renderer.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <malloc.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <mutex>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "fap/error.hpp"

namespace player {
namespace {

// Lighting is per vertex (Gouraud): the head has ~7k vertices against ~100k covered pixels at
// 640x480, so this is cheaper on llvmpipe and looks the same on a mesh this dense.
// Soft key light from the upper left, a dimmer fill from the right, a hemisphere ambient (sky
// above, warm bounce below) and a faint rim. Colours are squared in and square-rooted out
// (gamma 2, close to sRGB's 2.2 without pow()).
// Two programs share it: the plain one (no texture) does everything per vertex, gamma included,
// and leaves the fragment shader two smoothsteps and two mixes (the per-pixel cost is most of a
// frame on llvmpipe); the textured one (three variants, below) keeps the base colour and light
// apart to mix the photo in per pixel.
constexpr const char* kVersion = "#version 330 core\n";
constexpr const char* kVertexHead = R"(
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec4 a_mat;  // sRGB colour + specular strength
layout(location = 3) in vec2 a_uv;
layout(location = 4) in float a_tex_w;
layout(location = 5) in float a_shin;
layout(location = 6) in vec2 a_detail;  // hair, brow fields (FaceMesh::detail)
layout(location = 7) in vec3 a_nrm0;    // the neutral normal (textured program only)
uniform mat4 u_view;
uniform mat4 u_proj;
uniform vec3 u_hair;  // linear colours
uniform vec3 u_brow;
out vec2 v_detail;
const vec3 kKeyDir = vec3(-0.4355, 0.5323, 0.7259);  // normalize(-0.45, 0.55, 0.75), view space
const vec3 kFillDir = vec3(0.7062, 0.0504, 0.7062);  // normalize(0.7, 0.05, 0.7)
vec3 light;  // diffuse + ambient
vec3 add;    // specular + rim, added after the base colour
vec3 diffuse(vec3 n) {
    float key = max(dot(n, kKeyDir), 0.0);
    float fill = max(dot(n, kFillDir), 0.0);
    vec3 ambient = mix(vec3(0.20, 0.17, 0.15), vec3(0.30, 0.32, 0.36), 0.5 + 0.5 * n.y);
    return ambient + vec3(0.95, 0.91, 0.85) * key + vec3(0.25, 0.27, 0.31) * fill;
}
void shade() {
    vec4 p = u_view * vec4(a_pos, 1.0);
    vec3 n = normalize(mat3(u_view) * a_nrm);
    vec3 v = normalize(-p.xyz);
    float nv = dot(n, v);
    if (nv < 0.0) { n = -n; nv = -nv; }  // two-sided when culling is off
    float key = max(dot(n, kKeyDir), 0.0);
    light = diffuse(n);
    vec3 h = normalize(kKeyDir + v);
    float spec = key > 0.0 ? a_mat.a * pow(max(dot(n, h), 0.0), a_shin) : 0.0;
    float r = 1.0 - nv;
    add = vec3(spec) + (0.12 * r * r * r) * vec3(0.6, 0.65, 0.75);
    v_detail = a_detail;
    gl_Position = u_proj * p;
}
)";

// Brows and hair never share a triangle (the forehead lies between), so one painted colour and
// one coverage field per vertex serve both: 7 interpolated floats instead of 11.
constexpr const char* kPlainVertexMain = R"(
out vec3 v_skin;   // display colours (gamma applied) of the material and of the paint on it
out vec3 v_paint;
out float v_cover; // the stronger of the two detail fields
void main() {
    shade();
    v_skin = sqrt(clamp(a_mat.rgb * a_mat.rgb * light + add, 0.0, 1.0));
    bool brow = a_detail.y > a_detail.x;
    v_paint = sqrt(clamp((brow ? u_brow : u_hair) * light + (brow ? 0.3 : 1.0) * add, 0.0, 1.0));
    v_cover = max(a_detail.x, a_detail.y);
}
)";

constexpr const char* kPlainFragment = R"(
in vec3 v_skin;
in vec3 v_paint;
in float v_cover;
uniform vec2 u_depth_code;  // alpha = (window depth - x) * y: 1.2 mm a step, for the edge pass
out vec4 frag;
void main() {
    // A distance-like field interpolated per pixel: smooth borders whatever the triangles.
    frag = vec4(mix(v_skin, v_paint, smoothstep(0.32, 0.68, v_cover)),
                (gl_FragCoord.z - u_depth_code.x) * u_depth_code.y);
}
)";

// The photo already carries its light, so it is lit once: by how much more or less light the
// surface gets now than it got neutral and frontal (1 on the neutral head seen from the front),
// which still shades a turning head.
// Three variants of the textured program, one per PhotoCover: PHOTO for triangles the photo
// covers at every vertex (5 interpolated floats instead of 17, no material), BARE for those it
// covers at none (no texture fetch), neither for the band between, where the two are mixed by
// the photo's weight. Each draws what the mixed one would draw for its triangles.
constexpr const char* kTexturedVertexMain = R"(
#ifndef PHOTO
out vec3 v_color;  // linear base colour (material)
out vec3 v_light;
out vec3 v_add;
#endif
#ifndef BARE
out vec3 v_relight;
out vec2 v_uv;
#endif
#if !defined(PHOTO) && !defined(BARE)
out float v_tex_w;
#endif
void main() {
    shade();
#ifndef PHOTO
    v_color = a_mat.rgb * a_mat.rgb;
    v_light = light;
    v_add = add;
#endif
#ifndef BARE
    v_relight = clamp(light / max(diffuse(normalize(a_nrm0)), vec3(0.05)), 0.3, 1.6);
    v_uv = a_uv;
#endif
#if !defined(PHOTO) && !defined(BARE)
    v_tex_w = a_tex_w;
#endif
}
)";

constexpr const char* kTexturedFragment = R"(
#ifndef PHOTO
in vec3 v_color;
in vec3 v_light;
in vec3 v_add;
in vec2 v_detail;
uniform vec3 u_hair;
uniform vec3 u_brow;
#endif
#ifndef BARE
in vec3 v_relight;
in vec2 v_uv;
uniform sampler2D u_tex;
#endif
#if !defined(PHOTO) && !defined(BARE)
in float v_tex_w;
#endif
uniform vec2 u_depth_code;
out vec4 frag;
void main() {
#ifndef PHOTO
    // Brows and hair are painted only where the photo does not show its own.
    vec3 base = mix(v_color, u_brow, smoothstep(0.3, 0.7, v_detail.y) * 0.95);
    base = mix(base, u_hair, smoothstep(0.35, 0.65, v_detail.x));
    vec3 lit = base * v_light + v_add;
#endif
#ifndef BARE
    vec3 t = texture(u_tex, v_uv).rgb;
    vec3 photo = t * t * v_relight;
#endif
#if defined(PHOTO)
    vec3 c = photo;
#elif defined(BARE)
    vec3 c = lit;
#else
    vec3 c = mix(lit, photo, v_tex_w);
#endif
    frag = vec4(sqrt(clamp(c, 0.0, 1.0)), (gl_FragCoord.z - u_depth_code.x) * u_depth_code.y);
}
)";

/// The luma range of a 3x3 neighbourhood (of 255) above which its centre is smoothed, when its
/// depth also jumps by kDepthJump codes: a silhouette, the chin over the neck, the lips over the
/// teeth; not the photo's own detail (eyes, brows, lashes), which is not aliased.
constexpr int kEdgeContrast = 24;
/// Depth codes (the alpha of a drawn pixel; 255 over kDepthCodeRange, the background's 255).
constexpr float kDepthCodeRange = 0.3f;  // metres
constexpr int kDepthJump = 5;            // 6 mm

/// How the photo covers a triangle: at all three vertices (weight 1), at some, or at none.
enum PhotoCover : std::size_t { kPhotoFull, kPhotoPartial, kPhotoNone };

/// The cover of triangle `tri` (3 vertex indices) under per-vertex photo `weights`.
PhotoCover photo_cover(std::span<const float> weights, std::span<const std::uint32_t> tri) {
    const auto [lo, hi] = std::minmax({weights[tri[0]], weights[tri[1]], weights[tri[2]]});
    return lo >= 1.f ? kPhotoFull : hi <= 0.f ? kPhotoNone : kPhotoPartial;
}
/// The defines of each textured variant, in PhotoCover order.
constexpr std::array<const char*, 3> kCoverDefines = {"#define PHOTO\n", "", "#define BARE\n"};

[[noreturn]] void gl_fail(const std::string& what) {
    throw std::runtime_error("OffscreenRenderer: " + what);
}

std::string info_log(GLuint object, bool is_program) {
    std::string log(4096, '\0');
    GLsizei len = 0;
    if (is_program) {
        glGetProgramInfoLog(object, static_cast<GLsizei>(log.size()), &len, log.data());
    } else {
        glGetShaderInfoLog(object, static_cast<GLsizei>(log.size()), &len, log.data());
    }
    log.resize(static_cast<std::size_t>(len));
    return log;
}

/// Compiles the concatenation of `sources` (the first one the #version line).
GLuint compile(GLenum kind, std::initializer_list<const char*> sources) {
    const GLuint s = glCreateShader(kind);
    const std::vector<const char*> srcs(sources);
    glShaderSource(s, static_cast<GLsizei>(srcs.size()), srcs.data(), nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (ok == 0) {
        const std::string log = info_log(s, false);
        glDeleteShader(s);
        gl_fail(std::string(kind == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                " shader does not compile: " + log);
    }
    return s;
}

GLuint link_program(const char* vertex_main, const char* fragment, const char* defines) {
    const GLuint vs = compile(GL_VERTEX_SHADER, {kVersion, defines, kVertexHead, vertex_main});
    const GLuint fs = compile(GL_FRAGMENT_SHADER, {kVersion, defines, fragment});
    const GLuint p = glCreateProgram();
    glAttachShader(p, vs);
    glAttachShader(p, fs);
    glLinkProgram(p);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (ok == 0) {
        const std::string log = info_log(p, true);
        glDeleteProgram(p);
        gl_fail("shader program does not link: " + log);
    }
    return p;
}

GLsizeiptr bytes(std::size_t n, std::size_t elem) { return static_cast<GLsizeiptr>(n * elem); }

/// A rectangle of pixels in GL's window coordinates (origin bottom left), [x0, x1) x [y0, y1).
struct PixelBox {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    [[nodiscard]] bool empty() const { return x1 <= x0 || y1 <= y0; }
    [[nodiscard]] PixelBox united(const PixelBox& o) const {
        if (empty() || o.empty()) {
            return empty() ? o : *this;
        }
        return {std::min(x0, o.x0), std::min(y0, o.y0), std::max(x1, o.x1), std::max(y1, o.y1)};
    }
};

// The screen box of the corners of `vertices`' bounding box, 2 pixels wider each way
// (rasterisation rounds outward), which holds every triangle between them; the whole picture if
// a corner is behind the camera, empty for no vertices or none on screen.
PixelBox screen_box(std::span<const std::uint32_t> vertices, std::span<const float> positions,
                    const Eigen::Matrix4f& to_clip, int width, int height) {
    const PixelBox whole{0, 0, width, height};
    if (vertices.empty()) {
        return {};
    }
    Eigen::AlignedBox3f box;
    for (const std::uint32_t v : vertices) {
        box.extend(Eigen::Vector3f(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]));
    }
    float x_lo = std::numeric_limits<float>::infinity(), y_lo = x_lo;
    float x_hi = -x_lo, y_hi = -x_lo;
    for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3f corner = box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(c));
        const Eigen::Vector4f clip = to_clip * corner.homogeneous();
        if (clip.w() <= 0.f) {
            return whole;
        }
        const float x = (clip.x() / clip.w() + 1.f) * 0.5f * static_cast<float>(width);
        const float y = (clip.y() / clip.w() + 1.f) * 0.5f * static_cast<float>(height);
        x_lo = std::min(x_lo, x);
        x_hi = std::max(x_hi, x);
        y_lo = std::min(y_lo, y);
        y_hi = std::max(y_hi, y);
    }
    constexpr int kPad = 2;
    const auto clamp_to = [](float v, int hi) {
        return static_cast<int>(std::clamp(v, 0.f, static_cast<float>(hi)));
    };
    return {clamp_to(std::floor(x_lo) - kPad, width), clamp_to(std::floor(y_lo) - kPad, height),
            clamp_to(std::ceil(x_hi) + kPad, width), clamp_to(std::ceil(y_hi) + kPad, height)};
}

bool has_extension(const char* name) {
    GLint count = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &count);
    for (GLint i = 0; i < count; ++i) {
        const auto* ext =
                reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, static_cast<GLuint>(i)));
        if (ext != nullptr && std::strcmp(ext, name) == 0) {
            return true;
        }
    }
    return false;
}

/// Photo texels a picture pixel, the median over the pixels of the neutral head's front-facing
/// triangles that the photo covers whole (kPhotoFull), with `project` giving a point's pixel
/// (y down); 0 when there are none.
template <typename Project>
double photo_texels_per_pixel(std::span<const float> positions, std::span<const float> uvs,
                              std::span<const float> weights, int photo_width, int photo_height,
                              std::span<const std::uint32_t> moving,
                              std::span<const std::uint32_t> still, Project&& project) {
    std::vector<std::pair<double, double>> ratio_area;  // texels a pixel (linear), pixel area
    double total = 0;
    for (const auto layer : {moving, still}) {
        for (std::size_t t = 0; t + 2 < layer.size(); t += 3) {
            if (photo_cover(weights, layer.subspan(t, 3)) != kPhotoFull) {
                continue;
            }
            std::array<std::array<float, 2>, 3> px{}, tx{};
            for (std::size_t k = 0; k < 3; ++k) {
                const std::size_t v = layer[t + k];
                px[k] = project({positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]});
                tx[k] = {uvs[2 * v] * static_cast<float>(photo_width),
                         uvs[2 * v + 1] * static_cast<float>(photo_height)};
            }
            const auto twice_area = [](const std::array<std::array<float, 2>, 3>& q) {
                return static_cast<double>((q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) -
                                           (q[2][0] - q[0][0]) * (q[1][1] - q[0][1]));
            };
            // Counter-clockwise seen from the camera is clockwise in y-down pixels.
            const double pixels = -twice_area(px) / 2, texels = std::abs(twice_area(tx)) / 2;
            if (pixels > 0 && texels > 0) {
                ratio_area.emplace_back(std::sqrt(texels / pixels), pixels);
                total += pixels;
            }
        }
    }
    std::sort(ratio_area.begin(), ratio_area.end());
    double seen = 0;
    for (const auto& [ratio, area] : ratio_area) {
        seen += area;
        if (seen >= total / 2) {
            return ratio;
        }
    }
    return 0;
}

/// A framebuffer object with an RGBA8 colour and a 24-bit depth renderbuffer of `samples`
/// samples (0: single-sampled); false when it is incomplete.
bool make_framebuffer(int w, int h, int samples, GLuint& fbo, GLuint& color, GLuint& depth) {
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(1, &color);
    glBindRenderbuffer(GL_RENDERBUFFER, color);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
    glGenRenderbuffers(1, &depth);
    glBindRenderbuffer(GL_RENDERBUFFER, depth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    const bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return complete;
}

}  // namespace

struct OffscreenRenderer::Gl {
    OSMesaContext ctx = nullptr;
    /// One linked program and its uniform locations (-1 where the program lacks one).
    struct Program {
        GLuint id = 0;
        GLint u_view = -1, u_proj = -1, u_tex = -1, u_hair = -1, u_brow = -1, u_depth_code = -1;
    };
    Program plain;
    std::array<Program, 3> textured_programs;  // by PhotoCover
    /// Triangles drawn together: the moving ones each frame, the still ones into the backdrop.
    struct Layer {
        GLuint ebo = 0;
        std::vector<std::uint32_t> indices;  // as given; the ebo's order without a texture
        /// With a texture the ebo holds the triangles sorted by PhotoCover, this many indices of
        /// each, so that each cover is drawn by its own variant.
        std::array<GLsizei, 3> cover_counts{};
        [[nodiscard]] GLsizei count() const { return static_cast<GLsizei>(indices.size()); }
    };
    GLuint vao = 0;
    GLuint vbo_pos = 0, vbo_nrm = 0, vbo_mat = 0, vbo_shin = 0, vbo_uv = 0, vbo_tex_w = 0;
    GLuint vbo_detail = 0, vbo_nrm0 = 0;
    GLuint texture = 0;
    GLuint fbo = 0, rb_color = 0, rb_depth = 0;  // multisampled target, 0 when msaa is off
    /// The still triangles (Renderer::set_draw_indices) drawn once into a backdrop (colour and
    /// depth) that each frame is copied from instead of cleared: the shoulders of a clone cover
    /// a third of the picture and never move. `frame_fbo` is the target the backdrop is copied
    /// into when msaa is off (a framebuffer object, so the depth formats are ours).
    Layer moving, still;
    GLuint backdrop_fbo = 0, backdrop_color = 0, backdrop_depth = 0;
    GLuint frame_fbo = 0, frame_color = 0, frame_depth = 0;
    enum class Backdrop { None, Stale, Ready } backdrop = Backdrop::None;
    /// Without msaa a frame changes the frame framebuffer and the RGBA buffer only inside the
    /// moving triangles' box on screen, so only the union of this frame's box and the last one's
    /// is copied from the backdrop and read back; no `last_box`: everything (a new backdrop).
    std::vector<std::uint32_t> moving_vertices;  // each vertex the moving triangles use, once
    std::optional<PixelBox> last_box;
    /// Drawn from a cleared picture (no backdrop, no msaa), a frame changes only the box of every
    /// triangle's vertices, this frame's and the last one's; no `last_drawn_box`: everything.
    std::vector<std::uint32_t> drawn_vertices;  // each vertex of the moving and still ones, once
    std::optional<PixelBox> last_drawn_box;
    int msaa = 0;
    bool has_detail = false;       // mesh carries detail fields: Hair/Brow vertices get skin colour
    std::vector<Part> parts;       // per vertex, to rebuild the material buffers on set_look()
    std::vector<float> occlusion;  // per vertex, darkens the mouth cavity (1 = open sky)
    std::vector<float> positions;  // neutral, for framing
    std::vector<std::uint32_t> mesh_indices;  // the mesh's own, drawn without draw indices
    std::int32_t chin_vertex = -1;
    std::size_t vertex_count = 0;
    std::vector<float> photo_weights;  // per vertex, of the bound texture; empty: none bound
    std::vector<float> photo_uvs;      // per vertex, of the bound texture
    int photo_width = 0, photo_height = 0;
    int photo_level = 0;  // the mip level the photo is sampled from (choose_photo_level)
    std::optional<FrontWindow> window;  // the bound photo's view, framed instead of the box
    Look look = default_look();
    CameraSettings camera;
    Eigen::AlignedBox3f box;
    Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
    Eigen::Matrix4f proj = Eigen::Matrix4f::Identity();
    /// The alpha a fragment writes: (window depth - [0]) * [1], 0 at the framed box's front and
    /// 1 (the background's) kDepthCodeRange behind it: the edge pass finds depth jumps by it.
    std::array<float, 2> depth_code{0.f, 1.f};

    [[nodiscard]] bool textured() const { return !photo_weights.empty(); }

    void use(const Program& prog) const {
        glUseProgram(prog.id);
        glUniformMatrix4fv(prog.u_view, 1, GL_FALSE, view.data());
        glUniformMatrix4fv(prog.u_proj, 1, GL_FALSE, proj.data());
        glUniform2f(prog.u_depth_code, depth_code[0], depth_code[1]);
    }

    /// Uploads the layer's triangles, sorted by PhotoCover when a texture is bound.
    void upload(Layer& layer) const {
        std::vector<std::uint32_t> sorted;
        std::span<const std::uint32_t> order = layer.indices;
        layer.cover_counts = {};
        if (textured()) {
            std::array<std::vector<std::uint32_t>, 3> by_cover;
            for (std::size_t t = 0; t + 2 < layer.indices.size(); t += 3) {
                const auto tri = std::span(layer.indices).subspan(t, 3);
                const PhotoCover cover = photo_cover(photo_weights, tri);
                by_cover[cover].insert(by_cover[cover].end(), tri.begin(), tri.end());
            }
            for (std::size_t c = 0; c < by_cover.size(); ++c) {
                layer.cover_counts[c] = static_cast<GLsizei>(by_cover[c].size());
                sorted.insert(sorted.end(), by_cover[c].begin(), by_cover[c].end());
            }
            order = sorted;
        }
        glBindVertexArray(vao);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, layer.ebo);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, bytes(order.size(), sizeof(std::uint32_t)),
                     order.data(), GL_STATIC_DRAW);
    }

    /// Draws the layer: with the plain program, or each cover with its textured variant.
    void draw(const Layer& layer) const {
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, layer.ebo);
        if (!textured()) {
            use(plain);
            glDrawElements(GL_TRIANGLES, layer.count(), GL_UNSIGNED_INT, nullptr);
            return;
        }
        std::size_t first = 0;
        for (std::size_t c = 0; c < layer.cover_counts.size(); ++c) {
            const GLsizei n = layer.cover_counts[c];
            if (n > 0) {
                use(textured_programs[c]);
                glDrawElements(GL_TRIANGLES, n, GL_UNSIGNED_INT,
                               reinterpret_cast<const void*>(first * sizeof(std::uint32_t)));
            }
            first += static_cast<std::size_t>(n);
        }
    }
};

OffscreenRenderer::OffscreenRenderer(int width, int height, int msaa_samples, bool smooth_edges)
    : width_(width), height_(height), gl_(std::make_unique<Gl>()) {
    // llvmpipe/OSMesa allocate and free frame-sized staging memory on every frame. glibc would
    // mmap/munmap it each time, and the page faults cost more than the drawing (20 vs 6.5 ms at
    // 640x480 on the build machine). Fixed thresholds keep that memory in the heap instead.
    static std::once_flag malloc_tuned;
    std::call_once(malloc_tuned, [] {
        mallopt(M_MMAP_THRESHOLD, 64 << 20);
        mallopt(M_TRIM_THRESHOLD, 256 << 20);
    });
    require_size(width, height, msaa_samples);
    FAP_REQUIRE(!smooth_edges || msaa_samples == 0,
                "edge smoothing is for the aliased picture: msaa must be 0 with it, got "
                        << msaa_samples);
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    gl_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (gl_->ctx == nullptr) {
        gl_fail("OSMesaCreateContextAttribs returned null (no GL 3.3 core profile in OSMesa)");
    }
    rgba_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4, 0);
    if (smooth_edges) {
        smoothed_ = rgba_;
    }
    if (OSMesaMakeCurrent(gl_->ctx, rgba_.data(), GL_UNSIGNED_BYTE, width, height) == 0) {
        OSMesaDestroyContext(gl_->ctx);
        gl_fail("OSMesaMakeCurrent failed for " + std::to_string(width) + "x" +
                std::to_string(height));
    }
    // A libGL linked before libOSMesa would swallow every gl* call (build-stack.md section 4).
    if (glGetString(GL_VERSION) == nullptr) {
        OSMesaDestroyContext(gl_->ctx);
        gl_fail("glGetString(GL_VERSION) is null: gl* calls do not reach OSMesa (is libGL "
                "linked?)");
    }
    // The picture top row first in every path (OSMesa's own buffer, the frame read back from a
    // framebuffer object), so that read_bgr converts it in one pass instead of row by row.
    OSMesaPixelStore(OSMESA_Y_UP, 0);
    Gl& g = *gl_;
    try {
        std::vector<std::tuple<Gl::Program*, const char*, const char*, const char*>> programs = {
                {&g.plain, kPlainVertexMain, kPlainFragment, ""}};
        for (std::size_t c = 0; c < kCoverDefines.size(); ++c) {
            programs.emplace_back(&g.textured_programs[c], kTexturedVertexMain, kTexturedFragment,
                                  kCoverDefines[c]);
        }
        for (auto [prog, vs, fs, defines] : programs) {
            prog->id = link_program(vs, fs, defines);
            prog->u_view = glGetUniformLocation(prog->id, "u_view");
            prog->u_proj = glGetUniformLocation(prog->id, "u_proj");
            prog->u_tex = glGetUniformLocation(prog->id, "u_tex");
            prog->u_hair = glGetUniformLocation(prog->id, "u_hair");
            prog->u_brow = glGetUniformLocation(prog->id, "u_brow");
            prog->u_depth_code = glGetUniformLocation(prog->id, "u_depth_code");
        }
    } catch (...) {
        OSMesaDestroyContext(gl_->ctx);
        throw;
    }

    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    GLuint* buffers[] = {&g.vbo_pos,   &g.vbo_nrm,    &g.vbo_mat,  &g.vbo_shin,   &g.vbo_uv,
                         &g.vbo_tex_w, &g.vbo_detail, &g.vbo_nrm0, &g.moving.ebo, &g.still.ebo};
    for (GLuint* b : buffers) {
        glGenBuffers(1, b);
    }
    glGenTextures(1, &g.texture);

    g.msaa = msaa_samples;
    if (msaa_samples > 0 &&
        !make_framebuffer(width, height, msaa_samples, g.fbo, g.rb_color, g.rb_depth)) {
        OSMesaDestroyContext(g.ctx);
        gl_fail("multisampled framebuffer incomplete (msaa " + std::to_string(msaa_samples) + ")");
    }
    if (!has_extension("GL_MESA_pack_invert")) {
        OSMesaDestroyContext(g.ctx);
        gl_fail("GL_MESA_pack_invert is missing (needed to read frames top row first)");
    }
    glPixelStorei(GL_PACK_INVERT_MESA, GL_TRUE);
    glViewport(0, 0, width, height);
    glEnable(GL_DEPTH_TEST);
    // Halves the rasterised triangles; set_backface_culling(false) for meshes wound inconsistently.
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    set_look(g.look);
    if (const GLenum err = glGetError(); err != GL_NO_ERROR) {
        OSMesaDestroyContext(g.ctx);
        gl_fail("GL error " + std::to_string(err) + " during setup");
    }
}

OffscreenRenderer::~OffscreenRenderer() {
    if (gl_ && gl_->ctx != nullptr) {
        OSMesaDestroyContext(gl_->ctx);  // frees every GL object of the context
    }
}

namespace {

void make_current(OSMesaContext ctx, std::vector<std::uint8_t>& buf, int w, int h) {
    if (OSMesaGetCurrentContext() != ctx) {
        OSMesaMakeCurrent(ctx, buf.data(), GL_UNSIGNED_BYTE, w, h);
    }
}

Eigen::Matrix4f perspective(float fov_y_rad, float aspect, float near, float far) {
    const float f = 1.f / std::tan(fov_y_rad / 2.f);
    Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
    m(0, 0) = f / aspect;
    m(1, 1) = f;
    m(2, 2) = (far + near) / (near - far);
    m(2, 3) = 2.f * far * near / (near - far);
    m(3, 2) = -1.f;
    return m;
}

Eigen::Matrix4f look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                        const Eigen::Vector3f& up) {
    const Eigen::Vector3f f = (target - eye).normalized();
    const Eigen::Vector3f s = f.cross(up).normalized();
    const Eigen::Vector3f u = s.cross(f);
    Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
    m.block<1, 3>(0, 0) = s.transpose();
    m.block<1, 3>(1, 0) = u.transpose();
    m.block<1, 3>(2, 0) = -f.transpose();
    m(0, 3) = -s.dot(eye);
    m(1, 3) = -u.dot(eye);
    m(2, 3) = f.dot(eye);
    return m;
}

}  // namespace

void OffscreenRenderer::set_camera(const CameraSettings& camera) {
    Gl& g = *gl_;
    g.camera = camera;
    stale_backdrop();
    if (g.positions.empty()) {
        return;
    }
    float top = -std::numeric_limits<float>::infinity();
    for (std::size_t v = 1; v < g.positions.size(); v += 3) {
        top = std::max(top, g.positions[v]);
    }
    float bottom = std::numeric_limits<float>::infinity();
    for (std::size_t v = 1; v < g.positions.size(); v += 3) {
        bottom = std::min(bottom, g.positions[v]);
    }
    float floor_y = bottom;
    if (camera.below_chin >= 0.f && g.chin_vertex >= 0) {
        const float chin = g.positions[3 * static_cast<std::size_t>(g.chin_vertex) + 1];
        floor_y = chin - camera.below_chin * (top - chin);
        if (top - floor_y < 0.25f * (top - bottom)) {
            floor_y = bottom;  // a chin near the top is no chin: frame everything
        }
    }
    g.box.setEmpty();
    for (std::size_t v = 0; v + 2 < g.positions.size(); v += 3) {
        if (g.positions[v + 1] >= floor_y) {
            g.box.extend(Eigen::Vector3f(g.positions[v], g.positions[v + 1], g.positions[v + 2]));
        }
    }
    Eigen::Vector3f centre = g.box.center();
    Eigen::Vector3f half = g.box.sizes() / 2.f;
    float margin = camera.margin;
    if (g.textured() && g.window) {
        // The photo's own framing: its window fills the picture, at the pupils' depth.
        const FrontWindow& w = *g.window;
        centre = Eigen::Vector3f(0.5f * (w.x0 + w.x1), 0.5f * (w.y0 + w.y1), w.z);
        half = Eigen::Vector3f(0.5f * (w.x1 - w.x0), 0.5f * (w.y1 - w.y0), 0.f);
        margin = 1.f;
    }
    const float aspect = static_cast<float>(width_) / static_cast<float>(height_);
    const float fov = camera.fov_y_deg * std::numbers::pi_v<float> / 180.f;
    const float t = std::tan(fov / 2.f);
    // Distance at which the box's front face fits both vertically and horizontally.
    const float dist = margin * std::max(half.y() / t, half.x() / (t * aspect)) + half.z();
    const float pitch = camera.pitch_deg * std::numbers::pi_v<float> / 180.f;
    const float yaw = camera.yaw_deg * std::numbers::pi_v<float> / 180.f;
    const Eigen::Vector3f dir(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                              std::cos(yaw) * std::cos(pitch));
    const Eigen::Vector3f eye = centre + dir * dist;
    g.view = look_at(eye, centre, Eigen::Vector3f::UnitY());
    const float radius = (g.box.sizes() / 2.f).norm() + (g.box.center() - centre).norm();
    const float near = std::max(dist - 2.f * radius, dist * 0.05f);
    const float far = dist + 2.f * radius;
    g.proj = perspective(fov, aspect, near, far);
    const auto window_depth = [&](float distance) {  // of a point this far in front of the eye
        const Eigen::Vector4f clip = g.proj * Eigen::Vector4f(0.f, 0.f, -distance, 1.f);
        return 0.5f * clip.z() / clip.w() + 0.5f;
    };
    const float front = std::max(near, dist - (g.box.max().z() - centre.z()));
    const float d0 = window_depth(front), d1 = window_depth(front + kDepthCodeRange);
    g.depth_code = {d0, d1 > d0 ? 1.f / (d1 - d0) : 1.f};
    if (g.textured()) {
        choose_photo_level();
    }
}

// The level whose texels come closest to one a pixel over the photographed front of the neutral
// head (log2 of the median texels a pixel, rounded): a photo larger than the picture is sampled
// from a smaller copy instead of aliasing. Against trilinear sampling the pictures are the same
// from the front; a head turned 30° differs on its far cheek, sharper there (the astronaut clone
// at 640x480: 244 pixels by more than 8 grey levels).
void OffscreenRenderer::choose_photo_level() {
    Gl& g = *gl_;
    const double texels =
            photo_texels_per_pixel(g.positions, g.photo_uvs, g.photo_weights, g.photo_width,
                                   g.photo_height, g.moving.indices, g.still.indices,
                                   [this](const std::array<float, 3>& p) { return project(p); });
    const int top_level = static_cast<int>(
            std::floor(std::log2(std::max(1, std::max(g.photo_width, g.photo_height)))));
    g.photo_level =
            texels > 0 ? std::clamp(static_cast<int>(std::lround(std::log2(texels))), 0, top_level)
                       : 0;
    make_current(g.ctx, rgba_, width_, height_);
    glBindTexture(GL_TEXTURE_2D, g.texture);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, g.photo_level);
}

void OffscreenRenderer::set_look(const Look& look) {
    Gl& g = *gl_;
    g.look = look;
    stale_backdrop();
    make_current(g.ctx, rgba_, width_, height_);
    glClearColor(look.background[0], look.background[1], look.background[2], 1.f);
    upload_materials();
}

// Materials are per-vertex attributes rather than a per-part lookup so that colours blend
// across the triangles between two parts instead of stair-stepping along their border.
void OffscreenRenderer::upload_materials() {
    Gl& g = *gl_;
    if (g.parts.empty()) {
        return;
    }
    std::vector<float> mat(4 * g.parts.size());
    std::vector<float> shin(g.parts.size());
    const auto painted = [&g](Part p) {
        return g.has_detail && (p == Part::Hair || p == Part::Brow) ? Part::Skin : p;
    };
    for (std::size_t v = 0; v < g.parts.size(); ++v) {
        const Material& m = g.look.parts[static_cast<std::size_t>(painted(g.parts[v]))];
        const float ao = g.occlusion.empty() ? 1.f : g.occlusion[v];
        mat[4 * v] = m.color[0] * ao;
        mat[4 * v + 1] = m.color[1] * ao;
        mat[4 * v + 2] = m.color[2] * ao;
        mat[4 * v + 3] = m.specular;
        shin[v] = m.shininess;
    }
    glBindVertexArray(g.vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo_mat);
    glBufferData(GL_ARRAY_BUFFER, bytes(mat.size(), sizeof(float)), mat.data(), GL_STATIC_DRAW);
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(2);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo_shin);
    glBufferData(GL_ARRAY_BUFFER, bytes(shin.size(), sizeof(float)), shin.data(), GL_STATIC_DRAW);
    glVertexAttribPointer(5, 1, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(5);
    const auto linear = [&g](Part p) {
        const auto& c = g.look.parts[static_cast<std::size_t>(p)].color;
        return std::array<float, 3>{c[0] * c[0], c[1] * c[1], c[2] * c[2]};
    };
    const auto hair = linear(Part::Hair), brow = linear(Part::Brow);
    for (const Gl::Program* prog :
         {&g.plain, &g.textured_programs[0], &g.textured_programs[1], &g.textured_programs[2]}) {
        glUseProgram(prog->id);
        glUniform3f(prog->u_hair, hair[0], hair[1], hair[2]);
        glUniform3f(prog->u_brow, brow[0], brow[1], brow[2]);
    }
}

namespace {

/// Little light reaches into the mouth: the cavity (teeth, tongue, mouth inside) darkens with
/// its depth behind the inner lip (2.2), so an open mouth reads dark with teeth in front. A tooth
/// vertex with a neighbour of its row (within 2.5 mm) standing in front of it along its normal
/// lies in a gap between two teeth and gets little light too: the rows read as separate teeth.
std::vector<float> mouth_occlusion(const FaceMesh& mesh, std::span<const float> normals) {
    std::vector<float> occlusion(mesh.vertex_count(), 1.f);
    const std::int32_t lip = mesh.vertex_of(fap::FeaturePointId{2, 2});
    if (lip < 0) {
        return occlusion;
    }
    const float z_lip = mesh.positions[3 * static_cast<std::size_t>(lip) + 2];
    std::vector<std::size_t> teeth;
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        const Part p = mesh.parts[v];
        if (p == Part::MouthInside || p == Part::Tongue || p == Part::UpperTeeth ||
            p == Part::LowerTeeth) {
            const float t =
                    std::clamp((z_lip - mesh.positions[3 * v + 2] - 0.006f) / 0.024f, 0.f, 1.f);
            occlusion[v] = 1.f - 0.7f * t * t * (3.f - 2.f * t);
        }
        if (p == Part::UpperTeeth || p == Part::LowerTeeth) {
            teeth.push_back(v);
        }
    }
    const auto at = [&mesh](std::size_t v) {
        return Eigen::Vector3f(mesh.positions[3 * v], mesh.positions[3 * v + 1],
                               mesh.positions[3 * v + 2]);
    };
    constexpr float kNear = 0.0025f;
    for (const std::size_t v : teeth) {
        const Eigen::Vector3f p = at(v);
        Eigen::Vector3f n(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
        if (n.squaredNorm() == 0.f) {
            continue;
        }
        n.normalize();
        float recess = 0.f;
        for (const std::size_t u : teeth) {
            const Eigen::Vector3f d = at(u) - p;
            if (mesh.parts[u] == mesh.parts[v] && d.squaredNorm() < kNear * kNear) {
                recess = std::max(recess, n.dot(d));
            }
        }
        const float t = std::clamp((recess - 0.0002f) / 0.0008f, 0.f, 1.f);
        occlusion[v] *= 1.f - 0.5f * t * t * (3.f - 2.f * t);
    }
    return occlusion;
}

}  // namespace

void OffscreenRenderer::set_mesh(const FaceMesh& mesh) {
    Gl& g = *gl_;
    const std::size_t n = mesh.vertex_count();
    require_mesh(mesh);
    FAP_REQUIRE(
            mesh.indices.size() <= static_cast<std::size_t>(std::numeric_limits<GLsizei>::max()),
            "too many indices");
    make_current(g.ctx, rgba_, width_, height_);
    g.vertex_count = n;
    glBindVertexArray(g.vao);

    glBindBuffer(GL_ARRAY_BUFFER, g.vbo_pos);
    glBufferData(GL_ARRAY_BUFFER, bytes(3 * n, sizeof(float)), mesh.positions.data(),
                 GL_DYNAMIC_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(0);

    // Normals arrive with every draw(); the mesh's own may be missing.
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo_nrm);
    glBufferData(GL_ARRAY_BUFFER, bytes(3 * n, sizeof(float)),
                 mesh.normals.size() == 3 * n ? mesh.normals.data() : nullptr, GL_DYNAMIC_DRAW);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(1);

    // The neutral normals, for the textured program's relighting.
    std::vector<float> neutral_normals(3 * n);
    compute_normals(mesh.positions, mesh.indices, neutral_normals);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo_nrm0);
    glBufferData(GL_ARRAY_BUFFER, bytes(3 * n, sizeof(float)), neutral_normals.data(),
                 GL_STATIC_DRAW);
    glVertexAttribPointer(7, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(7);

    g.parts = mesh.parts;
    g.occlusion = mouth_occlusion(mesh, neutral_normals);
    g.has_detail = mesh.detail.size() == 2 * n;
    upload_materials();
    // Without detail fields the parts' own colours stand (fields below 0 paint nothing).
    const std::vector<float> no_detail(g.has_detail ? 0 : 2 * n, -1.f);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo_detail);
    glBufferData(GL_ARRAY_BUFFER, bytes(2 * n, sizeof(float)),
                 g.has_detail ? mesh.detail.data() : no_detail.data(), GL_STATIC_DRAW);
    glVertexAttribPointer(6, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(6);

    const std::vector<float> zeros(2 * n, 0.f);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo_uv);
    glBufferData(GL_ARRAY_BUFFER, bytes(2 * n, sizeof(float)),
                 mesh.uvs.empty() ? zeros.data() : mesh.uvs.data(), GL_STATIC_DRAW);
    glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(3);

    glBindBuffer(GL_ARRAY_BUFFER, g.vbo_tex_w);
    glBufferData(GL_ARRAY_BUFFER, bytes(n, sizeof(float)), zeros.data(), GL_STATIC_DRAW);
    glVertexAttribPointer(4, 1, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(4);

    g.mesh_indices = mesh.indices;
    g.photo_weights.clear();
    set_draw_indices({}, {});

    g.positions = mesh.positions;
    g.chin_vertex = mesh.feature_vertex[static_cast<std::size_t>(
            *fap::feature_point_index(fap::FeaturePointId{2, 1}))];
    set_camera(g.camera);
}

void OffscreenRenderer::set_draw_indices(std::span<const std::uint32_t> moving,
                                         std::span<const std::uint32_t> still) {
    Gl& g = *gl_;
    require_draw_indices(g.vertex_count, moving);
    require_draw_indices(g.vertex_count, still);
    make_current(g.ctx, rgba_, width_, height_);
    const bool own = moving.empty() && still.empty();
    const std::span<const std::uint32_t> drawn = own ? g.mesh_indices : moving;
    g.moving.indices.assign(drawn.begin(), drawn.end());
    g.still.indices.assign(still.begin(), still.end());
    std::vector<bool> used(g.vertex_count, false);
    g.moving_vertices.clear();
    for (const std::uint32_t v : g.moving.indices) {
        if (!used[v]) {
            used[v] = true;
            g.moving_vertices.push_back(v);
        }
    }
    g.drawn_vertices = g.moving_vertices;
    for (const std::uint32_t v : g.still.indices) {
        if (!used[v]) {
            used[v] = true;
            g.drawn_vertices.push_back(v);
        }
    }
    g.last_drawn_box.reset();
    g.upload(g.moving);
    g.upload(g.still);
    g.backdrop = g.still.count() > 0 ? Gl::Backdrop::Stale : Gl::Backdrop::None;
    if (g.textured()) {
        choose_photo_level();
    }
}

void OffscreenRenderer::stale_backdrop() {
    gl_->last_drawn_box.reset();
    if (gl_->still.count() > 0) {
        gl_->backdrop = Gl::Backdrop::Stale;
    }
}

void OffscreenRenderer::set_texture(const TextureBinding& texture) {
    Gl& g = *gl_;
    require_texture(g.vertex_count, texture);
    make_current(g.ctx, rgba_, width_, height_);
    glBindVertexArray(g.vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo_uv);
    glBufferSubData(GL_ARRAY_BUFFER, 0, bytes(texture.uvs.size(), sizeof(float)),
                    texture.uvs.data());
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo_tex_w);
    glBufferSubData(GL_ARRAY_BUFFER, 0, bytes(texture.weights.size(), sizeof(float)),
                    texture.weights.data());
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, g.texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    // Row 0 is the photo's top row, so v = y / height samples the photo upright.
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, texture.width, texture.height, 0, GL_BGR,
                 GL_UNSIGNED_BYTE, texture.bgr);
    // Bilinear from one level, the one choose_photo_level picks for the framing: sampling
    // without mipmap filtering skips llvmpipe's per-pixel level of detail, a fifth of a clone's
    // frame, and the frontal photo is the same picture (it is magnified there).
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    for (const Gl::Program& prog : g.textured_programs) {
        glUseProgram(prog.id);
        glUniform1i(prog.u_tex, 0);
    }
    g.photo_weights.assign(texture.weights.begin(), texture.weights.end());
    g.photo_uvs.assign(texture.uvs.begin(), texture.uvs.end());
    g.photo_width = texture.width;
    g.photo_height = texture.height;
    g.upload(g.moving);
    g.upload(g.still);
    g.window = texture.view;
    set_camera(g.camera);
}

void OffscreenRenderer::set_backface_culling(bool on) {
    make_current(gl_->ctx, rgba_, width_, height_);
    stale_backdrop();
    if (on) {
        glEnable(GL_CULL_FACE);
    } else {
        glDisable(GL_CULL_FACE);
    }
}

void OffscreenRenderer::clear_texture() {
    Gl& g = *gl_;
    make_current(g.ctx, rgba_, width_, height_);
    g.photo_weights.clear();
    g.upload(g.moving);
    g.upload(g.still);
    set_camera(g.camera);
}

void OffscreenRenderer::draw(std::span<const float> positions, std::span<const float> normals) {
    require_draw(gl_->vertex_count, positions, normals);
    const auto [x0, y0, x1, y1] = draw_frame(positions, normals);
    if (!smoothed_.empty() && x1 > x0 && y1 > y0) {
        // A pixel's smoothing reads its 8 neighbours: those next to a changed pixel change too.
        smooth_edges(x0 - 1, y0 - 1, x1 + 1, y1 + 1);
    }
}

// The pixels on a high-contrast edge of the geometry (their 3x3 neighbourhood's luma spans more
// than kEdgeContrast and its depth more than kDepthJump) are replaced by the neighbourhood's 3x3
// Gaussian, the others copied: the stair steps of a silhouette blend into what is behind it; the
// photo's detail, flat and softly shaded areas stay sharp.
// On the CPU (OpenCV, SIMD) because a full-screen pass costs llvmpipe about 30 ns a pixel, which
// FXAA's shader spent: 9-12 ms for a whole 640x480 frame on one core, against 0.7-1.8 ms here.
void OffscreenRenderer::smooth_edges(int x0, int y0, int x1, int y1) {
    // GL's rows (origin bottom left) to the buffer's (top row first).
    const cv::Rect box =
            cv::Rect(x0, height_ - y1, x1 - x0, y1 - y0) & cv::Rect(0, 0, width_, height_);
    if (box.empty()) {
        return;
    }
    const cv::Mat raw(height_, width_, CV_8UC4, rgba_.data());
    cv::Mat out(height_, width_, CV_8UC4, smoothed_.data());
    // The luma range of the box's pixels needs the ring around it (replicated at the picture's
    // border); the blur reads it from the picture itself (a ROI's filter looks outside it).
    const cv::Rect ring = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) &
                          cv::Rect(0, 0, width_, height_);
    const cv::Rect inner(box.x - ring.x, box.y - ring.y, box.width, box.height);
    cv::Mat gray, range, depth, jump, blurred;
    cv::cvtColor(raw(ring), gray, cv::COLOR_RGBA2GRAY);
    cv::morphologyEx(gray, range, cv::MORPH_GRADIENT, cv::Mat());
    cv::extractChannel(raw(ring), depth, 3);
    cv::morphologyEx(depth, jump, cv::MORPH_GRADIENT, cv::Mat());
    const cv::Mat src = raw(box);
    cv::Mat dst = out(box);
    cv::GaussianBlur(src, blurred, cv::Size(3, 3), 0.0);
    src.copyTo(dst);
    blurred.copyTo(dst, (range(inner) > kEdgeContrast) & (jump(inner) > kDepthJump));
}

std::array<int, 4> OffscreenRenderer::draw_frame(std::span<const float> positions,
                                                 std::span<const float> normals) {
    Gl& g = *gl_;
    make_current(g.ctx, rgba_, width_, height_);
    glBindVertexArray(g.vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo_pos);
    glBufferSubData(GL_ARRAY_BUFFER, 0, bytes(positions.size(), sizeof(float)), positions.data());
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo_nrm);
    glBufferSubData(GL_ARRAY_BUFFER, 0, bytes(normals.size(), sizeof(float)), normals.data());
    if (g.backdrop == Gl::Backdrop::Stale) {
        build_backdrop();
    }
    GLuint target = g.fbo;  // 0: OSMesa's own buffer
    const PixelBox whole{0, 0, width_, height_};
    PixelBox changed = whole;  // of the frame framebuffer, restored from the backdrop, read back
    if (g.backdrop == Gl::Backdrop::Ready) {
        target = g.fbo != 0 ? g.fbo : g.frame_fbo;
        if (target == g.frame_fbo) {
            const PixelBox box =
                    screen_box(g.moving_vertices, positions, g.proj * g.view, width_, height_);
            changed = g.last_box ? box.united(*g.last_box) : whole;
            g.last_box = box;
        }
        glBindFramebuffer(GL_READ_FRAMEBUFFER, g.backdrop_fbo);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
        glBlitFramebuffer(changed.x0, changed.y0, changed.x1, changed.y1, changed.x0, changed.y0,
                          changed.x1, changed.y1, GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT,
                          GL_NEAREST);
        glBindFramebuffer(GL_FRAMEBUFFER, target);
    } else {
        glBindFramebuffer(GL_FRAMEBUFFER, target);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        if (g.backdrop == Gl::Backdrop::None) {  // folded in: draw it too
            g.draw(g.still);
        }
    }
    g.draw(g.moving);
    if (target != 0 && target == g.frame_fbo) {
        // Straight into the RGBA buffer (top row first, as OSMesa's own), which holds the last
        // frame outside `changed`; waits for the draw.
        if (changed.empty()) {  // nothing on screen, now or before
            glFinish();
            return {};
        }
        glBindFramebuffer(GL_READ_FRAMEBUFFER, target);
        glPixelStorei(GL_PACK_ALIGNMENT, 4);
        glPixelStorei(GL_PACK_ROW_LENGTH, width_);
        const std::size_t top_row = static_cast<std::size_t>(height_ - changed.y1);
        glReadPixels(changed.x0, changed.y0, changed.x1 - changed.x0, changed.y1 - changed.y0,
                     GL_RGBA, GL_UNSIGNED_BYTE,
                     rgba_.data() + 4 * (top_row * static_cast<std::size_t>(width_) +
                                         static_cast<std::size_t>(changed.x0)));
        return {changed.x0, changed.y0, changed.x1, changed.y1};
    }
    if (target != 0) {  // multisampled: resolved into OSMesa's buffer
        glBindFramebuffer(GL_READ_FRAMEBUFFER, target);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
        glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT,
                          GL_NEAREST);
    }
    glFinish();
    if (target == 0) {
        const PixelBox box =
                screen_box(g.drawn_vertices, positions, g.proj * g.view, width_, height_);
        const PixelBox drawn = g.last_drawn_box ? box.united(*g.last_drawn_box) : whole;
        g.last_drawn_box = box;
        return {drawn.x0, drawn.y0, drawn.x1, drawn.y1};
    }
    return {0, 0, width_, height_};
}

// Copying the backdrop in and the frame out costs about what drawing 1/16 of the picture does, so
// a still layer that covers less is drawn with the rest every frame (the built-in head's
// shoulders, mostly below the picture).
void OffscreenRenderer::build_backdrop() {
    Gl& g = *gl_;
    if (g.backdrop_fbo == 0) {
        const bool ok = make_framebuffer(width_, height_, g.msaa, g.backdrop_fbo, g.backdrop_color,
                                         g.backdrop_depth) &&
                        (g.fbo != 0 || make_framebuffer(width_, height_, 0, g.frame_fbo,
                                                        g.frame_color, g.frame_depth));
        if (!ok) {
            gl_fail("backdrop framebuffer incomplete");
        }
    }
    GLuint covered_query = 0;
    glGenQueries(1, &covered_query);
    glBindFramebuffer(GL_FRAMEBUFFER, g.backdrop_fbo);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glBeginQuery(GL_SAMPLES_PASSED, covered_query);
    g.draw(g.still);
    glEndQuery(GL_SAMPLES_PASSED);
    GLuint covered = 0;
    glGetQueryObjectuiv(covered_query, GL_QUERY_RESULT, &covered);
    glDeleteQueries(1, &covered_query);
    const double pixels = static_cast<double>(width_) * height_ * std::max(1, g.msaa);
    g.backdrop = covered >= pixels / 16 ? Gl::Backdrop::Ready : Gl::Backdrop::None;
    g.last_box.reset();  // the next frame restores and reads everything
}

std::array<float, 2> OffscreenRenderer::project(const std::array<float, 3>& p) const {
    const Eigen::Vector4f clip = gl_->proj * gl_->view * Eigen::Vector4f(p[0], p[1], p[2], 1.f);
    const float x = clip.x() / clip.w(), y = clip.y() / clip.w();
    return {(x + 1.f) / 2.f * static_cast<float>(width_),
            (1.f - y) / 2.f * static_cast<float>(height_)};
}

std::span<const std::uint8_t> OffscreenRenderer::read_rgba() const {
    return smoothed_.empty() ? rgba_ : smoothed_;
}

double OffscreenRenderer::focal_length_px() const {
    const double half_fov = gl_->camera.fov_y_deg * std::numbers::pi / 360.0;
    return 0.5 * height_ / std::tan(half_fov);
}

std::size_t OffscreenRenderer::drawn_triangle_count() const {
    return static_cast<std::size_t>(gl_->moving.count() + gl_->still.count()) / 3;
}

bool OffscreenRenderer::draws_still_once() const { return gl_->backdrop == Gl::Backdrop::Ready; }

int OffscreenRenderer::photo_level() const { return gl_->textured() ? gl_->photo_level : -1; }

void OffscreenRenderer::read_bgr(cv::Mat& out) const {
    // The const_cast only lets a header wrap the buffer; cvtColor reads it.
    const cv::Mat rgba(height_, width_, CV_8UC4, const_cast<std::uint8_t*>(read_rgba().data()));
    cv::cvtColor(rgba, out, cv::COLOR_RGBA2BGR);
}

std::unique_ptr<Renderer> make_offscreen_renderer(int width, int height, int msaa_samples) {
    return std::make_unique<OffscreenRenderer>(width, height, msaa_samples, msaa_samples == 0);
}

}  // namespace player
