// Errors. Bad input (a file, a field, an option) is an InputError: the CLI
// prints its one-line message and exits with code 2. Anything else that escapes
// a command is an internal failure (exit code 1).
#pragma once

#include <stdexcept>
#include <string>

namespace stemcut {

// Where in an input a problem is. line and column are 1-based; 0 means "not
// applicable" (a whole-file problem has neither, a header problem has no column).
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  std::string column_name;  // the header name of `column`, when known

  // "table.csv:5:3 (stem_diameter_mm)" / "table.csv:1" / "table.csv".
  std::string ToString() const;
};

// A whole-file location (no line, no column).
inline SourceLocation InFile(std::string file) {
  return SourceLocation{std::move(file), 0, 0, ""};
}

class InputError : public std::runtime_error {
 public:
  InputError(SourceLocation where, const std::string& message);
  explicit InputError(const std::string& message);  // no location (e.g. a bad option)

  const SourceLocation& where() const { return where_; }
  const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

}  // namespace stemcut
