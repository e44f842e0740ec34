#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <set>

#include "common.h"
#include "stemcut/cli/commands.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"
#include "stemcut/video/checks.h"
#include "stemcut/video/review_page.h"
#include "stemcut/video/timing_config.h"

namespace stemcut::cli {
namespace {

std::string Render(const nlohmann::json& document, const std::vector<video::VideoOutcome>& outcomes,
                   OutputFormat format) {
  if (format == OutputFormat::kCsv) return ToCsv(video::BatchTable(outcomes));
  return DumpJson(document) + "\n";
}

// A progress bar on stderr, redrawn in place.
void DrawProgress(std::ostream& err, size_t done, size_t total, const std::string& path) {
  constexpr int kWidth = 30;
  const int filled = total ? static_cast<int>(kWidth * done / total) : kWidth;
  err << "\r[" << std::string(filled, '#') << std::string(kWidth - filled, ' ') << "] " << done
      << "/" << total << " " << std::filesystem::path(path).filename().string() << "\033[K";
  if (done == total) err << "\n";
  err.flush();
}

// The review page over the timed videos, with their data-check flags.
void WriteReviewPage(const std::vector<video::VideoOutcome>& outcomes, const std::string& dir) {
  std::vector<const video::VideoTiming*> timed;
  for (const auto& o : outcomes) {
    if (o.timing) timed.push_back(&*o.timing);
  }
  const std::vector<DataFlag> flags = video::CheckTimings(timed);
  std::vector<video::ReviewVideo> videos;
  for (const video::VideoTiming* t : timed) {
    video::ReviewVideo v{t, "", {}};
    for (const DataFlag& f : flags) {
      if (f.item == video::TimingName(*t)) v.flags.push_back(f.key() + ": " + f.detail);
    }
    videos.push_back(std::move(v));
  }
  const bool trials =
      std::any_of(timed.begin(), timed.end(), [](const auto* t) { return t->trial; });
  const std::string title = fmt::format("Timing review: {} {}", videos.size(),
                                        trials ? (videos.size() == 1 ? "trial" : "trials")
                                               : (videos.size() == 1 ? "video" : "videos"));
  WriteFileAtomic(std::filesystem::path(dir) / "index.html", video::ReviewPageHtml(videos, title));
}

}  // namespace

int RunTime(const TimeCommandOptions& options, Context& ctx) {
  return Guarded("time", ctx, [&] {
    video::BatchOptions batch = options.batch;
    std::vector<std::string> videos = options.videos;
    if (!options.config.empty()) {
      const video::TimingConfig config = video::ReadTimingConfig(options.config);
      batch.timing = config.timing;
      videos.insert(videos.end(), config.videos.begin(), config.videos.end());
    }
    for (const std::string& spec : options.rois) {
      const size_t eq = spec.find('=');
      video::RoiKind kind;
      if (eq == std::string::npos || !video::FromString(spec.substr(0, eq), &kind)) {
        throw InputError("--roi expects spot=x,y,w,h, exit=x,y,w,h or fruit=x,y,w,h, got '" + spec +
                         "'");
      }
      video::Roi roi;
      std::string error;
      if (!video::ParseRoi(spec.substr(eq + 1), &roi, &error))
        throw InputError("--roi " + spec + ": " + error);
      batch.timing.region(kind) = roi;
    }
    if (options.capture_fps) batch.timing.capture_fps = *options.capture_fps;
    if (videos.empty())
      throw InputError("no videos given (pass files, or a --config with a videos list)");
    if (!options.corrections.empty()) {
      batch.corrections = video::ReadCorrections(options.corrections);
      for (video::EventCorrection& c : batch.corrections) {
        // Split into trials, a correction names trial k of a recording as
        // recording#k (the trial's index in the output).
        std::string file = c.video;
        int index = 0;
        if (batch.split_trials && !video::ParseTrialName(c.video, &file, &index)) {
          throw InputError(c.where,
                           "correction: expected a trial of a recording, as "
                           "recording.mp4#2 (its trial index), got '" +
                               c.video + "'");
        }
        const std::string trial = c.video.substr(file.size());
        const auto same = [&](const std::string& v) {
          return std::filesystem::path(v).lexically_normal() ==
                 std::filesystem::path(file).lexically_normal();
        };
        const auto it = std::find_if(videos.begin(), videos.end(), same);
        if (it == videos.end())
          throw InputError(c.where, "correction: no video '" + file + "' among those given");
        c.video = *it + trial;
      }
    }
    std::string error;
    if (!batch.Validate(&error)) throw InputError(error);
    video::ProgressFn progress;
    if (ctx.err_is_terminal) {
      progress = [&](size_t done, size_t total, const std::string& path) {
        DrawProgress(ctx.err, done, total, path);
      };
    }
    const auto outcomes = video::TimeVideos(videos, batch, progress);
    if (batch.split_trials) {
      // A correction for a trial the recording does not have is an error, not
      // a correction silently left out.
      for (const video::EventCorrection& c : batch.corrections) {
        std::string file;
        int index = 0;
        video::ParseTrialName(c.video, &file, &index);  // checked when read
        const bool found = std::any_of(outcomes.begin(), outcomes.end(), [&](const auto& o) {
          return o.timing && video::TimingName(*o.timing) == c.video;
        });
        const bool recording_failed =
            std::any_of(outcomes.begin(), outcomes.end(),
                        [&](const auto& o) { return !o.timing && o.path == file; });
        if (!found && !recording_failed) {
          throw InputError(c.where, fmt::format("correction: no trial {} in {}", index, file));
        }
      }
    }
    const nlohmann::json document = video::BatchJson(outcomes, batch);
    Emit(Render(document, outcomes, options.format), options.output, ctx);
    if (!batch.review_dir.empty()) {
      // The settings as a config file: `stemcut time --config DIR/settings.json`
      // times with them again.
      WriteFileAtomic(std::filesystem::path(batch.review_dir) / "settings.json",
                      DumpJson(nlohmann::json{{"timing", batch.timing.ConfigJson()}}) + "\n");
      WriteReviewPage(outcomes, batch.review_dir);
    }
    int failed = 0, cached = 0;
    for (const auto& o : outcomes) {
      if (!o.error.empty()) {
        ctx.err << "stemcut time: error: " << o.error << "\n";
        ++failed;
      }
      if (!o.warning.empty())
        ctx.err << "stemcut time: warning: " << o.path << ": " << o.warning << "\n";
      cached += o.from_cache ? 1 : 0;
    }
    const size_t timed = outcomes.size() - static_cast<size_t>(failed);
    if (batch.split_trials) {
      std::set<int64_t> recordings;
      for (const auto& o : outcomes) {
        if (!o.timing || !recordings.insert(o.input_index).second || !o.decoding) continue;
        const video::RecordingReport& d = *o.decoding;
        if (d.windowed) {
          ctx.err << fmt::format(
              "stemcut time: {}: windowed: {} of {} frames decoded in full, after a skim of {}\n",
              o.path, d.frames_decoded_in_full, d.frames, d.frames_skimmed);
        } else {
          ctx.err << fmt::format("stemcut time: {}: every frame decoded{}\n", o.path,
                                 d.fallback.empty() ? "" : " (" + d.fallback + ")");
        }
      }
      ctx.err << fmt::format("stemcut time: {} {} split into {} {} ({} from cache), {} failed\n",
                             recordings.size(), recordings.size() == 1 ? "recording" : "recordings",
                             timed, timed == 1 ? "trial" : "trials", cached, failed);
    } else {
      ctx.err << fmt::format("stemcut time: {} {} timed ({} from cache), {} failed\n", timed,
                             timed == 1 ? "video" : "videos", cached, failed);
    }
    return failed ? kExitBadInput : kExitOk;
  });
}

int RunTimeMerge(const TimeMergeCommandOptions& options, Context& ctx) {
  return Guarded("time-merge", ctx, [&] {
    std::vector<nlohmann::json> documents;
    for (const auto& path : options.inputs) {
      documents.push_back(ReadJsonFile(path, kMaxTableBytes));
      WithJsonErrors(path, [&] {
        return video::OutcomesFromJson(documents.back(), path);
      });  // its structure, checked
    }
    const nlohmann::json merged = WithJsonErrors(
        options.inputs.front(), [&] { return video::MergeBatchJson(documents, options.inputs); });
    Emit(Render(merged, video::OutcomesFromJson(merged, "merged"), options.format), options.output,
         ctx);
    ctx.err << fmt::format("stemcut time-merge: {} videos from {} documents\n",
                           merged.at("videos").size(), documents.size());
    return kExitOk;
  });
}

int RunTimeAccuracy(const TimeAccuracyCommandOptions& options, Context& ctx,
                    video::AccuracyReport* out) {
  return Guarded("time-accuracy", ctx, [&] {
    const nlohmann::json document = ReadJsonFile(options.input, kMaxTableBytes);
    const auto outcomes = WithJsonErrors(
        options.input, [&] { return video::OutcomesFromJson(document, options.input); });
    std::vector<video::VideoTiming> timings;
    std::vector<video::VideoTruth> truths;
    for (const auto& o : outcomes) {
      if (!o.timing) throw InputError(InFile(options.input), o.path + " was not timed: " + o.error);
      const std::string truth_path = video::TruthPathFor(o.path);
      const nlohmann::json truth = ReadJsonFile(truth_path);
      truths.push_back(WithJsonErrors(
          truth_path, [&] { return video::VideoTruth::FromJson(truth, truth_path); }));
      timings.push_back(*o.timing);
    }
    const video::AccuracyReport report = video::MeasureAccuracy(timings, truths);
    if (out) *out = report;
    const OutputTable table = report.ToTable();
    std::string text;
    if (options.format == OutputFormat::kCsv)
      text = ToCsv(table);
    else if (options.format == OutputFormat::kJson)
      text = DumpJson(ToJsonRows(table)) + "\n";
    else
      text = ToMarkdown(table);
    Emit(text, options.output, ctx);
    ctx.err << fmt::format(
        "stemcut time-accuracy: {} video{}; {}\n", report.videos, report.videos == 1 ? "" : "s",
        report.Passes() ? "meets the targets (≥ 95% within 1 unit, none beyond 2, no false events)"
                        : "MISSES the targets");
    return options.strict && !report.Passes() ? kExitInternal : kExitOk;
  });
}

int TimeMain(std::vector<std::string> args, Context& ctx) {
  TimeCommandOptions options;
  std::string shard;
  bool no_cache = false;
  options.batch.cache_dir = DefaultCacheDir();
  CLI::App app("Time laser_on, pierce, detach and laser_off in trial videos.", "time");
  app.add_option("videos", options.videos,
                 "Video files, or image sequences: a directory of numbered frames or a pattern "
                 "such as run3/img_%05d.tif (see docs/timing.md)");
  app.add_option("--roi", options.rois,
                 "Region in pixels of the decoded frame: spot=x,y,w,h, exit=x,y,w,h, fruit=x,y,w,h "
                 "(repeat the option for each region; a given region wins over the automatic one)")
      ->allow_extra_args(false);
  app.add_option("--config", options.config,
                 "YAML timing settings (and a videos list), see docs/timing.md");
  app.add_option(
      "--capture-fps", options.capture_fps,
      "Frame rate the scene was filmed at, for slow-motion files stored at a lower rate");
  app.add_option("--corrections", options.corrections,
                 "CSV of events set by hand: video,event,time_s,who,why (time_s may be none; with "
                 "--split-trials the video is a trial, recording.mp4#2); see docs/timing.md");
  app.add_option(
         "--frame-rate", options.batch.features.sequence_fps,
         "Capture rate of image sequences, frames/s (a timestamps.csv beside the frames wins)")
      ->check(CLI::Range(1e-6, 1e7));
  AddFormatOption(app, &options.format, {OutputFormat::kJson, OutputFormat::kCsv});
  app.add_option("--review", options.batch.review_dir,
                 "Write the review page (index.html: step through the frames, set events by hand, "
                 "export a corrections CSV) and per video a signals plot (SVG, PNG) and a contact "
                 "sheet into this directory");
  CLI::Option* split = app.add_flag(
      "--split-trials", options.batch.split_trials,
      "Each video is a recording of several laser cycles: time each cycle as a trial of "
      "its own, in bounded memory (the trial_* settings, docs/timing.md)");
  std::vector<std::string> decodes;
  for (video::RecordingDecode d : video::kRecordingDecodes)
    decodes.push_back(RecordingDecodeName(d));
  std::string decode = RecordingDecodeName(options.batch.recording_decode);
  app.add_option("--decode", decode,
                 "With --split-trials: windowed (a cheap skim without B-frames, then every frame "
                 "only around each laser cycle), whole (every frame), or auto: windowed when the "
                 "stream has B-frames. The trials are the same either way")
      ->check(CLI::IsMember(decodes))
      ->needs(split)
      ->capture_default_str();
  app.add_option("-j,--jobs", options.batch.jobs, "Videos timed at once (threads)");
  app.add_option("--cache", options.batch.cache_dir,
                 "Result cache directory (default ~/.cache/stemcut/time)");
  app.add_flag("--no-cache", no_cache, "Neither read nor write the cache");
  app.add_option("--shard", shard, "Time only shard K of N (K/N): videos i with i mod N = K-1");
  app.add_option("-o,--output", options.output,
                 "Write to this file (atomically) instead of stdout");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  if (no_cache) options.batch.cache_dir.clear();
  for (video::RecordingDecode d : video::kRecordingDecodes) {
    if (decode == RecordingDecodeName(d)) options.batch.recording_decode = d;
  }
  if (!shard.empty()) {
    video::Shard s;
    std::string error;
    if (!video::ParseShard(shard, &s, &error)) {
      ctx.err << "stemcut time: error: " << error << "\n";
      return kExitBadInput;
    }
    options.batch.shard = s;
  }
  return RunTime(options, ctx);
}

int TimeMergeMain(std::vector<std::string> args, Context& ctx) {
  TimeMergeCommandOptions options;
  CLI::App app("Merge the JSON documents of `stemcut time --shard K/N` runs into one.",
               "time-merge");
  app.add_option("inputs", options.inputs, "Shard documents")->required();
  AddFormatOption(app, &options.format, {OutputFormat::kJson, OutputFormat::kCsv});
  app.add_option("-o,--output", options.output,
                 "Write to this file (atomically) instead of stdout");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunTimeMerge(options, ctx);
}

int TimeAccuracyMain(std::vector<std::string> args, Context& ctx) {
  TimeAccuracyCommandOptions options;
  CLI::App app(
      "Accuracy of `stemcut time` on synthetic videos against their truth files "
      "(<video>.truth.json): per event, the share within one unit (a frame interval; for detach at "
      "least 10 ms) and the worst error.",
      "time-accuracy");
  app.add_option("input", options.input, "stemcut time --format json output")->required();
  AddFormatOption(app, &options.format,
                  {OutputFormat::kMd, OutputFormat::kCsv, OutputFormat::kJson});
  app.add_option("-o,--output", options.output,
                 "Write to this file (atomically) instead of stdout");
  app.add_flag("--strict", options.strict, "Exit 1 when the accuracy targets are missed");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunTimeAccuracy(options, ctx);
}

}  // namespace stemcut::cli
