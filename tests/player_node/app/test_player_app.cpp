// SPDX-License-Identifier: MIT
// run_player's offline loop drawn through NullRenderer: no OSMesa in this executable.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/fap_frame.hpp"
#include "fap/program/log.hpp"
#include "player/deformer.hpp"
#include "player/head_model.hpp"
#include "player/null_renderer.hpp"
#include "player/player_app.hpp"
#include "temp_folder.hpp"

namespace {
namespace fs = std::filesystem;

std::uint64_t hash_floats(std::span<const float> a, std::span<const float> b) {
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the raw bytes
    for (const auto s : {a, b}) {
        const auto* bytes = reinterpret_cast<const unsigned char*>(s.data());
        for (std::size_t k = 0; k < s.size_bytes(); ++k) {
            h = (h ^ bytes[k]) * 1099511628211ull;
        }
    }
    return h;
}

/// What the loop asked of its renderers, kept after the loop has destroyed them.
struct RenderLog {
    std::vector<std::array<int, 3>> made;  ///< width, height, msaa of each factory call
    std::size_t vertices = 0;
    std::size_t draw_triangles = 0;   ///< of the last set_draw_indices (0: the mesh's own)
    std::size_t still_triangles = 0;  ///< of those, the still ones
    bool textured = false;
    player::Look look;
    std::vector<std::uint64_t> drawn;  ///< hash of each draw's positions and normals
};

/// A NullRenderer that logs its calls and stamps the draw number into pixel (0, 0) (blue = low
/// byte, green = high byte), so the test can tell which draw each written frame came from.
class LoggingRenderer final : public player::Renderer {
public:
    LoggingRenderer(RenderLog& log, int w, int h, int msaa) : log_(log), inner_(w, h, msaa) {
        log_.made.push_back({w, h, msaa});
    }
    void set_mesh(const player::FaceMesh& mesh) override {
        inner_.set_mesh(mesh);
        log_.vertices = inner_.vertex_count();
    }
    void set_draw_indices(std::span<const std::uint32_t> moving,
                          std::span<const std::uint32_t> still) override {
        inner_.set_draw_indices(moving, still);
        log_.draw_triangles = (moving.size() + still.size()) / 3;
        log_.still_triangles = still.size() / 3;
    }
    void set_texture(const player::TextureBinding& texture) override {
        inner_.set_texture(texture);
        log_.textured = true;
    }
    void set_look(const player::Look& look) override {
        inner_.set_look(look);
        log_.look = look;
    }
    void draw(std::span<const float> positions, std::span<const float> normals) override {
        inner_.draw(positions, normals);
        log_.drawn.push_back(hash_floats(positions, normals));
    }
    void read_bgr(cv::Mat& out) const override {
        inner_.read_bgr(out);
        const int k = inner_.draws() - 1;
        out.at<cv::Vec3b>(0, 0) = cv::Vec3b(static_cast<std::uint8_t>(k & 0xff),
                                            static_cast<std::uint8_t>(k >> 8), 0);
    }
    [[nodiscard]] int width() const override { return inner_.width(); }
    [[nodiscard]] int height() const override { return inner_.height(); }
    [[nodiscard]] double focal_length_px() const override { return inner_.focal_length_px(); }

private:
    RenderLog& log_;
    player::NullRenderer inner_;
};

class PlayerLoop : public fap::testing::TempFolderTest {
protected:
    void SetUp() override {
        options_.width = 64;
        options_.height = 48;
        options_.msaa = 2;
        options_.progress = false;
    }
    /// `n` frames at `fps`: the jaw opens by 40 units a frame, the head turns from frame 2 on.
    fap::FapAnimation animation(int n, double fps) const {
        fap::FapAnimation anim;
        anim.fps = fps;
        for (int i = 0; i < n; ++i) {
            fap::FapFrame f;
            f.set(3, 40 * i);
            if (i >= 2) {
                f.set(49, 5000 * i);
            }
            anim.frames.push_back(f);
        }
        return anim;
    }
    fs::path write_fap(const fap::FapAnimation& anim) const {
        const fs::path p = dir_ / "anim.fap";
        fap::write_fap_file(p, anim);
        return p;
    }
    player::RenderStats run() {
        std::ostringstream out;
        const fap::program::Log log("player_node", fap::program::LogLevel::Warn, out);
        auto stats = player::run_player(options_, log, [this](int w, int h, int msaa) {
            return std::make_unique<LoggingRenderer>(log_, w, h, msaa);
        });
        messages_ = out.str();
        return stats;
    }
    std::string messages_;  ///< what the last run() logged

    player::PlayerOptions options_;
    RenderLog log_;
};

TEST_F(PlayerLoop, offline_draws_each_fap_frame_once_and_writes_it_in_order) {
    const fap::FapAnimation anim = animation(5, 25);
    options_.fap_file = write_fap(anim);
    options_.out = dir_ / "frames";
    const player::RenderStats stats = run();

    ASSERT_EQ(log_.made.size(), 1u);  // one renderer, of the requested size
    EXPECT_EQ(log_.made[0], (std::array<int, 3>{64, 48, 2}));
    const player::FaceMesh head = player::make_default_head();
    EXPECT_EQ(log_.vertices, head.vertex_count());
    EXPECT_FALSE(log_.textured);
    // The renderer draws the render LOD: fewer triangles than the deformer's.
    EXPECT_GT(log_.draw_triangles, head.triangle_count() / 2);
    EXPECT_LT(log_.draw_triangles, head.triangle_count() * 9 / 10);
    EXPECT_GT(log_.still_triangles, 0u);  // the shoulders: never moved, drawn once

    // Each draw holds the deformed head of its own frame.
    const player::Deformer deformer(head);
    std::vector<float> pos(head.positions.size()), nrm(head.positions.size());
    ASSERT_EQ(log_.drawn.size(), anim.frames.size());
    for (std::size_t i = 0; i < anim.frames.size(); ++i) {
        deformer.apply(anim.frames[i], pos, nrm);
        EXPECT_EQ(log_.drawn[i], hash_floats(pos, nrm)) << "frame " << i;
    }
    EXPECT_NE(log_.drawn[0], log_.drawn[1]);

    // frame_0000k.png is draw k, at the requested size.
    EXPECT_EQ(stats.frames, 5);
    for (int k = 0; k < 5; ++k) {
        const fs::path png = options_.out / ("frame_0000" + std::to_string(k) + ".png");
        const cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
        ASSERT_FALSE(img.empty()) << png;
        EXPECT_EQ(img.cols, 64);
        EXPECT_EQ(img.rows, 48);
        EXPECT_EQ(img.at<cv::Vec3b>(0, 0)[0], k) << png;
    }
    EXPECT_FALSE(fs::exists(options_.out / "frame_00005.png"));
}

TEST_F(PlayerLoop, out_of_range_values_are_clamped_with_a_warning_as_live) {
    // A jaw opened far beyond the FAP table (and a head turned 100 turns) would tear the mesh:
    // the offline player draws what the live one draws, the frame clamped to the table.
    fap::FapAnimation wild = animation(3, 25);
    wild.frames[1].set(3, 2000000000);
    wild.frames[2].set(49, -2000000000);
    fap::FapAnimation tamed = wild;
    for (auto& f : tamed.frames) {
        (void)fap::clamp_to_table(f);
    }
    ASSERT_NE(tamed.frames[1], wild.frames[1]);
    options_.fap_file = write_fap(tamed);
    options_.out = dir_ / "tamed";
    (void)run();
    const std::vector<std::uint64_t> expected = log_.drawn;
    EXPECT_EQ(messages_, "");
    log_ = {};
    options_.fap_file = dir_ / "wild.fap";
    fap::write_fap_file(options_.fap_file, wild);
    options_.out = dir_ / "wild";
    const player::RenderStats s = run();
    EXPECT_EQ(log_.drawn, expected);
    EXPECT_EQ(s.samples_clamped, 2U);
    EXPECT_NE(messages_.find("frame 1 (and maybe more) holds values beyond the FAP table's range"),
              std::string::npos)
            << messages_;
}

TEST_F(PlayerLoop, full_mesh_draws_every_triangle) {
    options_.fap_file = write_fap(animation(2, 25));
    options_.out = dir_ / "frames";
    options_.full_mesh = true;
    run();
    // All of the mesh's triangles, the still ones (shoulders) among them.
    EXPECT_EQ(log_.draw_triangles, player::make_default_head().triangle_count());
    EXPECT_GT(log_.still_triangles, 0u);
}

TEST_F(PlayerLoop, video_runs_at_the_file_rate_unless_fps_is_given) {
    options_.fap_file = write_fap(animation(4, 30));
    options_.out = dir_ / "file_rate.avi";
    ASSERT_EQ(run().frames, 4);
    cv::VideoCapture at_file_rate(options_.out.string());
    ASSERT_TRUE(at_file_rate.isOpened());
    EXPECT_DOUBLE_EQ(at_file_rate.get(cv::CAP_PROP_FPS), 30.0);
    EXPECT_EQ(at_file_rate.get(cv::CAP_PROP_FRAME_COUNT), 4.0);

    options_.out = dir_ / "flag_rate.avi";
    options_.fps = 12.5;
    ASSERT_EQ(run().frames, 4);
    cv::VideoCapture at_flag_rate(options_.out.string());
    ASSERT_TRUE(at_flag_rate.isOpened());
    EXPECT_DOUBLE_EQ(at_flag_rate.get(cv::CAP_PROP_FPS), 12.5);
}

TEST_F(PlayerLoop, a_fap_without_frames_makes_no_renderer_and_no_output) {
    options_.fap_file = write_fap(animation(0, 25));
    options_.out = dir_ / "frames";
    EXPECT_THROW(run(), fap::InputError);
    EXPECT_TRUE(log_.made.empty());
    EXPECT_FALSE(fs::exists(options_.out));
}

TEST_F(PlayerLoop, export_model_needs_no_renderer) {
    options_.export_model = dir_ / "head.glb";
    EXPECT_EQ(run().frames, 0);
    EXPECT_TRUE(log_.made.empty());
    EXPECT_GT(fs::file_size(options_.export_model), 0u);
}

TEST_F(PlayerLoop, clone_mode_binds_the_photo_and_its_skin_tone) {
    const fs::path photo = fs::path(FAP_SHARED_DATA) / "faces" / "astronaut.png";
    if (!fs::exists(photo)) {
        GTEST_SKIP() << photo << " not available";
    }
    options_.fap_file = write_fap(animation(2, 25));
    options_.out = dir_ / "frames";
    options_.texture = photo;
    options_.texture_points = fs::path(FAP_TEST_DATA) / "astronaut_points.json";
    ASSERT_EQ(run().frames, 2);
    EXPECT_TRUE(log_.textured);
    // The clone is drawn through the render LOD, which keeps its photo (render_lod.hpp).
    const std::size_t full = player::make_default_head().triangle_count();
    EXPECT_LT(log_.draw_triangles, full * 9 / 10);
    EXPECT_GT(log_.draw_triangles, full / 2);
    const auto skin = [](const player::Look& l) {
        return l.parts[static_cast<std::size_t>(player::Part::Skin)].color;
    };
    EXPECT_NE(skin(log_.look), skin(player::default_look()));
}

}  // namespace
