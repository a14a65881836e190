#pragma once
// Text that crosses the wire (names, refusals, results) and ends up in logs and on
// screens: valid UTF-8 that prints as it reads. No control characters (C0, DEL, C1),
// no bidirectional overrides or isolates (which reorder what follows them on a
// screen), no overlong forms, surrogates or code points past U+10FFFF.
#include <string>
#include <string_view>

namespace sparring::net {

// Empty if the text is clean, else what is wrong with it and at which byte.
std::string wireTextProblem(std::string_view text);
inline bool isCleanWireText(std::string_view text) { return wireTextProblem(text).empty(); }

// The longest prefix of at most maxBytes that ends on a whole code point.
std::string_view truncateUtf8(std::string_view text, size_t maxBytes);

// The text with each code point that is not clean replaced by '?' (an invalid byte
// counts as one), cut at maxBytes on a whole code point: what a name becomes on the wire.
std::string cleanedWireText(std::string_view text, size_t maxBytes);

// For a log line: in double quotes, with '"' and '\' escaped, so that a name cannot
// close its quotes and forge the fields after it.
std::string quotedForLog(std::string_view text);

}  // namespace sparring::net
