// SPDX-License-Identifier: MIT
#include "fap/read_file.hpp"

#include <cerrno>
#include <fstream>
#include <sstream>
#include <system_error>

#include "fap/error.hpp"

namespace fap {

std::string read_file(const std::filesystem::path& path, std::string_view what) {
    const auto fail = [&](const std::string& why) {
        return InputError("cannot read " + std::string(what) + " '" + path.string() + "': " + why);
    };
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        throw fail("it is a directory, not a file");
    }
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw fail(errno != 0 ? std::generic_category().message(errno) : "it cannot be opened");
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) {
        throw fail("a read failed");
    }
    return ss.str();
}

}  // namespace fap
