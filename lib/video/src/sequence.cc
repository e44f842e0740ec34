#include "stemcut/video/sequence.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include "stemcut/core/error.h"
#include "stemcut/core/number.h"

namespace stemcut::video {
namespace {

namespace fs = std::filesystem;

bool IsImageExtension(std::string ext) {
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  for (const char* e : {".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp", ".pgm", ".ppm", ".dpx"}) {
    if (ext == e) return true;
  }
  return false;
}

// A file name split around its last run of digits: prefix, digits, suffix.
struct Numbered {
  std::string prefix, digits, suffix;
};
std::optional<Numbered> SplitNumber(const std::string& name) {
  const size_t dot = name.rfind('.');
  const std::string stem = dot == std::string::npos ? name : name.substr(0, dot);
  size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  if (begin == end || end - begin > 12) return std::nullopt;
  return Numbered{name.substr(0, begin), name.substr(begin, end - begin), name.substr(end)};
}

// The number of a printf pattern ("%d", "%05d"), its width in group 1.
const std::regex& NumberSpec() {
  static const std::regex spec("%0?([0-9]*)d");
  return spec;
}

std::optional<std::string> TimestampsBeside(const fs::path& dir) {
  for (const char* name : {"timestamps.csv", "timestamps.txt"}) {
    std::error_code ec;
    if (fs::is_regular_file(dir / name, ec)) return (dir / name).string();
  }
  return std::nullopt;
}

std::string Pattern(const fs::path& dir, const std::string& prefix, size_t width,
                    const std::string& suffix) {
  const std::string number = width > 0 ? fmt::format("%0{}d", width) : "%d";
  return (dir / (prefix + number + suffix)).string();
}

}  // namespace

bool IsImageSequencePath(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return true;
  return std::regex_search(fs::path(path).filename().string(), NumberSpec());
}

ImageSequence FindImageSequence(const std::string& path) {
  const SourceLocation where = InFile(path);
  std::error_code ec;
  const bool is_dir = fs::is_directory(path, ec);
  const fs::path dir = is_dir ? fs::path(path) : fs::path(path).parent_path();
  // The pattern's fixed parts, when a pattern is given.
  std::optional<std::regex> wanted;
  if (!is_dir) {
    const std::string name = fs::path(path).filename().string();
    std::smatch m;
    if (!std::regex_search(name, m, NumberSpec())) throw InputError(where, "not an image sequence");
    auto escape = [](const std::string& s) {
      return std::regex_replace(s, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)");
    };
    const std::string width = m[1].str();
    const std::string digits =
        width.empty() ? "[0-9]+" : "[0-9]{" + std::to_string(std::stoi(width)) + "}";
    wanted = std::regex(escape(m.prefix().str()) + digits + escape(m.suffix().str()));
    if (!fs::is_directory(dir.empty() ? fs::path(".") : dir, ec))
      throw InputError(where, "no such directory");
  }
  std::map<std::string, std::vector<std::pair<int64_t, std::string>>>
      groups;  // prefix|suffix -> frames
  std::map<std::string, std::vector<size_t>> widths;
  std::map<std::string, bool> padded_any;
  size_t images = 0;
  std::set<std::string> extensions;
  for (const auto& entry : fs::directory_iterator(dir.empty() ? fs::path(".") : dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    if (!IsImageExtension(entry.path().extension().string())) continue;
    if (wanted && !std::regex_match(name, *wanted)) continue;
    ++images;
    extensions.insert(entry.path().extension().string());
    const auto n = SplitNumber(name);
    if (!n)
      throw InputError(InFile((dir / name).string()),
                       "an image of the sequence without a frame number");
    const std::string key = n->prefix + "\x1f" + n->suffix;
    const int64_t number = ParseCount(n->digits).value_or(0);  // at most 12 digits, so it fits
    groups[key].push_back({number, (dir / name).string()});
    widths[key].push_back(n->digits.size());
    if (n->digits.size() > 1 && n->digits[0] == '0') padded_any[key] = true;
  }
  if (ec) throw InputError(where, "cannot list the directory (" + ec.message() + ")");
  if (images == 0) {
    throw InputError(where, is_dir ? "is a directory with no images in it: not a video, nor an "
                                     "image sequence (numbered .png, .tif, .jpg or .bmp frames)"
                                   : "no frames match the pattern");
  }
  if (extensions.size() > 1) {
    throw InputError(where,
                     fmt::format("the sequence mixes image types ({}); keep one type per directory",
                                 fmt::join(extensions, ", ")));
  }
  if (groups.size() > 1) {
    std::vector<std::string> names;
    for (const auto& [key, frames] : groups)
      names.push_back(fs::path(frames.front().second).filename().string());
    throw InputError(where, fmt::format("the images are named in {} different ways (e.g. {}); give "
                                        "the pattern of one sequence, such as dir/frame_%05d.png",
                                        groups.size(), fmt::join(names, ", ")));
  }
  auto& [key, frames] = *groups.begin();
  std::sort(frames.begin(), frames.end());
  for (size_t i = 1; i < frames.size(); ++i) {
    if (frames[i].first == frames[i - 1].first) {
      throw InputError(InFile(frames[i].second), "frame number " + std::to_string(frames[i].first) +
                                                     " appears twice (" + frames[i - 1].second +
                                                     ")");
    }
    if (frames[i].first != frames[i - 1].first + 1) {
      throw InputError(
          where, fmt::format("frame {} is missing: the sequence jumps from {} to {}",
                             frames[i - 1].first + 1, frames[i - 1].second, frames[i].second));
    }
  }
  // One width for all: %0Nd reads them, padded or not. Widths that vary
  // (1, 2, ... 10) are unpadded numbers, read with %d.
  const auto& w = widths[key];
  const bool fixed = std::all_of(w.begin(), w.end(), [&](size_t x) { return x == w.front(); });
  if (!fixed && padded_any[key]) {
    throw InputError(
        where, "frame numbers of different widths, some with leading zeros: not one numbering");
  }
  const size_t sep = key.find('\x1f');
  ImageSequence s;
  s.pattern = Pattern(dir, key.substr(0, sep), fixed ? w.front() : 0, key.substr(sep + 1));
  s.first_number = frames.front().first;
  for (const auto& f : frames) s.files.push_back(f.second);
  if (const auto t = TimestampsBeside(dir.empty() ? fs::path(".") : dir)) s.timestamps_file = *t;
  return s;
}

std::string FrameFileName(const std::string& pattern, int64_t number) {
  std::smatch m;
  if (!std::regex_search(pattern, m, NumberSpec())) return pattern;
  const std::string width = m[1].str();
  const std::string digits =
      width.empty() ? std::to_string(number) : fmt::format("{:0{}d}", number, std::stoi(width));
  return m.prefix().str() + digits + m.suffix().str();
}

std::vector<double> ReadFrameTimestamps(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(InFile(file), "cannot open the timestamps file");
  std::vector<double> times;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string_view text = TrimBlanks(line);
    if (text.empty() || text.front() == '#') continue;
    const size_t comma = text.rfind(',');
    const std::string_view field =
        TrimBlanks(comma == std::string_view::npos ? text : text.substr(comma + 1));
    const NumberParse parsed = ParseNumber(field);
    if (parsed.status == NumberStatus::kNotFinite) {
      throw InputError(SourceLocation{file, line_number, 0, ""}, "the time is not a finite number");
    }
    if (parsed.status != NumberStatus::kOk) {
      if (times.empty() && line_number == 1) continue;  // a header
      throw InputError(SourceLocation{file, line_number, 0, ""},
                       "expected a time in seconds, got '" + std::string(field) + "'");
    }
    const double t = parsed.number.value;
    if (!times.empty() && !(t > times.back())) {
      throw InputError(
          SourceLocation{file, line_number, 0, ""},
          fmt::format("times must increase: {:g} s does not follow {:g} s", t, times.back()));
    }
    times.push_back(t);
  }
  if (times.empty()) throw InputError(InFile(file), "no times in the timestamps file");
  const double t0 = times.front();
  for (double& t : times) t -= t0;
  return times;
}

}  // namespace stemcut::video
