#include "stemcut/core/yaml_input.h"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <map>
#include <sstream>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/text.h"

namespace stemcut {
namespace {

std::string KindName(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Null:
      return "nothing";
    default:
      return "an undefined value";
  }
}

// Every mapping in the tree: keys are plain scalars, none twice.
void CheckTree(const std::string& path, const YAML::Node& node, const std::string& where) {
  if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i)
      CheckTree(path, node[i], where + "[" + std::to_string(i) + "]");
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> seen;  // key → its line
  for (const auto& item : node) {
    const YAML::Node& key = item.first;
    if (!key.IsScalar()) {
      const YAML::Mark m = key.Mark();
      throw InputError({path, m.line + 1, m.column + 1, where},
                       "a key must be a plain name, not " + KindName(key));
    }
    const std::string name = key.Scalar();
    const std::string dotted = where.empty() ? name : where + "." + name;
    const auto [at, fresh] = seen.emplace(name, key.Mark().line + 1);
    if (!fresh) {
      throw InputError({path, key.Mark().line + 1, key.Mark().column + 1, dotted},
                       "duplicate key '" + dotted + "' (first given at line " +
                           std::to_string(at->second) + ")");
    }
    CheckTree(path, item.second, dotted);
  }
}

}  // namespace

SourceLocation YamlWhere(const std::string& path, const YAML::Node& node, const std::string& key) {
  try {
    const YAML::Mark mark = node.Mark();
    return {path, mark.line >= 0 ? mark.line + 1 : 0, 0, key};
  } catch (const YAML::InvalidNode&) {  // a missing key's node has no place in the file
    return {path, 0, 0, key};
  }
}

namespace {

// yaml-cpp 0.7's LoadAll never returns on a document whose first token is a
// ',' (it allocates nodes until memory runs out): such a document is refused
// here, at its line and column, before the parser sees it.
void RefuseLeadingComma(const std::string& path, const std::string& text) {
  bool document_start = true;
  int line = 0;
  size_t begin = 0;
  while (begin <= text.size()) {
    const size_t end = std::min(text.find('\n', begin), text.size());
    std::string_view l(text.data() + begin, end - begin);
    ++line;
    size_t column = l.find_first_not_of(" \t\r");
    if (column != std::string_view::npos && l[column] != '#' && l[column] != '%') {
      if (l.substr(column, 3) == "...") {
        document_start = true;
        column = std::string_view::npos;
      } else if (l.substr(column, 3) == "---") {
        document_start = true;
        column = l.find_first_not_of(" \t\r", column + 3);
      }
      if (column != std::string_view::npos && l[column] != '#' && document_start) {
        if (l[column] == ',') {
          throw InputError({path, line, static_cast<int>(column) + 1, ""},
                           "YAML syntax error: a document cannot begin with ','");
        }
        document_start = false;
      }
    }
    begin = end + 1;
  }
}

// Sees the parser's events of one document, keeping where it starts.
class DocumentProbe : public YAML::EventHandler {
 public:
  YAML::Mark start;
  void OnDocumentStart(const YAML::Mark& mark) override { start = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

}  // namespace

YAML::Node LoadYamlMap(const std::string& path) {
  const std::string text = ToValidUtf8(ReadFile(path, kMaxConfigBytes));
  RefuseLeadingComma(path, text);
  // The first document, then whether there is a second: one more call of
  // the parser, never YAML::LoadAll, which on some malformed input produces
  // empty documents without end.
  YAML::Node root;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentProbe first, second;
    if (!parser.HandleNextDocument(first))
      throw InputError(InFile(path), "is empty; expected a YAML mapping of keys");
    if (parser.HandleNextDocument(second)) {
      throw InputError({path, second.start.line + 1, 0, ""},
                       "holds more than one YAML document ('---', or content after the end of the "
                       "first); expected one");
    }
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError({path, e.mark.line + 1, e.mark.column + 1, ""}, "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError({path, e.mark.line + 1, e.mark.column + 1, ""},
                     "cannot read as YAML: " + e.msg);
  }
  if (!root.IsMap())
    throw InputError(InFile(path), "expected a YAML mapping of keys, got " + KindName(root));
  CheckTree(path, root, "");
  return root;
}

void CheckYamlKeys(const std::string& path, const YAML::Node& map, const std::string& prefix,
                   const std::set<std::string>& known) {
  if (!map.IsMap()) {
    const std::string name =
        prefix.empty() ? "the file" : "'" + prefix.substr(0, prefix.size() - 1) + "'";
    throw InputError(
        YamlWhere(path, map, prefix.empty() ? "" : prefix.substr(0, prefix.size() - 1)),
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

const YAML::Node& RequireYamlSequence(const std::string& path, const YAML::Node& node,
                                      const std::string& key, const char* of) {
  if (!node.IsSequence()) {
    throw InputError(YamlWhere(path, node, key), "expected a list of " + std::string(of) +
                                                     " for '" + key + "', got " + KindName(node));
  }
  return node;
}

}  // namespace stemcut
