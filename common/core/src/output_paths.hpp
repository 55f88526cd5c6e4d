// SPDX-License-Identifier: MIT
// Path helpers shared by the atomic writer and the run's file list (private to fap_core).
#pragma once

#include <filesystem>

namespace fap::detail {

/// "frames/" names the folder "frames": the same path without its trailing separator.
inline std::filesystem::path without_trailing_separator(std::filesystem::path p) {
    return p.has_filename() ? p : p.parent_path();
}

/// `p` with the symbolic links of its last part followed, also when the last one points to
/// nothing yet (writing there creates the file the link names). Stops after 40 links (a loop);
/// the result is then still a link.
inline std::filesystem::path follow_links(std::filesystem::path p) {
    for (int hops = 0; hops < 40; ++hops) {
        std::error_code ec;
        if (!std::filesystem::is_symlink(std::filesystem::symlink_status(p, ec))) {
            return p;
        }
        const std::filesystem::path to = std::filesystem::read_symlink(p, ec);
        if (ec) {
            return p;
        }
        p = to.is_absolute() ? to : p.parent_path() / to;
    }
    return p;
}

}  // namespace fap::detail
