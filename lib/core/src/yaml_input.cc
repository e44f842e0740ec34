#include "stemcut/core/yaml_input.h"

namespace stemcut {

SourceLocation YamlWhere(const std::string& path, const YAML::Node& node, const std::string& key) {
  const YAML::Mark mark = node.Mark();
  return {path, mark.line >= 0 ? mark.line + 1 : 0, 0, key};
}

YAML::Node LoadYamlMap(const std::string& path) {
  try {
    YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) throw InputError(InFile(path), "expected a YAML mapping of keys");
    return root;
  } catch (const YAML::BadFile&) {
    throw InputError(InFile(path), "cannot open file for reading");
  } catch (const YAML::ParserException& e) {
    throw InputError({path, e.mark.line + 1, e.mark.column + 1, ""}, "YAML syntax error: " + e.msg);
  }
}

void CheckYamlKeys(const std::string& path, const YAML::Node& map, const std::string& prefix,
                   const std::set<std::string>& known) {
  for (const auto& item : map) {
    const std::string key = item.first.as<std::string>();
    if (known.count(key)) continue;
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + prefix + k;
    throw InputError(YamlWhere(path, item.first, prefix + key),
                     "unknown key '" + prefix + key + "'; expected one of " + list);
  }
}

}  // namespace stemcut
