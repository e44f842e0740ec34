#include "stemcut/core/error.h"

#include <fmt/format.h>

namespace stemcut {

std::string SourceLocation::ToString() const {
  std::string out = file;
  if (line > 0) out += fmt::format(":{}", line);
  if (line > 0 && column > 0) out += fmt::format(":{}", column);
  if (!column_name.empty()) out += fmt::format(" ({})", column_name);
  return out;
}

InputError::InputError(SourceLocation where, const std::string& message)
    : std::runtime_error(
          where.ToString().empty() ? message : fmt::format("{}: {}", where.ToString(), message)),
      where_(std::move(where)),
      message_(message) {}

InputError::InputError(const std::string& message)
    : std::runtime_error(message), message_(message) {}

}  // namespace stemcut
