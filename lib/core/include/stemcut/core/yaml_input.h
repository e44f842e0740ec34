// Strict reading of YAML configuration files: every error is an InputError
// naming the file, the line and the key. A file must hold one document whose
// root is a mapping; every key in it must be a plain name, given once
// (yaml-cpp alone would keep the first of two and ignore the second).
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

#include "stemcut/core/error.h"

namespace stemcut {

// The location of `node` (its line) under the dotted key name `key`.
SourceLocation YamlWhere(const std::string& path, const YAML::Node& node, const std::string& key);

// Loads `path` (at most kMaxConfigBytes; invalid UTF-8 read as Latin-1, see
// text.h), which must hold one YAML document, a mapping, with no duplicate or
// non-scalar keys anywhere.
YAML::Node LoadYamlMap(const std::string& path);

// `map` must be a mapping whose every key is in `known`; `prefix` (e.g.
// "timing.") names the section.
void CheckYamlKeys(const std::string& path, const YAML::Node& map, const std::string& prefix,
                   const std::set<std::string>& known);

// `node` must be a list (of `of`, for the message).
const YAML::Node& RequireYamlSequence(const std::string& path, const YAML::Node& node,
                                      const std::string& key, const char* of);

// Runs a reader's body, turning any YAML exception it lets through (a node
// of an unexpected kind, say) into an InputError at that node's line.
template <typename F>
auto WithYamlErrors(const std::string& path, F&& body) {
  try {
    return body();
  } catch (const YAML::Exception& e) {
    throw InputError({path, e.mark.line >= 0 ? e.mark.line + 1 : 0,
                      e.mark.column >= 0 ? e.mark.column + 1 : 0, ""},
                     "unexpected YAML structure: " + e.msg);
  }
}

// The value of `node` as T, or an InputError saying what was expected.
template <typename T>
T YamlAs(const std::string& path, const YAML::Node& node, const std::string& key,
         const char* expected) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(YamlWhere(path, node, key),
                     "expected " + std::string(expected) + " for '" + key + "', got '" +
                         (node.IsScalar() ? node.Scalar() : std::string("a non-scalar")) + "'");
  }
}

}  // namespace stemcut
