// Numbered lists kept as X-macro tables of (number, name, text) — alarms,
// replies, states, messages, parameter rules — turned into a lookup of their
// texts by one helper, so each table is the list's only source. Freestanding.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stemcut {

struct CodeText {
  uint8_t number;
  const char* text;
};

// One table row as a CodeText initialiser: TABLE(STEMCUT_CODE_TEXT).
#define STEMCUT_CODE_TEXT(number, name, text) {static_cast<uint8_t>(number), text},

template <size_t N>
constexpr const char* LookUpCode(const CodeText (&table)[N], uint8_t number, const char* fallback) {
  for (const CodeText& row : table) {
    if (row.number == number) return row.text;
  }
  return fallback;
}

}  // namespace stemcut
