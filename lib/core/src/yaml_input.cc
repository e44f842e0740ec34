#include "stemcut/core/yaml_input.h"

#include <map>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/text.h"

namespace stemcut {
namespace {

std::string KindName(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Scalar: return "'" + node.Scalar() + "'";
    case YAML::NodeType::Null: return "nothing";
    default: return "an undefined value";
  }
}

// Every mapping in the tree: keys are plain scalars, none twice.
void CheckTree(const std::string& path, const YAML::Node& node, const std::string& where) {
  if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i) CheckTree(path, node[i], where + "[" + std::to_string(i) + "]");
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> seen;  // key → its line
  for (const auto& item : node) {
    const YAML::Node& key = item.first;
    if (!key.IsScalar()) {
      const YAML::Mark m = key.Mark();
      throw InputError({path, m.line + 1, m.column + 1, where}, "a key must be a plain name, not " + KindName(key));
    }
    const std::string name = key.Scalar();
    const std::string dotted = where.empty() ? name : where + "." + name;
    const auto [at, fresh] = seen.emplace(name, key.Mark().line + 1);
    if (!fresh) {
      throw InputError({path, key.Mark().line + 1, key.Mark().column + 1, dotted},
                       "duplicate key '" + dotted + "' (first given at line " + std::to_string(at->second) + ")");
    }
    CheckTree(path, item.second, dotted);
  }
}

}  // namespace

SourceLocation YamlWhere(const std::string& path, const YAML::Node& node, const std::string& key) {
  const YAML::Mark mark = node.Mark();
  return {path, mark.line >= 0 ? mark.line + 1 : 0, 0, key};
}

YAML::Node LoadYamlMap(const std::string& path) {
  const std::string text = ToValidUtf8(ReadFile(path, kMaxConfigBytes));
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    throw InputError({path, e.mark.line + 1, e.mark.column + 1, ""}, "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError({path, e.mark.line + 1, e.mark.column + 1, ""}, "cannot read as YAML: " + e.msg);
  }
  if (documents.empty()) throw InputError(InFile(path), "is empty; expected a YAML mapping of keys");
  if (documents.size() > 1) {
    throw InputError({path, documents[1].Mark().line + 1, 0, ""},
                     "holds " + std::to_string(documents.size()) + " YAML documents ('---'); expected one");
  }
  const YAML::Node root = documents[0];
  if (!root.IsMap()) throw InputError(InFile(path), "expected a YAML mapping of keys, got " + KindName(root));
  CheckTree(path, root, "");
  return root;
}

void CheckYamlKeys(const std::string& path, const YAML::Node& map, const std::string& prefix,
                   const std::set<std::string>& known) {
  if (!map.IsMap()) {
    const std::string name = prefix.empty() ? "the file" : "'" + prefix.substr(0, prefix.size() - 1) + "'";
    throw InputError(YamlWhere(path, map, prefix.empty() ? "" : prefix.substr(0, prefix.size() - 1)),
                     "expected a mapping of keys for " + name + ", got " + KindName(map));
  }
  for (const auto& item : map) {
    const std::string key = item.first.as<std::string>();
    if (known.count(key)) continue;
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + prefix + k;
    throw InputError(YamlWhere(path, item.first, prefix + key),
                     "unknown key '" + prefix + key + "'; expected one of " + list);
  }
}

const YAML::Node& RequireYamlSequence(const std::string& path, const YAML::Node& node, const std::string& key,
                                      const char* of) {
  if (!node.IsSequence()) {
    throw InputError(YamlWhere(path, node, key), "expected a list of " + std::string(of) + " for '" + key + "', got " +
                                                     KindName(node));
  }
  return node;
}

}  // namespace stemcut
