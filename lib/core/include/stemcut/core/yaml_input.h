// Strict reading of YAML configuration files: every error is an InputError
// naming the file, the line and the key.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

#include "stemcut/core/error.h"

namespace stemcut {

// The location of `node` (its line) under the dotted key name `key`.
SourceLocation YamlWhere(const std::string& path, const YAML::Node& node, const std::string& key);

// Loads `path`, which must hold a mapping.
YAML::Node LoadYamlMap(const std::string& path);

// Every key of `map` must be in `known`; `prefix` (e.g. "timing.") names the section.
void CheckYamlKeys(const std::string& path, const YAML::Node& map, const std::string& prefix,
                   const std::set<std::string>& known);

// The value of `node` as T, or an InputError saying what was expected.
template <typename T>
T YamlAs(const std::string& path, const YAML::Node& node, const std::string& key, const char* expected) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(YamlWhere(path, node, key),
                     "expected " + std::string(expected) + " for '" + key + "', got '" +
                         (node.IsScalar() ? node.Scalar() : std::string("a non-scalar")) + "'");
  }
}

}  // namespace stemcut
