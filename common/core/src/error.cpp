// SPDX-License-Identifier: MIT
// Out-of-line part of FAP_REQUIRE, so the macro stays small at every call site.
#include "fap/error.hpp"

namespace fap::detail {

void throw_requirement(const char* cond, const char* file, int line, const std::string& hint) {
    std::ostringstream os;
    os << file << ":" << line << ": requirement failed: " << cond;
    if (!hint.empty()) {
        os << " (" << hint << ")";
    }
    throw std::logic_error(os.str());
}

}  // namespace fap::detail
