#include "stemcut/core/number.h"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

namespace stemcut {
namespace {

bool IEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != b[i]) return false;
  }
  return true;
}

}  // namespace

std::string_view TrimBlanks(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

NumberParse ParseNumber(std::string_view text) {
  NumberParse result;
  std::string_view s = TrimBlanks(text);
  if (s.empty()) return result;

  std::string_view unsigned_part = s;
  if (s.front() == '+' || s.front() == '-') unsigned_part.remove_prefix(1);
  for (std::string_view word : {"nan", "inf", "infinity"}) {
    if (IEquals(unsigned_part, word)) {
      result.status = NumberStatus::kNotFinite;
      return result;
    }
  }

  // Grammar check: digits [. digits] [(e|E) [sign] digits], at least one digit
  // in the mantissa. from_chars alone would accept "1." prefixes of "1.2.3".
  size_t i = 0;
  const std::string_view u = unsigned_part;
  int mantissa_digits = 0;
  int fraction_digits = 0;
  while (i < u.size() && std::isdigit(static_cast<unsigned char>(u[i]))) ++i, ++mantissa_digits;
  if (i < u.size() && u[i] == '.') {
    ++i;
    while (i < u.size() && std::isdigit(static_cast<unsigned char>(u[i]))) {
      ++i, ++mantissa_digits, ++fraction_digits;
    }
  }
  if (mantissa_digits == 0) {
    result.status = NumberStatus::kNotANumber;
    return result;
  }
  int exponent = 0;
  if (i < u.size() && (u[i] == 'e' || u[i] == 'E')) {
    ++i;
    const size_t exp_start = i;
    if (i < u.size() && (u[i] == '+' || u[i] == '-')) ++i;
    const size_t digits_start = i;
    while (i < u.size() && std::isdigit(static_cast<unsigned char>(u[i]))) ++i;
    if (i == digits_start) {
      result.status = NumberStatus::kNotANumber;
      return result;
    }
    std::string_view exp_text = u.substr(exp_start, i - exp_start);
    if (!exp_text.empty() && exp_text.front() == '+') exp_text.remove_prefix(1);
    std::from_chars(exp_text.data(), exp_text.data() + exp_text.size(), exponent);
  }
  if (i != u.size()) {
    result.status = NumberStatus::kNotANumber;
    return result;
  }

  // from_chars does not take a leading '+'.
  std::string_view for_chars = (s.front() == '+') ? s.substr(1) : s;
  double value = 0.0;
  auto [ptr, ec] = std::from_chars(for_chars.data(), for_chars.data() + for_chars.size(), value);
  if (ec == std::errc::result_out_of_range) {
    // from_chars leaves `value` untouched when out of range; strtod tells
    // overflow (±HUGE_VAL: not finite) from underflow (a legitimate tiny value).
    // The grammar check above guarantees a plain decimal number ("C" locale).
    value = std::strtod(std::string(for_chars).c_str(), nullptr);
  } else if (ec != std::errc() || ptr != for_chars.data() + for_chars.size()) {
    result.status = NumberStatus::kNotANumber;
    return result;
  }
  if (!std::isfinite(value)) {
    result.status = NumberStatus::kNotFinite;
    return result;
  }
  result.status = NumberStatus::kOk;
  result.number.value = value;
  result.number.half_unit = 0.5 * std::pow(10.0, exponent - fraction_digits);
  return result;
}

std::optional<long long> ParseCount(std::string_view text) {
  std::string_view s = TrimBlanks(text);
  if (s.empty()) return std::nullopt;
  long long value = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size() || value < 0) return std::nullopt;
  return value;
}

std::string FormatShortest(double value) {
  return fmt::format("{}", value);
}

std::string FormatFixed(double value, int decimals) {
  return fmt::format("{:.{}f}", value, decimals);
}

std::string FormatSignificant(double value, int significant) {
  return fmt::format("{:.{}g}", value, significant);
}

}  // namespace stemcut
