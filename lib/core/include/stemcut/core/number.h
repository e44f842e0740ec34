// Strict parsing of numbers from text tables.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <string_view>

namespace stemcut {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// A number as written in a table: its value and the place of its last written
// digit, so rounding can be reasoned about ("0.07" has half_unit 0.005).
struct WrittenNumber {
  double value = 0.0;
  // Half of one unit in the last written digit: the largest rounding error the
  // writer can have made. 0.5 for "32", 0.005 for "2.27", 0.0005 for "1.5e-3".
  double half_unit = 0.0;
};

enum class NumberStatus { kOk, kEmpty, kNotANumber, kNotFinite };

struct NumberParse {
  NumberStatus status = NumberStatus::kEmpty;
  WrittenNumber number;
};

// `s` without leading and trailing spaces and tabs.
std::string_view TrimBlanks(std::string_view s);

// Parses a decimal number (optional sign, digits, optional fraction and
// exponent). Leading and trailing spaces are ignored; anything else is
// kNotANumber. "nan", "inf" and values that overflow to infinity are kNotFinite.
NumberParse ParseNumber(std::string_view text);

// Parses an integer ≥ 0; nullopt when `text` is not one.
std::optional<long long> ParseCount(std::string_view text);

// Shortest decimal text that reads back as exactly `value` ("0.1", "2.88", "1e-05").
std::string FormatShortest(double value);
// Fixed number of decimals ("%.{decimals}f").
std::string FormatFixed(double value, int decimals);
// General format with `significant` digits ("%.{significant}g").
std::string FormatSignificant(double value, int significant);

}  // namespace stemcut
