#include "stemcut/core/error.h"

#include <fmt/format.h>

#include "stemcut/core/text.h"

namespace stemcut {

std::string SourceLocation::ToString() const {
  std::string out = file;
  if (line > 0) out += fmt::format(":{}", line);
  if (line > 0 && column > 0) out += fmt::format(":{}", column);
  if (!column_name.empty()) out += fmt::format(" ({})", column_name);
  return out;
}

// Messages are one line of valid UTF-8 whatever they quote: file names and
// values from the input are shown with their control bytes escaped.
InputError::InputError(SourceLocation where, const std::string& message)
    : std::runtime_error(Printable(
          where.ToString().empty() ? message : fmt::format("{}: {}", where.ToString(), message),
          1000)),
      where_(std::move(where)),
      message_(Printable(message, 1000)) {}

InputError::InputError(const std::string& message)
    : std::runtime_error(Printable(message, 1000)), message_(Printable(message, 1000)) {}

}  // namespace stemcut
