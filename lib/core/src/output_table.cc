#include "stemcut/core/output_table.h"

#include <cmath>
#include <stdexcept>

#include "stemcut/core/csv.h"
#include "stemcut/core/enum_names.h"
#include "stemcut/core/number.h"

namespace stemcut {
namespace {

template <typename... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <typename... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

// CSV numbers: 15 significant digits (DBL_DIG), every decimal a double holds
// faithfully, without the last-bit noise of arithmetic (0.9000000000000001
// is written 0.9); JSON keeps the exact double.
constexpr int kCsvSignificantDigits = 15;

std::string CellText(const Cell& cell, int significant) {
  return std::visit(Overloaded{[](std::monostate) { return std::string(); },
                               [&](double v) {
                                 return significant > 0 ? FormatSignificant(v, significant)
                                                        : FormatShortest(v);
                               },
                               [](long long v) { return std::to_string(v); },
                               [](bool v) { return std::string(v ? "true" : "false"); },
                               [](const std::string& v) { return v; }},
                    cell);
}

}  // namespace

const char* ToString(OutputFormat format) {
  switch (format) {
    case OutputFormat::kCsv:
      return "csv";
    case OutputFormat::kJson:
      return "json";
    case OutputFormat::kMd:
      return "md";
    case OutputFormat::kText:
      return "text";
  }
  return "unknown";
}

bool FromString(std::string_view name, OutputFormat* format) {
  return FromStringIn<OutputFormat>(
      {OutputFormat::kCsv, OutputFormat::kJson, OutputFormat::kMd, OutputFormat::kText}, name,
      format);
}

void OutputTable::AddRow(std::vector<Cell> cells) {
  // A number that is not finite is not a result: it is stored as an empty
  // cell (CSV empty, JSON null), never as "nan" or "inf". The producer says
  // why in a reason column or a warning.
  for (Cell& cell : cells) {
    if (const double* v = std::get_if<double>(&cell); v && !std::isfinite(*v))
      cell = std::monostate{};
  }
  if (cells.size() != columns.size()) {
    throw std::logic_error("OutputTable::AddRow: " + std::to_string(cells.size()) + " cells for " +
                           std::to_string(columns.size()) + " columns");
  }
  rows.push_back(std::move(cells));
}

std::string ToCsv(const OutputTable& table) {
  std::string out;
  for (size_t c = 0; c < table.columns.size(); ++c) {
    if (c > 0) out += ',';
    out += CsvEscape(table.columns[c]);
  }
  out += '\n';
  for (const auto& row : table.rows) {
    for (size_t c = 0; c < row.size(); ++c) {
      if (c > 0) out += ',';
      out += CsvEscape(CellText(row[c], kCsvSignificantDigits));
    }
    out += '\n';
  }
  return out;
}

nlohmann::json ToJsonRows(const OutputTable& table) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : table.rows) {
    nlohmann::json object = nlohmann::json::object();
    for (size_t c = 0; c < row.size(); ++c) {
      object[table.columns[c]] =
          std::visit(Overloaded{[](std::monostate) { return nlohmann::json(nullptr); },
                                [](double v) { return nlohmann::json(v); },
                                [](long long v) { return nlohmann::json(v); },
                                [](bool v) { return nlohmann::json(v); },
                                [](const std::string& v) { return nlohmann::json(v); }},
                     row[c]);
    }
    rows.push_back(std::move(object));
  }
  return rows;
}

std::string ToMarkdown(const OutputTable& table, int significant) {
  auto escape = [](std::string s) {
    std::string out;
    for (char ch : s) {
      if (ch == '|') out += '\\';
      out += ch;
    }
    return out;
  };
  std::string out = "|";
  for (const auto& name : table.columns) out += " " + escape(name) + " |";
  out += "\n|";
  for (size_t c = 0; c < table.columns.size(); ++c) out += "---|";
  out += '\n';
  for (const auto& row : table.rows) {
    out += "|";
    for (const auto& cell : row) out += " " + escape(CellText(cell, significant)) + " |";
    out += '\n';
  }
  return out;
}

OutputTable WithoutEmptyColumns(const OutputTable& table) {
  if (table.rows.empty()) return table;
  std::vector<size_t> kept;
  for (size_t c = 0; c < table.columns.size(); ++c) {
    for (const auto& row : table.rows) {
      if (!std::holds_alternative<std::monostate>(row[c]) &&
          !(std::holds_alternative<std::string>(row[c]) && std::get<std::string>(row[c]).empty())) {
        kept.push_back(c);
        break;
      }
    }
  }
  OutputTable out;
  for (size_t c : kept) out.columns.push_back(table.columns[c]);
  for (const auto& row : table.rows) {
    std::vector<Cell> cells;
    for (size_t c : kept) cells.push_back(row[c]);
    out.rows.push_back(std::move(cells));
  }
  return out;
}

std::string HtmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

std::string ToHtml(const OutputTable& table, int significant) {
  std::string out = "<table>\n<thead><tr>";
  for (const auto& name : table.columns) out += "<th>" + HtmlEscape(name) + "</th>";
  out += "</tr></thead>\n<tbody>\n";
  for (const auto& row : table.rows) {
    out += "<tr>";
    for (const auto& cell : row) {
      const bool number =
          std::holds_alternative<double>(cell) || std::holds_alternative<long long>(cell);
      out += number ? "<td class=\"num\">" : "<td>";
      out += HtmlEscape(CellText(cell, significant)) + "</td>";
    }
    out += "</tr>\n";
  }
  return out + "</tbody>\n</table>\n";
}

}  // namespace stemcut
