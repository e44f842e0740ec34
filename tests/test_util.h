// Helpers shared by the tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "stemcut/core/error.h"

namespace stemcut::testing {

// A fresh scratch directory under the build tree, named after the test.
inline std::filesystem::path ScratchDir(const std::string& name) {
  const auto dir = std::filesystem::path(STEMCUT_TEST_TMP) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string SourcePath(const std::string& relative) {
  return std::string(STEMCUT_SOURCE_DIR) + "/" + relative;
}

// The message of the InputError `f` throws, or "no error".
template <typename F>
std::string InputErrorMessage(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace stemcut::testing
