// SPDX-License-Identifier: MIT
// fap_arkit_head: the built-in head (or a clone of a photo, or any face glTF with the MPEG-4
// feature point map) as glTF 2.0 with ARKit's 52 blendshapes as morph targets, each the face
// deformed by that name's FAPs (fap::avatar::arkit_target), names in mesh.extras.targetNames.
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "fap/avatar/vmc_mapping.hpp"
#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/program/log.hpp"
#include "fap/program/run_main.hpp"
#include "fap/program/shared_flags.hpp"
#include "fap/run_files.hpp"
#include "fap/stderr_capture.hpp"
#include "fap/texture_points.hpp"
#include "player/clone.hpp"
#include "player/deformer.hpp"
#include "player/gltf_io.hpp"
#include "player/head_model.hpp"

namespace {

std::vector<float> deformed(const player::Deformer& d, const player::FaceMesh& mesh,
                            const fap::FapFrame& f) {
    std::vector<float> pos(mesh.positions.size()), nrm(mesh.normals.size());
    d.apply(f, pos, nrm);
    return pos;
}

}  // namespace

int main(int argc, char** argv) {
    return fap::program::run_main("fap_arkit_head", argc, argv, [](int n, char** args) {
        CLI::App app{
                "fap_arkit_head: writes a face as glTF 2.0 (.glb / .gltf) with ARKit's 52 "
                "blendshapes as morph targets (mesh.extras.targetNames, Apple's spelling in "
                "UpperCamelCase as Unity and perfect-sync VMC senders use), each made by "
                "deforming the face with that name's FAPs (docs/avatar-interop.md)",
                "fap_arkit_head"};
        app.set_help_flag("-h,--help", "Print this help and exit");
        std::string out, model, texture, points, log_level = "info";
        app.add_option("--out", out, "The glTF to write (.glb binary, .gltf JSON)")->required();
        app.add_option(
                "--model", model,
                "A face glTF with the MPEG-4 feature point map instead of the built-in head");
        app.add_option("--texture", texture, "Clone: a frontal photo of the face");
        app.add_option("--texture-points", points, "Clone: the photo's feature points (JSON)");
        std::string targets_fap;
        app.add_option("--targets-fap", targets_fap,
                       "Also write a .fap with one frame per target, in order (its FAPs; frame "
                       "18, MouthClose, is JawOpen's jaw with the lips kept shut): render it with "
                       "player_node --fap for a contact sheet");
        fap::program::add_log_level_option(app, log_level);
        fap::program::parse_command_line(app, n, args);
        const fap::program::Log log("fap_arkit_head",
                                    fap::program::parse_log_level_option(log_level));
        if (texture.empty() != points.empty()) {
            throw fap::UsageError("--texture and --texture-points go together (clone)");
        }
        if (!model.empty() && !texture.empty()) {
            throw fap::UsageError("--model and --texture: one face, the built-in head is cloned");
        }
        const std::string ext = out.size() > 4 ? out.substr(out.size() - 4) : "";
        if (ext != ".glb" && !(out.size() > 5 && out.substr(out.size() - 5) == ".gltf")) {
            throw fap::UsageError("--out '" + out + "': expected a .glb or .gltf name");
        }
        fap::RunFiles files;
        files.input("--model", model);
        files.input("--texture", texture);
        files.input("--texture-points", points);
        files.output("--out", out, fap::OutputKind::File);
        files.output("--targets-fap", targets_fap);
        files.check();
        player::FaceMesh mesh =
                model.empty() ? player::make_default_head() : player::load_gltf(model);
        if (!texture.empty()) {
            cv::Mat photo;
            {
                const fap::StderrCapture png_warnings;  // libpng's iCCP chatter is not ours
                photo = cv::imread(texture, cv::IMREAD_COLOR);
            }
            if (photo.empty()) {
                throw fap::InputError("--texture '" + texture + "': not an image OpenCV reads");
            }
            player::Clone c = player::make_clone(mesh, photo, fap::read_texture_points(points));
            mesh = std::move(c.head);
            mesh.uvs = c.texture.uvs;
        }
        const player::Deformer d(mesh);
        const std::vector<float> neutral = deformed(d, mesh, fap::FapFrame{});
        std::vector<player::MorphTarget> targets;
        for (const auto name : fap::avatar::names(fap::avatar::NameSet::Arkit)) {
            std::vector<float> p = deformed(d, mesh, fap::avatar::arkit_target(name));
            // MouthClose is a corrective on JawOpen: the jaw open, the lips kept shut.
            const std::vector<float> from =
                    name == "MouthClose" ? deformed(d, mesh, fap::avatar::arkit_target("JawOpen"))
                                         : neutral;
            for (std::size_t i = 0; i < p.size(); ++i) {
                p[i] -= from[i];
            }
            targets.push_back({std::string(name), std::move(p)});
        }
        mesh.morph_targets = std::move(targets);
        player::write_gltf(mesh, out);
        if (!targets_fap.empty()) {
            fap::FapAnimation a;
            a.name = "arkit_targets";
            a.fps = 1;
            for (const auto name : fap::avatar::names(fap::avatar::NameSet::Arkit)) {
                a.frames.push_back(fap::avatar::arkit_target(name));
                a.frames.back().frame_number = static_cast<std::uint32_t>(a.frames.size() - 1);
            }
            fap::write_fap_file(targets_fap, a);
        }
        FAP_LOG(log, Info,
                "wrote '" << out << "': " << mesh.vertex_count() << " vertices, "
                          << mesh.triangle_count() << " triangles, " << mesh.morph_targets.size()
                          << " ARKit morph targets");
        return 0;
    });
}
