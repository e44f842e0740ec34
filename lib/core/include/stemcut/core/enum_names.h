// The one lookup behind every enum's FromString: the value among `all`
// whose ToString(value) is `name`. ToString is found next to the enum
// (argument-dependent lookup), so the names come from the enum's own table.
#pragma once

#include <initializer_list>
#include <string_view>

namespace stemcut {

template <typename Enum, typename Range>
bool FromStringIn(const Range& all, std::string_view name, Enum* value) {
  for (Enum e : all) {
    if (name == ToString(e)) {
      *value = e;
      return true;
    }
  }
  return false;
}

template <typename Enum>
bool FromStringIn(std::initializer_list<Enum> all, std::string_view name, Enum* value) {
  return FromStringIn<Enum, std::initializer_list<Enum>>(all, name, value);
}

}  // namespace stemcut
