// The documentation's tables against the code's own tables, so that a number
// or a name that changes in the code fails here until the page says so too.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "stemcut/controller/alarms.h"
#include "stemcut/controller/controller.h"
#include "stemcut/controller/link.h"
#include "stemcut/controller/replies.h"
#include "stemcut/core/data_checks.h"
#include "stemcut/core/error.h"
#include "stemcut/core/vocabulary.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/params/schema.h"
#include "stemcut/sim/scene.h"
#include "stemcut/study/manifest.h"
#include "stemcut/tune/config.h"
#include "stemcut/video/timing.h"
#include "test_util.h"

namespace stemcut {
namespace {

std::string Read(const std::string& relative) {
  std::ifstream in(std::string(STEMCUT_SOURCE_DIR) + "/" + relative);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The rows of the first Markdown table after `heading`, as cells.
std::vector<std::vector<std::string>> Table(const std::string& page, const std::string& heading) {
  std::vector<std::vector<std::string>> rows;
  const size_t at = page.find(heading);
  if (at == std::string::npos) return rows;
  std::istringstream in(page.substr(at));
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    const bool row = !line.empty() && line[0] == '|';
    if (!row && inside) break;
    if (!row) continue;
    inside = true;
    if (line.find("---") != std::string::npos) continue;
    std::vector<std::string> cells;
    std::string cell;
    for (size_t i = 1; i < line.size(); ++i) {
      if (line[i] == '|') {
        const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
        cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
        cell.clear();
      } else {
        cell += line[i];
      }
    }
    rows.push_back(cells);
  }
  if (!rows.empty()) rows.erase(rows.begin());  // the header
  return rows;
}

// "kStopTakesPrecedence" → "stop_takes_precedence".
std::string Snake(const char* name) {
  std::string out;
  for (const char* c = name + 1; *c; ++c) {
    if (*c >= 'A' && *c <= 'Z') {
      if (!out.empty()) out += '_';
      out += static_cast<char>(*c - 'A' + 'a');
    } else {
      out += *c;
    }
  }
  return out;
}

// A numbered table (number | name | ...) against a code table of `count`
// rows whose ToString names each number.
template <typename Enum, typename ToString>
void ExpectNumbered(const std::vector<std::vector<std::string>>& rows, size_t count,
                    ToString to_string) {
  ASSERT_EQ(rows.size(), count);
  for (const auto& row : rows)
    EXPECT_EQ(row.at(1), to_string(static_cast<Enum>(std::stoi(row.at(0)))));
}

// A schema field's cells from column `at` on: name, type, unit, min, max.
void ExpectFieldCells(const std::vector<std::string>& row, size_t at, const params::FieldSpec& f) {
  ASSERT_GE(row.size(), at + 5) << f.name;
  EXPECT_EQ(row[at], f.name);
  EXPECT_EQ(row[at + 1], f.type == params::FieldType::kF32  ? "f32"
                         : f.type == params::FieldType::kU8 ? "u8"
                                                            : "u16");
  EXPECT_EQ(row[at + 2], f.unit) << f.name;
  EXPECT_FLOAT_EQ(std::stof(row[at + 3]), f.min_f32) << f.name;
  EXPECT_FLOAT_EQ(std::stof(row[at + 4]), f.max_f32) << f.name;
}

// The rules between parameter fields, numbered, against the schema's table.
void ExpectRuleRows(const std::vector<std::vector<std::string>>& rows) {
  size_t n_rules = 0;
#define STEMCUT_DOC_RULE(number, name, text) ++n_rules;
  STEMCUT_PARAM_RULES(STEMCUT_DOC_RULE)
#undef STEMCUT_DOC_RULE
  ExpectNumbered<params::Rule>(rows, n_rules, [](params::Rule r) { return params::ToString(r); });
}

const std::string kLink = Read("docs/link-protocol.md");

TEST(LinkProtocolPage, ReplyCodesMatchTheTable) {
  std::map<int, std::pair<std::string, std::string>> code;
#define STEMCUT_DOC_REPLY(number, name, text) code[number] = {Snake(#name), text};
  STEMCUT_REPLIES(STEMCUT_DOC_REPLY)
#undef STEMCUT_DOC_REPLY
  const auto rows = Table(kLink, "## Reply codes");
  ASSERT_EQ(rows.size(), code.size());
  for (const auto& row : rows) {
    const int n = std::stoi(row.at(0));
    ASSERT_TRUE(code.count(n)) << n;
    EXPECT_EQ(row.at(1), code[n].first) << n;
    // The page may shorten or extend a text, never contradict it: both begin alike.
    const std::string text = code[n].second;
    EXPECT_EQ(row.at(2).substr(0, std::min<size_t>(12, text.size())), text.substr(0, 12)) << n;
  }
}

TEST(LinkProtocolPage, CommandsStatesAndAlarmsMatchTheTables) {
  const auto commands = Table(kLink, "## Commands");
  size_t n_commands = 0;
#define STEMCUT_DOC_MESSAGE(number, name, text) ++n_commands;
  STEMCUT_MESSAGES(STEMCUT_DOC_MESSAGE)
#undef STEMCUT_DOC_MESSAGE
  ASSERT_EQ(commands.size(), n_commands);
  for (const auto& row : commands) {
    const int type = std::stoi(row.at(0), nullptr, 16);
    const char* name = controller::ToString(static_cast<controller::MessageType>(type));
    ASSERT_NE(name, nullptr) << row.at(0);
    EXPECT_EQ(row.at(1), name);
  }
  const auto states = Table(kLink, "## States");
  size_t n_states = 0;
#define STEMCUT_DOC_STATE(number, name, text) ++n_states;
  STEMCUT_STATES(STEMCUT_DOC_STATE)
#undef STEMCUT_DOC_STATE
  ExpectNumbered<controller::State>(states, n_states,
                                    [](controller::State s) { return controller::ToString(s); });
  const auto alarms = Table(kLink, "## Alarms");
  size_t n_alarms = 0;
#define STEMCUT_DOC_ALARM(number, name, text) ++n_alarms;
  STEMCUT_ALARMS(STEMCUT_DOC_ALARM)
#undef STEMCUT_DOC_ALARM
  ExpectNumbered<controller::Alarm>(alarms, n_alarms,
                                    [](controller::Alarm a) { return controller::ToString(a); });
}

TEST(LinkProtocolPage, TheBlobFieldsRulesAndStatusesMatchTheSchema) {
  const auto fields = Table(kLink, "## The parameter blob");
  ASSERT_EQ(fields.size(), params::FieldCount());
  for (size_t i = 0; i < fields.size(); ++i) {
    const params::FieldSpec& f = params::Fields()[i];
    EXPECT_EQ(std::stoul(fields[i].at(0)), i);
    ExpectFieldCells(fields[i], 1, f);
  }
  ExpectRuleRows(Table(kLink, "Rules between fields:"));
  for (const auto& row : Table(kLink, "Blob statuses")) {
    EXPECT_EQ(row.at(1), params::ToString(static_cast<params::BlobStatus>(std::stoi(row.at(0)))));
  }
  EXPECT_NE(kLink.find("payload length n = " + std::to_string(params::PayloadSize())),
            std::string::npos);
}

TEST(LinkProtocolPage, TheLimitsItQuotesAreTheCodes) {
  EXPECT_NE(kLink.find("protocol version (1) = " + std::to_string(controller::kProtocolVersion)),
            std::string::npos);
  EXPECT_NE(kLink.find("targets the controller holds (1) = " +
                       std::to_string(controller::config::kMaxTargets)),
            std::string::npos);
  EXPECT_NE(kLink.find("largest body (1) = " + std::to_string(controller::kMaxBody)),
            std::string::npos);
  EXPECT_NE(
      kLink.find("one frame carries up to " + std::to_string(controller::kMaxTargetsPerFrame)),
      std::string::npos);
  EXPECT_NE(
      kLink.find("keep **" + std::to_string(controller::kLinkWindow) + " requests in flight**"),
      std::string::npos);
  EXPECT_NE(kLink.find("longer than " + std::to_string(controller::kMaxFrame) + " bytes"),
            std::string::npos);
}

const std::string kChecks = Read("docs/data-checks-and-optimum.md");

TEST(DataChecksPage, EveryRuleWithItsItemAndThreshold) {
  const auto rows = Table(kChecks, "## Data checks");
  ASSERT_EQ(rows.size(), std::size(kDataChecks));
  for (size_t i = 0; i < rows.size(); ++i) {
    const DataCheckInfo& info = kDataChecks[i];
    EXPECT_EQ(rows[i].at(0), info.key);
    EXPECT_EQ(rows[i].at(1), info.item);
    EXPECT_EQ(std::stod(rows[i].at(2)), info.threshold) << info.key;
    EXPECT_EQ(rows[i].at(3), info.unit) << info.key;
  }
}

TEST(TimingPage, EverySettingWithItsDefaultRangeAndUnit) {
  const auto rows = Table(Read("docs/timing.md"), "## Settings");
  ASSERT_EQ(rows.size(), std::size(video::kTimingSettings));
  for (size_t i = 0; i < rows.size(); ++i) {
    const video::TimingSettingInfo& s = video::kTimingSettings[i];
    EXPECT_EQ(rows[i].at(0), s.key);
    EXPECT_EQ(std::stod(rows[i].at(1)), s.default_value) << s.key;
    const std::string range = rows[i].at(2);
    const size_t to = range.find(" to ");
    ASSERT_NE(to, std::string::npos) << s.key;
    EXPECT_EQ(std::stod(range.substr(0, to)), s.min) << s.key;
    EXPECT_EQ(std::stod(range.substr(to + 4)), s.max) << s.key;
    EXPECT_EQ(rows[i].at(3), s.unit) << s.key;
  }
}

// docs/manifest.md lists every key the manifest reader takes, in the
// reader's table's order, with its meaning.
TEST(ManifestPage, EveryKeyOfTheReadersTable) {
  const auto rows = Table(Read("docs/manifest.md"), "## Keys");
  ASSERT_EQ(rows.size(), std::size(study::kManifestKeys));
  for (size_t i = 0; i < rows.size(); ++i) {
    const study::ManifestKey& k = study::kManifestKeys[i];
    ASSERT_EQ(rows[i].size(), 3u);
    EXPECT_EQ(rows[i][0], k.section.empty() ? "(top)" : std::string(k.section)) << k.key;
    EXPECT_EQ(rows[i][1], k.key);
    EXPECT_EQ(rows[i][2], k.meaning) << k.key;
  }
}

// docs/parameter-set.md: the fields with type, unit, range, default and
// meaning, and the rules, as the schema has them.
TEST(ParameterSetPage, EveryFieldAndRuleOfTheSchema) {
  const std::string page = Read("docs/parameter-set.md");
  const auto rows = Table(page, "## Fields");
  ASSERT_EQ(rows.size(), params::FieldCount());
  for (size_t i = 0; i < rows.size(); ++i) {
    const params::FieldSpec& f = params::Fields()[i];
    ASSERT_EQ(rows[i].size(), 7u);
    ExpectFieldCells(rows[i], 0, f);
    EXPECT_FLOAT_EQ(std::stof(rows[i][5]), static_cast<float>(f.default_value)) << f.name;
    EXPECT_EQ(rows[i][6], f.meaning) << f.name;
  }
  ExpectRuleRows(Table(page, "## Rules between fields"));
  EXPECT_NE(page.find(std::string("\"schema\": \"") + paramio::kParamsJsonSchema +
                      "\", \"schema_version\": " + std::to_string(params::kSchemaVersion)),
            std::string::npos);
}

// Every key path of a YAML mapping ("laser.m2"; "fruit[].x_mm" for the
// mappings of a list), each once.
void KeyPaths(const YAML::Node& node, const std::string& prefix, std::set<std::string>* out) {
  for (const auto& kv : node) {
    const std::string key = prefix + kv.first.as<std::string>();
    if (kv.second.IsMap()) {
      KeyPaths(kv.second, key + ".", out);
    } else if (kv.second.IsSequence() && kv.second.size() > 0 && kv.second[0].IsMap()) {
      for (const auto& item : kv.second) KeyPaths(item, key + "[].", out);
    } else {
      out->insert(key);
    }
  }
}

// `file` without the key path `key` (from every item of a list for "a[].b").
void RemoveKey(YAML::Node file, const std::string& key) {
  const size_t dot = key.find('.');
  if (dot == std::string::npos) {
    file.remove(key);
    return;
  }
  std::string head = key.substr(0, dot);
  const std::string rest = key.substr(dot + 1);
  if (head.size() > 2 && head.compare(head.size() - 2, 2, "[]") == 0) {
    head.resize(head.size() - 2);
    for (YAML::Node item : file[head]) RemoveKey(item, rest);
    return;
  }
  RemoveKey(file[head], rest);
}

// The map that holds the dotted key ("cut_time.curve": the cut_time map), and
// the key's last part in *leaf.
YAML::Node ParentOf(YAML::Node file, const std::string& key, std::string* leaf) {
  YAML::Node node = file;
  size_t start = 0;
  for (size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1) {
    node.reset(node[key.substr(start, dot - start)]);
  }
  *leaf = key.substr(start);
  return node;
}

// A page's key table against its file's reader, by what the reader does: the
// page's keys are the shipped file's keys; a copy without a required key is
// refused naming it (a list item's as "fruit[0].x_mm"); one without an
// optional key is read; an extra key is refused. `paths` lists the keys whose
// values are paths relative to the file, made absolute in the copies.
template <typename Reader>
void ExpectConfigPage(const std::string& page, const std::string& heading,
                      const std::string& shipped, Reader read,
                      const std::vector<std::string>& paths = {},
                      const std::map<std::string, std::string>& absent = {}) {
  const auto rows = Table(Read(page), heading);
  ASSERT_GE(rows.size(), 5u) << heading;
  const std::string shipped_path = std::string(STEMCUT_SOURCE_DIR) + "/" + shipped;
  YAML::Node file = YAML::LoadFile(shipped_path);
  for (const std::string& key : paths) {
    std::string leaf;
    YAML::Node node = ParentOf(file, key, &leaf);
    node[leaf] =
        (std::filesystem::path(shipped_path).parent_path() / node[leaf].as<std::string>()).string();
  }
  std::set<std::string> in_file, on_page;
  KeyPaths(file, "", &in_file);
  for (const auto& row : rows) on_page.insert(row.at(0));
  // The optional keys the shipped file leaves out: the file with them added
  // (each with a value in YAML) is the file the rest of the test checks.
  for (const auto& [key, value] : absent) {
    EXPECT_EQ(in_file.count(key), 0u) << key << " is in " << shipped;
    std::string leaf;
    YAML::Node node = ParentOf(file, key, &leaf);
    node[leaf] = YAML::Load(value);
    in_file.insert(key);
  }
  EXPECT_EQ(on_page, in_file) << heading;
  // A folder of its own per page: the pages' tests run in parallel.
  std::string folder = "configs_page_" + shipped;
  for (char& c : folder) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  const auto dir = stemcut::testing::ScratchDir(folder);
  for (const auto& row : rows) {
    const std::string& key = row.at(0);
    YAML::Node copy = YAML::Clone(file);
    RemoveKey(copy, key);
    std::string named = key;
    if (const size_t at = named.find("[]"); at != std::string::npos) named.replace(at, 2, "[0]");
    YAML::Emitter emitter;
    emitter << copy;
    const std::string path = stemcut::testing::WriteText(dir / "without.yaml", emitter.c_str());
    const bool required = row.at(2) == "yes";
    try {
      read(path);
      EXPECT_FALSE(required) << key
                             << " is required on the page, but the reader reads a file without it";
    } catch (const InputError& e) {
      EXPECT_TRUE(required) << key << " is optional on the page, but: " << e.what();
      EXPECT_NE(std::string(e.what()).find("'" + named + "'"), std::string::npos) << e.what();
    }
  }
  YAML::Node extra = YAML::Clone(file);
  extra["not_a_key"] = 1;
  YAML::Emitter emitter;
  emitter << extra;
  EXPECT_THROW(read(stemcut::testing::WriteText(dir / "extra.yaml", emitter.c_str())), InputError);
}

TEST(ConfigsPage, OpticsKeysAreTheReadersKeys) {
  ExpectConfigPage("docs/configs.md", "## optics.yaml", "data/config/optics.yaml",
                   [](const std::string& p) { tune::ReadOpticsConfig(p); });
}

TEST(ConfigsPage, HarvesterKeysAreTheReadersKeys) {
  ExpectConfigPage("docs/configs.md", "## harvester.yaml", "data/config/harvester.yaml",
                   [](const std::string& p) { tune::ReadHarvesterConfig(p); });
}

TEST(ScenePage, EveryKeyOfTheSceneReader) {
  ExpectConfigPage("docs/scene.md", "## Keys", "data/sim/scene.yaml",
                   [](const std::string& p) { sim::LoadScene(p); }, {"params", "tuned_params"},
                   {{"gantry.max_speed_mm_s", "[200, 200, 150]"},
                    {"gantry.max_accel_mm_s2", "[1000, 1000, 800]"}});
}

// data/README.md: the column and experiment tables, as the vocabulary has them.
TEST(VocabularyPage, EveryColumnAndExperiment) {
  const std::string page = Read("data/README.md");
  const auto columns = Table(page, "## Columns");
  ASSERT_EQ(columns.size(), col::kAll.size());
  for (size_t i = 0; i < columns.size(); ++i)
    EXPECT_EQ(columns[i].at(0), "`" + std::string(col::kAll[i]) + "`");
  const auto experiments = Table(page, "## Experiments");
  ASSERT_EQ(experiments.size(), kAllExperiments.size());
  for (size_t i = 0; i < experiments.size(); ++i) {
    EXPECT_EQ(experiments[i].at(0), "`" + std::string(ToString(kAllExperiments[i])) + "`");
    EXPECT_EQ(experiments[i].at(2),
              MeasuresPierce(kAllExperiments[i]) ? "`pierce_time_s`" : "`cut_time_s`");
  }
}

}  // namespace
}  // namespace stemcut
