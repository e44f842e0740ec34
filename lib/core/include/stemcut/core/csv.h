// Reading comma-separated tables (RFC 4180 quoting) with the position of every
// field kept, so validation errors can name file, line and column.
//
// Text is UTF-8; bytes that are not valid UTF-8 are read as Latin-1 (text.h).
// Accepted: a UTF-8 byte-order mark, CRLF or LF line ends, blank lines, and
// comment lines whose first character is '#' (used for provenance notes). The
// first other line is the header; every row must have as many fields as the
// header. Unquoted fields are trimmed of surrounding spaces.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stemcut/core/error.h"

namespace stemcut {

struct CsvRow {
  int line = 0;  // 1-based line in the file where the row starts
  std::vector<std::string> fields;
};

struct CsvTable {
  std::string path;  // as given, for messages
  int header_line = 0;
  std::vector<std::string> header;
  std::vector<CsvRow> rows;
  std::vector<std::string> comments;  // comment lines, without the leading '#'

  // Index of the header column `name`, or nullopt.
  std::optional<int> Find(std::string_view name) const;
  // Index of the header column `name`; throws InputError naming the file,
  // the header line and what the table was expected to hold.
  int Require(std::string_view name, std::string_view why) const;
  // Location of field `column` (0-based) of `row`, for messages.
  SourceLocation Where(const CsvRow& row, int column) const;
};

// Parses `text` as a table; `path` is used only in messages. Throws InputError
// for an empty table, a header that is not comma-separated, duplicate or empty
// header names, a row with the wrong number of fields, or an unterminated quote.
CsvTable ParseCsv(std::string_view text, const std::string& path);

// Reads and parses a file. Throws InputError when it cannot be read.
CsvTable ReadCsvFile(const std::string& path);

// Quotes a field for writing when it needs it (comma, quote, newline, spaces at its ends).
std::string CsvEscape(std::string_view field);

}  // namespace stemcut
