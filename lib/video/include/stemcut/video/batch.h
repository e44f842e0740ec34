// Timing many videos: worker threads, a per-video result cache, shards and
// their merge, and the JSON document `stemcut time` writes.
//
// Cache: one file per video and settings, <cache_dir>/<key>.json, where key =
// SHA-256 of (the video's bytes' SHA-256, the effective settings, the
// algorithm version). A changed video or setting misses; an unchanged one is
// read back instead of decoded. Review output needs the signals, so a run
// with a review directory always decodes (and refreshes the cache).
//
// Shards: --shard K/N keeps the videos whose position i in the full input list
// has i mod N = K-1. Every result carries its position, so merging the N shard
// documents gives exactly the document of the unsharded run.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "stemcut/core/output_table.h"
#include "stemcut/video/corrections.h"
#include "stemcut/video/timing.h"
#include "stemcut/video/trials.h"

namespace stemcut::video {

// Bumped whenever the detection changes what it reports (invalidates caches).
inline constexpr int kTimingAlgorithmVersion = 10;

// SHA-256 (hex) of what a video input holds: a file's bytes; an image
// sequence's frame names and bytes and its timestamps file.
std::string InputDigest(const std::string& path);

struct Shard {
  int index = 1;  // K, 1-based
  int count = 1;  // N
  std::string ToString() const { return std::to_string(index) + "/" + std::to_string(count); }
};
// Parses "K/N" with 1 ≤ K ≤ N. False with *error set otherwise.
bool ParseShard(const std::string& text, Shard* shard, std::string* error);

struct BatchOptions {
  TimingOptions timing;
  // Regions of single videos (by the path as passed to TimeVideos), over
  // those of `timing`.
  std::map<std::string, std::array<std::optional<Roi>, 3>> regions;  // by RoiKind
  // Corrections by hand (corrections.h), their `video` resolved to the paths
  // passed to TimeVideos; applied after the detection (the cache holds the
  // detection alone).
  std::vector<EventCorrection> corrections;
  FeatureOptions features;
  int jobs = 1;                // videos timed at once (threads); ≥ 1
  std::string cache_dir;       // "" = no cache
  std::string review_dir;      // "" = no review files
  std::optional<Shard> shard;  // none = every video
  // Each input is a recording of several laser cycles: one result per cycle
  // (trials.h). Not with corrections or a review directory, which name a
  // video and not a trial of it.
  bool split_trials = false;
  // Inputs (as passed to TimeVideos) split into trials though split_trials is
  // off: a study's recordings, whose trials its tables name recording.mp4#k.
  std::set<std::string> split_recordings;
  // How a recording is decoded when split (trials.h): windowed, by default,
  // when its stream has B-frames. The trials are the same either way.
  RecordingDecode recording_decode = RecordingDecode::kAuto;

  // Whether the input `path` is split into trials.
  bool Splits(const std::string& path) const;
  bool Validate(std::string* error) const;
};

struct VideoOutcome {
  std::string path;
  int64_t input_index = 0;  // position in the full input list
  std::optional<VideoTiming> timing;
  std::string error;    // one-line message when the video could not be timed
  std::string warning;  // timed, but something went wrong beside (the cache could not be written)
  bool from_cache = false;
  // How a recording split into trials was decoded (on each of its trials),
  // when it was decoded here and not read from the cache.
  std::optional<RecordingReport> decoding;
};

// Called after each video finishes: (done, total, path). From one thread at a time.
using ProgressFn = std::function<void(size_t, size_t, const std::string&)>;

// Times the videos (the shard's subset). Bad videos give an outcome with an
// error; the others are still timed. Results are in input order.
std::vector<VideoOutcome> TimeVideos(const std::vector<std::string>& paths,
                                     const BatchOptions& options,
                                     const ProgressFn& progress = nullptr);

// The document: {"schema":"stemcut.time/1", "settings":{...}, "shard":"K/N"|null, "videos":[...]}.
nlohmann::json BatchJson(const std::vector<VideoOutcome>& outcomes, const BatchOptions& options);

// Merges shard documents (each named by `names` for errors) into one; throws
// InputError when their settings differ or a video appears twice.
nlohmann::json MergeBatchJson(const std::vector<nlohmann::json>& documents,
                              const std::vector<std::string>& names);

// Reads a document back (e.g. for accuracy). Errored videos have no timing.
std::vector<VideoOutcome> OutcomesFromJson(const nlohmann::json& document, const std::string& name);

// One row per video in the data vocabulary (joins the trial table on `video`).
OutputTable BatchTable(const std::vector<VideoOutcome>& outcomes);

}  // namespace stemcut::video
