#include "stemcut/video/batch.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <thread>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"
#include "stemcut/core/sha256.h"
#include "stemcut/core/vocabulary.h"
#include "stemcut/video/review.h"
#include "stemcut/video/sequence.h"
#include "stemcut/video/trials.h"

namespace stemcut::video {

bool ParseShard(const std::string& text, Shard* shard, std::string* error) {
  const size_t slash = text.find('/');
  int k = 0, n = 0;
  try {
    size_t used = 0;
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    k = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("junk");
    n = std::stoi(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("junk");
  } catch (const std::exception&) {
    *error = "expected --shard K/N (two integers, 1 ≤ K ≤ N), got '" + text + "'";
    return false;
  }
  if (n < 1 || k < 1 || k > n) {
    *error = "expected --shard K/N with 1 ≤ K ≤ N, got '" + text + "'";
    return false;
  }
  *shard = Shard{k, n};
  return true;
}

bool BatchOptions::Splits(const std::string& path) const {
  return split_trials || split_recordings.count(path) > 0;
}

bool BatchOptions::Validate(std::string* error) const {
  if (!timing.Validate(error) || !features.Validate(error)) return false;
  if (jobs < 1 || jobs > 256) {
    *error = "jobs must be in [1, 256]";
    return false;
  }
  return true;
}

namespace {

nlohmann::json SettingsJson(const BatchOptions& o, const TimingOptions& timing, bool split) {
  nlohmann::json j = timing.ToJson();
  j["cells_across"] = o.features.target_cells_across;
  j["sequence_fps"] = o.features.sequence_fps;
  j["algorithm_version"] = kTimingAlgorithmVersion;
  j["split_trials"] = split;
  return j;
}

}  // namespace

std::string InputDigest(const std::string& path) {
  if (!IsImageSequencePath(path)) return ToHex(Sha256File(path));
  const ImageSequence s = FindImageSequence(path);
  std::string all = s.pattern + "\n" + std::to_string(s.first_number) + "\n";
  std::vector<std::string> files = s.files;
  if (!s.timestamps_file.empty()) files.push_back(s.timestamps_file);
  for (const std::string& f : files) {
    all += std::filesystem::path(f).filename().string() + " " + ToHex(Sha256File(f)) + "\n";
  }
  return ToHex(Sha256(all));
}

namespace {

// A cache entry holds a timing as timing.json does, and also what the review
// figures are drawn from (the signals and the frame times, which timing.json
// leaves out), so a report made from the cache is the report made without it.
nlohmann::json CacheEntry(const VideoTiming& t) {
  nlohmann::json j = ToJson(t);
  j["frame_times_s"] = t.frame_times_s;
  nlohmann::json signals = nlohmann::json::array();
  for (const Signal& s : t.signals) {
    signals.push_back({{"name", s.name},
                       {"value", s.value},
                       {"baseline", s.baseline},
                       {"threshold", std::isfinite(s.threshold) ? nlohmann::json(s.threshold)
                                                                : nlohmann::json()}});
  }
  j["signals"] = signals;
  return j;
}

// The timing of a cache entry; throws if the entry has no signals (written
// before they were kept): it is then recomputed.
VideoTiming FromCacheEntry(const nlohmann::json& j) {
  VideoTiming t = VideoTimingFromJson(j);
  auto numbers = [](const nlohmann::json& a) {
    std::vector<double> out;
    for (const auto& v : a) out.push_back(v.is_null() ? std::nan("") : v.get<double>());
    return out;
  };
  t.frame_times_s = numbers(j.at("frame_times_s"));
  for (const auto& s : j.at("signals")) {
    t.signals.push_back(
        {s.at("name").get<std::string>(), numbers(s.at("value")), s.at("baseline").get<double>(),
         s.at("threshold").is_null() ? std::nan("") : s.at("threshold").get<double>()});
  }
  return t;
}

std::string CacheKey(const std::string& path, const BatchOptions& o, const TimingOptions& timing) {
  const std::string video_digest = InputDigest(path);
  return ToHex(Sha256(video_digest + "\n" + DumpJson(SettingsJson(o, timing, o.Splits(path)), -1)));
}

// The batch's settings with this video's own regions.
TimingOptions TimingFor(const std::string& path, const BatchOptions& o) {
  TimingOptions t = o.timing;
  if (const auto it = o.regions.find(path); it != o.regions.end()) t.SetRegions(it->second);
  return t;
}

// One outcome per video, or per trial of a recording split into trials.
std::vector<VideoOutcome> TimeOne(const std::string& path, int64_t index, const BatchOptions& o) {
  VideoOutcome out;
  out.path = path;
  out.input_index = index;
  const auto outcome = [&](VideoTiming timing, bool from_cache) {
    ApplyCorrections(o.corrections, TimingName(timing), &timing);
    VideoOutcome v = out;
    v.timing = std::move(timing);
    v.from_cache = from_cache;
    return v;
  };
  const bool split = o.Splits(path);
  try {
    const TimingOptions timing_options = TimingFor(path, o);
    std::string cache_file;
    if (!o.cache_dir.empty()) {
      cache_file =
          (std::filesystem::path(o.cache_dir) / (CacheKey(path, o, timing_options) + ".json"))
              .string();
      std::error_code ec;
      if (o.review_dir.empty() && std::filesystem::exists(cache_file, ec)) {
        try {
          // A split recording's entry holds its trials; a video's, its timing.
          const nlohmann::json cached = ParseJson(ReadFile(cache_file), cache_file);
          std::vector<VideoOutcome> outcomes;
          for (const auto& j : split ? cached.at("trials") : nlohmann::json::array({cached})) {
            VideoTiming t = FromCacheEntry(j);
            t.path = path;
            outcomes.push_back(outcome(std::move(t), true));
          }
          return outcomes;
        } catch (const std::exception&) {
          // An unreadable cache entry is recomputed and overwritten.
        }
      }
    }
    std::vector<VideoTiming> timings;
    RecordingReport decoding;
    if (split)
      timings = TimeRecording(path, timing_options, o.features, o.recording_decode, &decoding);
    else
      timings.push_back(TimeVideo(path, timing_options, o.features));
    if (!o.review_dir.empty()) {
      for (const VideoTiming& t : timings) WriteReview(t, o.review_dir);
    }
    if (!cache_file.empty()) {
      // The cache only saves time: a cache that cannot be written (read-only,
      // another user's) is a warning, and the video is timed all the same.
      nlohmann::json entry;
      if (split) {
        entry["trials"] = nlohmann::json::array();
        for (const VideoTiming& t : timings) entry["trials"].push_back(CacheEntry(t));
      } else {
        entry = CacheEntry(timings.front());
      }
      try {
        WriteFileAtomic(cache_file, DumpJson(entry, 1) + "\n");
      } catch (const InputError& e) {
        out.warning = std::string("timing cache not written (") + e.what() + "); timed without it";
      }
    }
    std::vector<VideoOutcome> outcomes;
    for (VideoTiming& t : timings) {
      outcomes.push_back(outcome(std::move(t), false));
      if (split) outcomes.back().decoding = decoding;
    }
    return outcomes;
  } catch (const InputError& e) {
    out.error = e.what();
  } catch (const std::exception& e) {
    out.error = path + ": internal error: " + e.what();
  }
  return {out};
}

}  // namespace

std::vector<VideoOutcome> TimeVideos(const std::vector<std::string>& paths,
                                     const BatchOptions& options, const ProgressFn& progress) {
  std::string error;
  if (!options.Validate(&error)) throw InputError(error);
  std::vector<int64_t> selected;
  for (size_t i = 0; i < paths.size(); ++i) {
    if (!options.shard || static_cast<int>(i % options.shard->count) == options.shard->index - 1) {
      selected.push_back(static_cast<int64_t>(i));
    }
  }
  // One thread per video: the parallelism is across videos (jobs), so
  // OpenCV's own worker pool would only oversubscribe the cores.
  cv::setNumThreads(1);
  std::vector<std::vector<VideoOutcome>> results(selected.size());
  std::atomic<size_t> next{0};
  size_t done = 0;
  std::mutex progress_mutex;
  auto worker = [&] {
    while (true) {
      const size_t k = next++;
      if (k >= selected.size()) return;
      results[k] = TimeOne(paths[selected[k]], selected[k], options);
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(++done, selected.size(), paths[selected[k]]);
      }
    }
  };
  const int threads =
      std::min<int>(options.jobs, static_cast<int>(std::max<size_t>(1, selected.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  std::vector<VideoOutcome> outcomes;
  for (auto& r : results) {
    for (auto& o : r) outcomes.push_back(std::move(o));
  }
  return outcomes;
}

nlohmann::json BatchJson(const std::vector<VideoOutcome>& outcomes, const BatchOptions& options) {
  nlohmann::json videos = nlohmann::json::array();
  for (const VideoOutcome& o : outcomes) {
    nlohmann::json v =
        o.timing ? ToJson(*o.timing) : nlohmann::json{{"path", o.path}, {"error", o.error}};
    v["input_index"] = o.input_index;
    videos.push_back(std::move(v));
  }
  return {{"schema", "stemcut.time/1"},
          {"settings", SettingsJson(options, options.timing, options.split_trials)},
          {"shard",
           options.shard ? nlohmann::json(options.shard->ToString()) : nlohmann::json(nullptr)},
          {"videos", videos}};
}

nlohmann::json MergeBatchJson(const std::vector<nlohmann::json>& documents,
                              const std::vector<std::string>& names) {
  if (documents.empty()) throw InputError("nothing to merge");
  nlohmann::json settings;
  std::map<std::pair<int64_t, int>, nlohmann::json> by_index;  // by input index and trial (0: none)
  for (size_t d = 0; d < documents.size(); ++d) {
    const auto& doc = documents[d];
    const SourceLocation where = InFile(names[d]);
    if (!doc.is_object() || doc.value("schema", "") != "stemcut.time/1" ||
        !doc.contains("videos")) {
      throw InputError(where, "not a stemcut time document (schema stemcut.time/1)");
    }
    if (d == 0)
      settings = doc.at("settings");
    else if (doc.at("settings") != settings) {
      throw InputError(where,
                       "its settings differ from " + names[0] + "'s; shards must share one setup");
    }
    for (const auto& v : doc.at("videos")) {
      const int64_t index = v.at("input_index").get<int64_t>();
      const int trial = v.contains("trial") ? v.at("trial").at("index").get<int>() : 0;
      if (by_index.count({index, trial})) {
        throw InputError(where, fmt::format("video #{} ({}{}) is already in another document",
                                            index, v.at("path").get<std::string>(),
                                            trial ? fmt::format(", trial {}", trial) : ""));
      }
      by_index[{index, trial}] = v;
    }
  }
  nlohmann::json videos = nlohmann::json::array();
  for (auto& [index, v] : by_index) videos.push_back(std::move(v));
  return {
      {"schema", "stemcut.time/1"}, {"settings", settings}, {"shard", nullptr}, {"videos", videos}};
}

std::vector<VideoOutcome> OutcomesFromJson(const nlohmann::json& document,
                                           const std::string& name) {
  const SourceLocation where = InFile(name);
  if (!document.is_object() || document.value("schema", "") != "stemcut.time/1") {
    throw InputError(where, "not a stemcut time document (schema stemcut.time/1)");
  }
  std::vector<VideoOutcome> out;
  try {
    for (const auto& v : document.at("videos")) {
      VideoOutcome o;
      o.path = v.at("path").get<std::string>();
      o.input_index = v.at("input_index").get<int64_t>();
      if (v.contains("error"))
        o.error = v.at("error").get<std::string>();
      else
        o.timing = VideoTimingFromJson(v);
      out.push_back(std::move(o));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where, std::string("bad stemcut time document: ") + e.what());
  }
  return out;
}

OutputTable BatchTable(const std::vector<VideoOutcome>& outcomes) {
  OutputTable t;
  t.columns = {std::string(col::kVideo),
               "frames",
               "fps_nominal",
               "vfr",
               "max_frame_gap_s",
               "laser_on_s",
               "laser_on_frame",
               "pierce_s",
               "pierce_frame",
               "detach_s",
               "detach_frame",
               "detach_release_s",
               "laser_off_s",
               "laser_off_frame",
               std::string(col::kPierceTime),
               std::string(col::kCutTime),
               "notes"};
  // Split recordings: which trial of the recording each row is.
  const bool trials = std::any_of(outcomes.begin(), outcomes.end(), [](const VideoOutcome& o) {
    return o.timing && o.timing->trial;
  });
  if (trials) t.columns.insert(t.columns.begin() + 1, "trial");
  for (const VideoOutcome& o : outcomes) {
    std::vector<Cell> row{o.path};
    if (trials) {
      row.push_back(o.timing && o.timing->trial
                        ? Cell(static_cast<long long>(o.timing->trial->index))
                        : Cell(std::monostate{}));
    }
    if (!o.timing) {
      row.resize(t.columns.size());
      row.back() = "error: " + o.error;
      t.AddRow(std::move(row));
      continue;
    }
    const VideoTiming& v = *o.timing;
    row.push_back(static_cast<long long>(v.frames));
    row.push_back(v.info.fps_nominal);
    row.push_back(v.vfr);
    row.push_back(v.max_frame_gap_s);
    std::string notes;
    for (EventKind k : kEventKinds) {
      const EventResult& r = v.at(k);
      if (r.correction) {
        notes += (notes.empty() ? "" : "; ") + std::string(ToString(k)) + " set by hand (" +
                 r.correction->who + "): " + r.correction->why;
      }
      if (r.event) {
        row.push_back(r.event->time_s);
        row.push_back(static_cast<long long>(r.event->frame));
        if (k == EventKind::kDetach) row.push_back(OptionalCell(r.event->refined_time_s));
      } else {
        row.push_back(std::monostate{});
        row.push_back(std::monostate{});
        if (k == EventKind::kDetach) row.push_back(std::monostate{});
        if (!r.correction)
          notes += (notes.empty() ? "" : "; ") + std::string(ToString(k)) + ": " + r.reason;
      }
    }
    row.push_back(OptionalCell(v.pierce_time_s));
    row.push_back(OptionalCell(v.cut_time_s));
    row.push_back(notes);
    t.AddRow(std::move(row));
  }
  return t;
}

}  // namespace stemcut::video
