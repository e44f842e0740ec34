#include "stemcut/core/json_input.h"

#include <cmath>
#include <set>
#include <vector>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/text.h"

namespace stemcut {
namespace {

// Line and column (1-based) of byte `offset` of `text`.
std::pair<int, int> LineColumn(std::string_view text, size_t offset) {
  int line = 1, column = 1;
  for (size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

std::string Dotted(const std::string& where, const char* key) {
  return where.empty() ? key : where + "." + key;
}

}  // namespace

std::string JsonKindName(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::array:
      return "a list";
    case nlohmann::json::value_t::string:
      return "a string";
    case nlohmann::json::value_t::boolean:
      return "true or false";
    case nlohmann::json::value_t::binary:
      return "binary data";
    case nlohmann::json::value_t::discarded:
      return "nothing";
    default:
      return "a number";
  }
}

nlohmann::json ParseJson(std::string_view raw, const std::string& path) {
  const std::string text = ToValidUtf8(raw);
  // Keys seen in each open object, innermost last; a key twice is an error.
  std::vector<std::set<std::string>> open;
  std::string duplicate;
  const nlohmann::json::parser_callback_t check = [&](int, nlohmann::json::parse_event_t event,
                                                      nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (event == E::object_start) open.emplace_back();
    if (event == E::object_end && !open.empty()) open.pop_back();
    if (event == E::key && !open.empty() && duplicate.empty()) {
      const std::string key = parsed.get<std::string>();
      if (!open.back().insert(key).second) duplicate = key;
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, check);
  } catch (const nlohmann::json::parse_error& e) {
    const auto [line, column] = LineColumn(text, e.byte > 0 ? e.byte - 1 : 0);
    std::string what = e.what();
    const size_t colon = what.rfind(": ");
    throw InputError(
        {path, line, column, ""},
        "not valid JSON: " + (colon == std::string::npos ? what : what.substr(colon + 2)));
  } catch (const nlohmann::json::out_of_range& e) {
    throw InputError(InFile(path),
                     std::string("a number is beyond what a double holds (") + e.what() + ")");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(InFile(path), std::string("not valid JSON: ") + e.what());
  }
  if (!duplicate.empty())
    throw InputError(InFile(path), "the key '" + duplicate + "' is given twice in one object");
  return j;
}

nlohmann::json ReadJsonFile(const std::string& path, size_t max_bytes) {
  return ParseJson(ReadFile(path, max_bytes), path);
}

const nlohmann::json& JsonMember(const std::string& path, const nlohmann::json& object,
                                 const std::string& where, const char* key) {
  if (!object.is_object()) {
    throw InputError(InFile(path),
                     (where.empty() ? std::string("the document") : "'" + where + "'") +
                         " must be an object, got " + JsonKindName(object));
  }
  const auto it = object.find(key);
  if (it == object.end())
    throw InputError(InFile(path), "missing key '" + Dotted(where, key) + "'");
  return *it;
}

double JsonNumber(const std::string& path, const nlohmann::json& object, const std::string& where,
                  const char* key) {
  const nlohmann::json& v = JsonMember(path, object, where, key);
  if (!v.is_number()) {
    throw InputError(InFile(path),
                     "'" + Dotted(where, key) + "' must be a number, got " + JsonKindName(v));
  }
  const double x = v.get<double>();
  if (!std::isfinite(x))
    throw InputError(InFile(path), "'" + Dotted(where, key) + "' must be finite");
  return x;
}

int64_t JsonInteger(const std::string& path, const nlohmann::json& object, const std::string& where,
                    const char* key) {
  const nlohmann::json& v = JsonMember(path, object, where, key);
  if (!v.is_number_integer()) {
    throw InputError(InFile(path), "'" + Dotted(where, key) + "' must be a whole number, got " +
                                       (v.is_number() ? v.dump() : JsonKindName(v)));
  }
  if (v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)) {
    throw InputError(InFile(path), "'" + Dotted(where, key) + "' is too large");
  }
  return v.get<int64_t>();
}

std::string JsonString(const std::string& path, const nlohmann::json& object,
                       const std::string& where, const char* key) {
  const nlohmann::json& v = JsonMember(path, object, where, key);
  if (!v.is_string()) {
    throw InputError(InFile(path),
                     "'" + Dotted(where, key) + "' must be a string, got " + JsonKindName(v));
  }
  return v.get<std::string>();
}

bool JsonBool(const std::string& path, const nlohmann::json& object, const std::string& where,
              const char* key) {
  const nlohmann::json& v = JsonMember(path, object, where, key);
  if (!v.is_boolean()) {
    throw InputError(InFile(path),
                     "'" + Dotted(where, key) + "' must be true or false, got " + JsonKindName(v));
  }
  return v.get<bool>();
}

std::string DumpJson(const nlohmann::json& value, int indent) {
  return value.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string DumpJson(const nlohmann::ordered_json& value, int indent) {
  return value.dump(indent, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace stemcut
