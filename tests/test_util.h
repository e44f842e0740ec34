// Helpers shared by the tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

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

// The "points" of every polyline of an SVG stroked in `colour` (#RRGGBB).
inline std::vector<std::vector<std::pair<double, double>>> Polylines(const std::string& svg,
                                                                     const std::string& colour) {
  std::vector<std::vector<std::pair<double, double>>> out;
  const std::string stroke = "stroke=\"" + colour + "\"";
  for (size_t at = svg.find("<polyline"); at != std::string::npos;
       at = svg.find("<polyline", at + 1)) {
    const size_t end = svg.find("/>", at);
    const std::string element = svg.substr(at, end - at);
    if (element.find(stroke) == std::string::npos) continue;
    const size_t p = element.find("points=\"");
    std::vector<std::pair<double, double>> points;
    const std::string list = element.substr(p + 8, element.find('"', p + 8) - p - 8);
    static const std::regex kPair(R"(([-0-9.e]+),([-0-9.e]+))");
    for (auto it = std::sregex_iterator(list.begin(), list.end(), kPair);
         it != std::sregex_iterator(); ++it) {
      points.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]));
    }
    out.push_back(points);
  }
  return out;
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
