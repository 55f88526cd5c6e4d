// SPDX-License-Identifier: MIT
// Shared flags: one help text and one check per flag, so the two nodes cannot drift apart.
#include "fap/program/shared_flags.hpp"

#include <algorithm>

#include "fap/error.hpp"

namespace fap::program {

void add_log_level_option(CLI::App& app, std::string& level) {
    app.add_option("--log-level", level, "error, warn, info or debug")->capture_default_str();
}

LogLevel parse_log_level_option(const std::string& level) {
    const auto l = log_level_named(level);
    if (!l) {
        throw UsageError("--log-level must be error, warn, info or debug, got '" + level + "'");
    }
    return *l;
}

void add_dds_options(CLI::App& app, int& domain, std::string& dds_config,
                     const std::string& help_prefix) {
    app.add_option("--dds-config", dds_config,
                   help_prefix +
                           "Cyclone DDS XML config (default: CYCLONEDDS_URI, else the built-in "
                           "loopback-only one)");
    app.add_option("--domain", domain, help_prefix + "DDS domain id (0..230)")
            ->capture_default_str();
}

void check_dds_options(const CLI::App& app, int domain, const std::string& dds_config) {
    if (domain < 0 || domain > 230) {
        throw UsageError("--domain must be in [0,230], got " + std::to_string(domain));
    }
    if (app.count("--dds-config") > 0 && dds_config.empty()) {
        throw UsageError("--dds-config needs a file name, got ''");
    }
}

void add_secure_option(CLI::App& app, std::string& secure_dir, const std::string& help_prefix) {
    app.add_option("--secure", secure_dir,
                   help_prefix +
                           "DDS Security (authenticated, access-controlled, encrypted) with the "
                           "files in DIR: identity_ca.pem, identity.pem, identity_key.pem, "
                           "permissions_ca.pem, governance.p7s, permissions.p7s "
                           "(scripts/make_security.sh makes test ones; default: off)")
            ->type_name("DIR");
}

void check_secure_option(const CLI::App& app, const std::string& secure_dir) {
    if (app.count("--secure") > 0 && secure_dir.empty()) {
        throw UsageError("--secure needs a directory, got ''");
    }
}

void check_face_id_option(const std::string& face_id) {
    const bool printable = std::all_of(face_id.begin(), face_id.end(),
                                       [](char ch) { return ch > ' ' && ch < 127; });
    if (face_id.empty() || face_id.size() > kMaxFaceIdLength || !printable) {
        throw UsageError("--face-id must be 1.." + std::to_string(kMaxFaceIdLength) +
                         " printable ASCII characters without spaces, got '" + face_id + "'");
    }
}

}  // namespace fap::program
