// The documentation's tables against the code's own tables, so that a number
// or a name that changes in the code fails here until the page says so too.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "stemcut/controller/alarms.h"
#include "stemcut/core/data_checks.h"
#include "stemcut/controller/controller.h"
#include "stemcut/controller/link.h"
#include "stemcut/controller/replies.h"
#include "stemcut/params/schema.h"
#include "stemcut/study/manifest.h"
#include "stemcut/video/timing.h"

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
  ASSERT_EQ(states.size(), n_states);
  for (const auto& row : states) {
    EXPECT_EQ(row.at(1), controller::ToString(static_cast<controller::State>(std::stoi(row.at(0)))));
  }
  const auto alarms = Table(kLink, "## Alarms");
  size_t n_alarms = 0;
#define STEMCUT_DOC_ALARM(number, name, text) ++n_alarms;
  STEMCUT_ALARMS(STEMCUT_DOC_ALARM)
#undef STEMCUT_DOC_ALARM
  ASSERT_EQ(alarms.size(), n_alarms);
  for (const auto& row : alarms) {
    EXPECT_EQ(row.at(1), controller::ToString(static_cast<controller::Alarm>(std::stoi(row.at(0)))));
  }
}

TEST(LinkProtocolPage, TheBlobFieldsRulesAndStatusesMatchTheSchema) {
  const auto fields = Table(kLink, "## The parameter blob");
  ASSERT_EQ(fields.size(), params::FieldCount());
  for (size_t i = 0; i < fields.size(); ++i) {
    const params::FieldSpec& f = params::Fields()[i];
    EXPECT_EQ(std::stoul(fields[i].at(0)), i);
    EXPECT_EQ(fields[i].at(1), f.name);
    EXPECT_EQ(fields[i].at(2), f.type == params::FieldType::kF32 ? "f32" : f.type == params::FieldType::kU8 ? "u8" : "u16");
    EXPECT_EQ(fields[i].at(3), f.unit);
    EXPECT_FLOAT_EQ(std::stof(fields[i].at(4)), f.min_f32) << f.name;
    EXPECT_FLOAT_EQ(std::stof(fields[i].at(5)), f.max_f32) << f.name;
  }
  const auto rules = Table(kLink, "Rules between fields:");
  size_t n_rules = 0;
#define STEMCUT_DOC_RULE(number, name, text) ++n_rules;
  STEMCUT_PARAM_RULES(STEMCUT_DOC_RULE)
#undef STEMCUT_DOC_RULE
  ASSERT_EQ(rules.size(), n_rules);
  for (const auto& row : rules) {
    EXPECT_EQ(row.at(1), params::ToString(static_cast<params::Rule>(std::stoi(row.at(0)))));
  }
  for (const auto& row : Table(kLink, "Blob statuses")) {
    EXPECT_EQ(row.at(1), params::ToString(static_cast<params::Status>(std::stoi(row.at(0)))));
  }
  EXPECT_NE(kLink.find("payload length n = " + std::to_string(params::PayloadSize())), std::string::npos);
}

TEST(LinkProtocolPage, TheLimitsItQuotesAreTheCodes) {
  EXPECT_NE(kLink.find("protocol version (1) = " + std::to_string(controller::kProtocolVersion)), std::string::npos);
  EXPECT_NE(kLink.find("targets the controller holds (1) = " + std::to_string(controller::config::kMaxTargets)),
            std::string::npos);
  EXPECT_NE(kLink.find("largest body (1) = " + std::to_string(controller::kMaxBody)), std::string::npos);
  EXPECT_NE(kLink.find("one frame carries up to " + std::to_string(controller::kMaxTargetsPerFrame)),
            std::string::npos);
  EXPECT_NE(kLink.find("keep **" + std::to_string(controller::kLinkWindow) + " requests in flight**"),
            std::string::npos);
  EXPECT_NE(kLink.find("longer than " + std::to_string(controller::kMaxFrame) + " bytes"), std::string::npos);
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

}  // namespace
}  // namespace stemcut
