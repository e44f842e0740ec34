// Text as stemcut reads and reports it.
//
// Input text is UTF-8. A byte sequence that is not valid UTF-8 is taken as
// Latin-1 (ISO 8859-1: what spreadsheets on many systems save, "é" as the
// byte 0xE9) and converted to UTF-8, so one file gives the same text in every
// output format (CSV, Markdown, JSON, HTML). data/README.md says so too.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace stemcut {

// True when `text` is valid UTF-8 (no overlong forms, no surrogates, ≤ U+10FFFF).
bool IsValidUtf8(std::string_view text);
// `text` with every byte that is not part of a valid UTF-8 sequence read as
// Latin-1 and encoded as UTF-8; valid text is returned unchanged.
std::string ToValidUtf8(std::string_view text);
// For a one-line message: control characters (NUL, newlines, escapes ...)
// shown as \xNN, invalid UTF-8 converted as above, and text longer than
// `max_chars` bytes cut with "...".
std::string Printable(std::string_view text, size_t max_chars = 200);
// Base64 (RFC 4648, with padding) of `bytes`: images inlined as data: URIs.
std::string Base64(std::string_view bytes);

}  // namespace stemcut
