// One table type for every machine-readable result, rendered as CSV, JSON or
// Markdown with the same column names (the data vocabulary).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace stemcut {

enum class OutputFormat { kCsv, kJson, kMd, kText };
const char* ToString(OutputFormat format);
bool FromString(std::string_view name, OutputFormat* format);

// A cell: empty (null), a number, a count, a flag or text.
using Cell = std::variant<std::monostate, double, long long, bool, std::string>;

inline Cell OptionalCell(const std::optional<double>& value) {
  return value ? Cell(*value) : Cell(std::monostate{});
}

// An optional number as JSON: the number, or null.
inline nlohmann::json OptionalJson(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

// j[key] as an optional number: absent or null is nullopt.
inline std::optional<double> OptionalFromJson(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || j.at(key).is_null()) return std::nullopt;
  return j.at(key).get<double>();
}

struct OutputTable {
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;

  // Appends a row; it must have one cell per column. A NaN or infinite
  // number is stored as an empty cell.
  void AddRow(std::vector<Cell> cells);
};

// `table` without the columns every row leaves empty (all of them kept when
// there are no rows).
OutputTable WithoutEmptyColumns(const OutputTable& table);

// CSV with a header line; numbers with at most 15 significant digits (DBL_DIG:
// no floating-point noise such as 0.9000000000000001), null as an empty field.
std::string ToCsv(const OutputTable& table);
// An array of objects keyed by column name; null cells are JSON null.
nlohmann::json ToJsonRows(const OutputTable& table);
// A GitHub-flavoured Markdown table; numbers with `significant` digits.
std::string ToMarkdown(const OutputTable& table, int significant = 4);
// An HTML <table> (numbers right-aligned through class "num"), with `significant` digits.
std::string ToHtml(const OutputTable& table, int significant = 4);
// `text` with &, <, > and " escaped for HTML.
std::string HtmlEscape(std::string_view text);

}  // namespace stemcut
