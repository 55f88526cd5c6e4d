// SPDX-License-Identifier: MIT
// Error types shared by every fapcast library: bad outside input vs. programming errors.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace fap {

/// Bad input from outside (a file, a flag, a stream). The message names the thing, the value found
/// and what was expected. Nodes print it and exit 1.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A command-line usage error. Nodes print it and exit 2.
class UsageError : public InputError {
public:
    using InputError::InputError;
};

namespace detail {
[[noreturn]] void throw_requirement(const char* cond, const char* file, int line,
                                    const std::string& hint);
}  // namespace detail

}  // namespace fap

/// Contract check for bugs: throws std::logic_error naming the condition, file and line, plus a
/// hint that says how to fix the call. `hint` may be a stream expression: FAP_REQUIRE(n > 0, "n="
/// << n).
#define FAP_REQUIRE(cond, hint)                                                                 \
    do {                                                                                        \
        if (!(cond)) {                                                                          \
            std::ostringstream fap_require_os_;                                                 \
            fap_require_os_ << hint;                                                            \
            ::fap::detail::throw_requirement(#cond, __FILE__, __LINE__, fap_require_os_.str()); \
        }                                                                                       \
    } while (false)
