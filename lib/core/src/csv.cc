#include "stemcut/core/csv.h"

#include <unordered_set>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/number.h"
#include "stemcut/core/text.h"

namespace stemcut {
namespace {

// Splits one logical record starting at text[pos]. Advances pos past the
// record's line end; counts the physical lines consumed in *lines.
std::vector<std::string> ReadRecord(std::string_view text, size_t* pos, int* lines,
                                    const std::string& path, int start_line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;       // inside quotes
  bool was_quoted = false;   // the current field started with a quote
  bool after_quote = false;  // just closed a quoted field
  size_t i = *pos;
  *lines = 1;
  auto finish_field = [&]() {
    fields.push_back(was_quoted ? field : std::string(TrimBlanks(field)));
    field.clear();
    was_quoted = false;
    after_quote = false;
  };
  while (i < text.size()) {
    const char c = text[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          i += 2;
          continue;
        }
        quoted = false;
        after_quote = true;
        ++i;
        continue;
      }
      if (c == '\n') ++*lines;
      field += c;
      ++i;
      continue;
    }
    if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') {
      ++i;
      continue;
    }
    if (c == '\n') {
      ++i;
      break;
    }
    if (c == ',') {
      finish_field();
      ++i;
      continue;
    }
    if (c == '"' && TrimBlanks(field).empty() && !after_quote) {
      field.clear();
      quoted = true;
      was_quoted = true;
      ++i;
      continue;
    }
    if (after_quote && c != ' ' && c != '\t') {
      throw InputError({path, start_line + *lines - 1, static_cast<int>(fields.size()) + 1, ""},
                       "unexpected character after a closing quote (expected ',' or end of line)");
    }
    if (!after_quote) field += c;
    ++i;
  }
  if (quoted) {
    throw InputError({path, start_line, static_cast<int>(fields.size()) + 1, ""},
                     "unterminated quoted field (expected a closing '\"')");
  }
  finish_field();
  *pos = i;
  return fields;
}

bool IsBlank(std::string_view line) {
  for (char c : line) {
    if (c != ' ' && c != '\t' && c != '\r') return false;
  }
  return true;
}

}  // namespace

std::optional<int> CsvTable::Find(std::string_view name) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return std::nullopt;
}

int CsvTable::Require(std::string_view name, std::string_view why) const {
  if (auto index = Find(name)) return *index;
  std::string message = "missing column '" + std::string(name) + "'";
  if (!why.empty()) message += " (" + std::string(why) + ")";
  throw InputError({path, header_line, 0, ""}, message);
}

SourceLocation CsvTable::Where(const CsvRow& row, int column) const {
  SourceLocation where{path, row.line, column + 1, ""};
  if (column >= 0 && column < static_cast<int>(header.size())) where.column_name = header[column];
  return where;
}

CsvTable ParseCsv(std::string_view raw, const std::string& path) {
  CsvTable table;
  table.path = path;
  // One text for every output: invalid UTF-8 is read as Latin-1 (text.h).
  const std::string utf8 = ToValidUtf8(raw);
  std::string_view text = utf8;
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);

  size_t pos = 0;
  int line = 1;
  bool have_header = false;
  while (pos < text.size()) {
    const size_t eol = text.find('\n', pos);
    const std::string_view physical =
        text.substr(pos, eol == std::string_view::npos ? std::string_view::npos : eol - pos);
    if (IsBlank(physical)) {
      pos = (eol == std::string_view::npos) ? text.size() : eol + 1;
      ++line;
      continue;
    }
    if (!physical.empty() && physical.front() == '#') {
      std::string_view comment = physical.substr(1);
      if (!comment.empty() && comment.back() == '\r') comment.remove_suffix(1);
      table.comments.emplace_back(TrimBlanks(comment));
      pos = (eol == std::string_view::npos) ? text.size() : eol + 1;
      ++line;
      continue;
    }
    int lines = 1;
    const int start_line = line;
    std::vector<std::string> fields = ReadRecord(text, &pos, &lines, path, start_line);
    line += lines;
    if (!have_header) {
      table.header_line = start_line;
      if (fields.size() == 1) {
        for (const char* delimiter : {";", "\t", "|"}) {
          if (fields[0].find(delimiter) != std::string::npos) {
            const std::string shown =
                (*delimiter == '\t') ? "a tab" : std::string("'") + delimiter + "'";
            throw InputError({path, start_line, 0, ""}, "header is separated by " + shown +
                                                            "; expected comma-separated columns");
          }
        }
      }
      std::unordered_set<std::string> seen;
      for (size_t c = 0; c < fields.size(); ++c) {
        if (fields[c].empty()) {
          throw InputError({path, start_line, static_cast<int>(c) + 1, ""},
                           "empty column name in header");
        }
        if (!seen.insert(fields[c]).second) {
          throw InputError({path, start_line, static_cast<int>(c) + 1, fields[c]},
                           "duplicate column name '" + fields[c] + "'");
        }
      }
      table.header = std::move(fields);
      have_header = true;
      continue;
    }
    if (fields.size() != table.header.size()) {
      throw InputError({path, start_line, 0, ""},
                       "expected " + std::to_string(table.header.size()) +
                           " comma-separated fields as in the header, found " +
                           std::to_string(fields.size()));
    }
    table.rows.push_back({start_line, std::move(fields)});
  }
  if (!have_header) {
    throw InputError({path, 0, 0, ""}, "empty table: expected a header line and data rows");
  }
  if (table.rows.empty()) {
    throw InputError({path, table.header_line, 0, ""}, "table has a header but no data rows");
  }
  return table;
}

CsvTable ReadCsvFile(const std::string& path) {
  return ParseCsv(ReadFile(path), path);
}

std::string CsvEscape(std::string_view field) {
  const bool needs_quotes =
      field.find_first_of(",\"\n\r") != std::string_view::npos ||
      (!field.empty() && (field.front() == ' ' || field.back() == ' ' || field.front() == '#'));
  if (!needs_quotes) return std::string(field);
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace stemcut
