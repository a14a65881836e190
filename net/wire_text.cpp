#include "net/wire_text.h"

namespace sparring::net {
namespace {

// Decodes the code point at text[i]; its length in `length`, or 0 if the bytes there
// are not a valid, shortest UTF-8 sequence.
char32_t decodeAt(std::string_view text, size_t i, size_t& length) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b0 = byte(i);
  length = 0;
  if (b0 < 0x80) return length = 1, b0;
  size_t n;
  char32_t cp, least;
  if ((b0 & 0xe0) == 0xc0) n = 2, cp = b0 & 0x1f, least = 0x80;
  else if ((b0 & 0xf0) == 0xe0) n = 3, cp = b0 & 0x0f, least = 0x800;
  else if ((b0 & 0xf8) == 0xf0) n = 4, cp = b0 & 0x07, least = 0x10000;
  else return 0;
  if (i + n > text.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xc0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3f);
  }
  if (cp < least || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
  length = n;
  return cp;
}

bool reorders(char32_t cp) {
  return cp == 0x061c || cp == 0x200e || cp == 0x200f || (cp >= 0x202a && cp <= 0x202e) ||
         (cp >= 0x2066 && cp <= 0x2069);
}

}  // namespace

std::string wireTextProblem(std::string_view text) {
  for (size_t i = 0; i < text.size();) {
    size_t n;
    const char32_t cp = decodeAt(text, i, n);
    const std::string at = " at byte " + std::to_string(i);
    if (n == 0) return "not valid UTF-8" + at;
    if (cp < 0x20 || cp == 0x7f || (cp >= 0x80 && cp <= 0x9f)) return "a control character" + at;
    if (reorders(cp)) return "a bidirectional control character" + at;
    i += n;
  }
  return {};
}

std::string cleanedWireText(std::string_view text, size_t maxBytes) {
  std::string out;
  for (size_t i = 0; i < text.size();) {
    size_t n;
    const char32_t cp = decodeAt(text, i, n);
    const bool clean = n > 0 && !(cp < 0x20 || cp == 0x7f || (cp >= 0x80 && cp <= 0x9f)) && !reorders(cp);
    const size_t length = clean ? n : 1;
    if (out.size() + (clean ? n : 1) > maxBytes) break;
    if (clean) out.append(text.substr(i, n));
    else out += '?';
    i += n > 0 ? n : length;
  }
  return out;
}

std::string_view truncateUtf8(std::string_view text, size_t maxBytes) {
  if (text.size() <= maxBytes) return text;
  size_t end = maxBytes;
  while (end > 0 && (static_cast<unsigned char>(text[end]) & 0xc0) == 0x80) --end;  // inside a sequence
  return text.substr(0, end);
}

std::string quotedForLog(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace sparring::net
