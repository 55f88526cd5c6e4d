// SPDX-License-Identifier: MIT
// Reading a whole input file with an error that names it and says what is wrong.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace fap {

/// The bytes of `path`. Throws InputError "cannot read <what> '<path>': <why>", where why is
/// the system's reason (no such file, permission denied) or "it is a directory" (which an
/// ifstream would read as an empty file). `what` names the kind of file: ".fap file".
[[nodiscard]] std::string read_file(const std::filesystem::path& path, std::string_view what);

}  // namespace fap
