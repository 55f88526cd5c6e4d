// SPDX-License-Identifier: MIT
// Text from outside (a file's bytes, a flag's value) made safe to print in a message.
#pragma once

#include <string>
#include <string_view>

namespace fap {

/// `text` safe to print on a terminal: every control byte (below 0x20, and 0x7f, newlines and
/// tabs included) and a C1 control in UTF-8 (U+0080..U+009F) are written as \xHH, so bytes from
/// a file never move the cursor, set a title or break a message into lines. Anything else,
/// Latin-1 and other UTF-8 included, is kept as is.
[[nodiscard]] std::string printable(std::string_view text);

}  // namespace fap
