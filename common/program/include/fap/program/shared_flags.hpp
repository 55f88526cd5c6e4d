// SPDX-License-Identifier: MIT
// The command-line flags both nodes share (--log-level, --domain, --dds-config) and their checks.
#pragma once

#include <CLI/CLI.hpp>
#include <cstddef>
#include <string>

#include "fap/program/log.hpp"

namespace fap::program {

/// Adds "--log-level error|warn|info|debug" bound to `level` (its value is the default shown).
void add_log_level_option(CLI::App& app, std::string& level);
/// The LogLevel named by --log-level. Throws UsageError naming the flag and the value.
[[nodiscard]] LogLevel parse_log_level_option(const std::string& level);

/// Adds "--dds-config FILE" and "--domain N"; `help_prefix` marks the mode they belong to
/// (e.g. "Live: "), empty when they always apply.
void add_dds_options(CLI::App& app, int& domain, std::string& dds_config,
                     const std::string& help_prefix = "");
/// After parsing: throws UsageError for a --domain outside 0..230 or an empty --dds-config.
void check_dds_options(const CLI::App& app, int domain, const std::string& dds_config);

/// Adds "--secure DIR" (DDS Security: authentication, access control, encryption; the help
/// lists the files DIR must hold) bound to `secure_dir`; `help_prefix` as for add_dds_options.
void add_secure_option(CLI::App& app, std::string& secure_dir, const std::string& help_prefix = "");
/// After parsing: throws UsageError for an empty --secure. The files themselves are checked
/// when the participant is created (fap::transport::security_files, an InputError naming them).
void check_secure_option(const CLI::App& app, const std::string& secure_dir);

/// Throws UsageError naming --face-id and the value unless it is a face id a DDS stream takes:
/// 1..kMaxFaceIdLength printable ASCII characters without spaces (fap::transport's rule).
inline constexpr std::size_t kMaxFaceIdLength = 64;
void check_face_id_option(const std::string& face_id);

}  // namespace fap::program
