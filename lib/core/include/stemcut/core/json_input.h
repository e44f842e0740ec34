// Strict reading and safe writing of JSON documents. Every reading error is
// an InputError naming the file and, where it has one, the line and column
// or the key: syntax errors, a key given twice in one object (nlohmann::json
// alone would keep the last), numbers beyond a double (1e999), and values of
// the wrong type.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace stemcut {

// Parses `text` (invalid UTF-8 read as Latin-1, see text.h); `path` is for messages.
nlohmann::json ParseJson(std::string_view text, const std::string& path);
// Reads (at most kMaxConfigBytes unless said otherwise) and parses a file.
nlohmann::json ReadJsonFile(const std::string& path, size_t max_bytes = size_t{4} << 20);

// Members of an object, each an InputError naming `path` and the dotted key
// when missing or of the wrong type. `where` is the object's own dotted key
// ("" for the root).
const nlohmann::json& JsonMember(const std::string& path, const nlohmann::json& object,
                                 const std::string& where, const char* key);
double JsonNumber(const std::string& path, const nlohmann::json& object, const std::string& where,
                  const char* key);
int64_t JsonInteger(const std::string& path, const nlohmann::json& object, const std::string& where,
                    const char* key);
std::string JsonString(const std::string& path, const nlohmann::json& object,
                       const std::string& where, const char* key);
bool JsonBool(const std::string& path, const nlohmann::json& object, const std::string& where,
              const char* key);
// The JSON type's name in messages: "a number", "a string", ...
std::string JsonKindName(const nlohmann::json& value);

// Runs a reader's body, turning any nlohmann::json exception it lets
// through into an InputError naming `path`.
template <typename F>
auto WithJsonErrors(const std::string& path, F&& body);

// Serialises with `indent` (no newline at the end); never throws: a string
// that is not valid UTF-8 (which ParseJson never yields) is written with the
// Unicode replacement character.
std::string DumpJson(const nlohmann::json& value, int indent = 2);
std::string DumpJson(const nlohmann::ordered_json& value, int indent = 2);

}  // namespace stemcut

#include "stemcut/core/error.h"

namespace stemcut {

template <typename F>
auto WithJsonErrors(const std::string& path, F&& body) {
  try {
    return body();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(InFile(path), std::string("unexpected JSON structure: ") + e.what());
  }
}

}  // namespace stemcut
