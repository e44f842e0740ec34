#include "stemcut/video/trials.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "stemcut/core/error.h"
#include "stemcut/video/sequence.h"

namespace stemcut::video {
namespace {

// Times one cycle's frames as a video and moves its frames to the recording's.
VideoTiming TimeCycle(const std::string& path, VideoFeatures window, const TimingOptions& options,
                      int index) {
  FillUnknownTimestamps(path, &window.pts_s, window.pts_known);
  VideoTiming t = DetectEvents(window, options);
  for (EventResult& r : t.events) {
    if (r.event) r.event->frame += window.first_frame;
  }
  t.trial = TrialSpan{index, window.first_frame, window.frames, t.frame_times_s.front(),
                      t.frame_times_s.back()};
  return t;
}

// The streamed cycle finder of trials.h. Each frame appended to the window
// is fed to it; between cycles it drops the frames older than the preroll.
class CycleFinder {
 public:
  enum class Step { kNone, kClosed, kClosedByLimit };

  CycleFinder(const TimingOptions& o, const VideoFeatures& layout)
      : o_(o),
        cols_(layout.cols),
        rows_(layout.rows),
        cells_(layout.cells()),
        max_glow_cells_(std::max<size_t>(
            1, static_cast<size_t>(o.trial_max_glow_fraction * double(layout.cells())))),
        scale_(o.TimeScale(layout.info.fps_nominal)),
        lit_now_(layout.cells()) {}

  // Forgets the scene (the stream jumps): the next frame is the rest.
  void Reset() {
    rest_.clear();
    active_ = false;
    glow_run_ = 0;
    previous_s_ = std::numeric_limits<double>::quiet_NaN();
  }

  bool active() const { return active_; }
  // The scene time of the frame fed last, s (the capture time scale applied).
  double now_s() const { return previous_s_; }
  double scale() const { return scale_; }

  // The frame appended last to `*window`. On kClosed the window holds the
  // cycle, its preroll and the gap after it, and the caller takes it.
  Step Feed(VideoFeatures* window) {
    const int64_t i = window->frames - 1;
    // A frame without a timestamp takes its predecessor's for this pass.
    const double now_s =
        window->pts_known[i] || std::isnan(previous_s_) ? window->pts_s[i] * scale_ : previous_s_;
    const double dt = std::isnan(previous_s_) ? 0.0 : std::max(0.0, now_s - previous_s_);
    previous_s_ = now_s;
    const uint8_t* y = window->Luma(i);
    if (rest_.empty()) rest_.assign(y, y + cells_);
    // Branch-free loops over the cells (they vectorise): this runs on
    // every frame of the recording.
    size_t lit = 0;
    const float on_min_rise = float(o_.on_min_rise);
    for (size_t c = 0; c < cells_; ++c) {
      lit_now_[c] = float(y[c]) - rest_[c] >= on_min_rise ? 1 : 0;
      lit += lit_now_[c];
    }
    bool spot_lit = false;
    if (active_) {
      uint8_t any = 0;
      for (size_t c = 0; c < cells_; ++c) any |= lit_now_[c] & spot_[c];
      spot_lit = any != 0;
    }
    // Before a cycle: a small bright change anywhere; during one: the spot lit.
    const bool glow = active_ ? spot_lit : lit >= 1 && lit <= max_glow_cells_;
    const float alpha = static_cast<float>(1.0 - std::exp(-dt / o_.trial_rest_tau_s));
    const bool quiet = !active_ && !glow;
    const float follow_below = quiet ? std::numeric_limits<float>::infinity() : 0.5f * on_min_rise;
    for (size_t c = 0; c < cells_; ++c) {
      const float d = float(y[c]) - rest_[c];
      rest_[c] = d < follow_below ? rest_[c] + alpha * d : rest_[c];
    }
    if (!active_) {
      glow_run_ = glow ? glow_run_ + 1 : 0;
      const double keep_from_s = now_s - o_.trial_preroll_s - (glow_run_ ? dt : 0.0);
      if (glow_run_ >= 2) OpenCycle(now_s);
      // Keep only the preroll before the current frame (dropped in chunks).
      int64_t first_kept = 0;
      while (first_kept < window->frames - 1 && window->pts_s[first_kept] * scale_ < keep_from_s)
        ++first_kept;
      if (active_ || first_kept > std::max<int64_t>(32, window->frames / 2))
        DropFrontFrames(window, first_kept);
      return Step::kNone;
    }
    if (glow) last_glow_s_ = now_s;
    if (now_s - last_glow_s_ >= o_.trial_gap_s) return Close(*window, Step::kClosed);
    if (now_s - cycle_start_s_ >= o_.trial_max_s) return Close(*window, Step::kClosedByLimit);
    return Step::kNone;
  }

  // Ends the open cycle at the window's last frame (the end of the stream).
  void CloseAtEnd(const VideoFeatures& window) { Close(window, Step::kClosed); }

 private:
  void OpenCycle(double now_s) {
    // The spot: the cells lit now, grown by one cell for shake.
    spot_.assign(cells_, 0);
    for (int row = 0; row < rows_; ++row) {
      for (int col = 0; col < cols_; ++col) {
        if (!lit_now_[static_cast<size_t>(row) * cols_ + col]) continue;
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = row + dr, cc = col + dc;
            if (rr >= 0 && rr < rows_ && cc >= 0 && cc < cols_)
              spot_[static_cast<size_t>(rr) * cols_ + cc] = 1;
          }
        }
      }
    }
    active_ = true;
    cycle_start_s_ = now_s;
    last_glow_s_ = now_s;
  }

  Step Close(const VideoFeatures& window, Step step) {
    // The scene after a cycle (a fruit gone, a new one hung) is the new rest.
    const uint8_t* last = window.Luma(window.frames - 1);
    rest_.assign(last, last + cells_);
    active_ = false;
    glow_run_ = 0;
    return step;
  }

  const TimingOptions& o_;
  const int cols_, rows_;
  const size_t cells_, max_glow_cells_;
  const double scale_;
  std::vector<float> rest_;
  std::vector<uint8_t> spot_;  // per cell: lit when the cycle opened, or next to such a cell
  std::vector<uint8_t> lit_now_;
  bool active_ = false;
  int glow_run_ = 0;
  double cycle_start_s_ = 0.0, last_glow_s_ = 0.0;
  double previous_s_ = std::numeric_limits<double>::quiet_NaN();
};

// The trials of a recording as the cycles close: each is timed, lights
// without a laser_on are left out and noted on the next trial (or the last).
class TrialCollector {
 public:
  TrialCollector(const std::string& path, const TimingOptions& o) : path_(path), o_(o) {}

  void Add(VideoFeatures window, bool by_limit) {
    VideoTiming t = TimeCycle(path_, std::move(window), o_, static_cast<int>(trials_.size()) + 1);
    if (!t.at(EventKind::kLaserOn).event) {
      // A light that is not the laser (a reflection, a lamp in view): no trial.
      dropped_at_ +=
          fmt::format("{}{:.3f}-{:.3f} s", dropped_ ? ", " : "", t.trial->start_s, t.trial->end_s);
      ++dropped_;
      return;
    }
    if (by_limit) {
      t.warnings.push_back(fmt::format(
          "the glow lasted over trial_max_s ({:g} s); the trial was ended there", o_.trial_max_s));
    }
    if (dropped_) {
      t.warnings.push_back(DroppedNote("before"));
      dropped_ = 0;
      dropped_at_.clear();
    }
    trials_.push_back(std::move(t));
  }

  // Hands the frame just appended to `window` to `finder`; when that closes a
  // cycle, its frames are timed as a trial and `window` starts again as
  // `fresh` (no frames) at frame `next_first_frame`.
  void Step(CycleFinder* finder, VideoFeatures* window, const VideoFeatures& fresh,
            int64_t next_first_frame) {
    const CycleFinder::Step step = finder->Feed(window);
    if (step == CycleFinder::Step::kNone) return;
    Add(std::exchange(*window, fresh), step == CycleFinder::Step::kClosedByLimit);
    window->first_frame = next_first_frame;
  }

  // The end of the stream: a cycle still open is closed there and timed.
  void End(CycleFinder* finder, VideoFeatures* window) {
    if (!finder->active()) return;
    finder->CloseAtEnd(*window);
    Add(std::move(*window), false);
  }

  std::vector<VideoTiming> Finish() {
    if (dropped_ && !trials_.empty()) trials_.back().warnings.push_back(DroppedNote("after"));
    return std::move(trials_);
  }

 private:
  // The lights left out since the last trial, for the warning of the trial
  // `where` ("before" or "after") them.
  std::string DroppedNote(const char* where) const {
    return fmt::format("{} light{} {} this trial had no laser_on and {} left out ({})", dropped_,
                       dropped_ == 1 ? "" : "s", where, dropped_ == 1 ? "was" : "were",
                       dropped_at_);
  }

  const std::string& path_;
  const TimingOptions& o_;
  std::vector<VideoTiming> trials_;
  int dropped_ = 0;  // cycles without a laser_on, left out
  std::string dropped_at_;
};

void CheckFoundCycles(const std::string& path, const TimingOptions& o,
                      const std::vector<VideoTiming>& trials, int64_t frames) {
  if (!trials.empty()) return;
  throw InputError(
      InFile(path),
      fmt::format(
          "no laser cycle found: no glow of {:g} luma levels over the scene at rest in {} frames",
          o.on_min_rise, frames));
}

// Every frame decoded in full, once.
std::vector<VideoTiming> TimeWhole(const std::string& path, const TimingOptions& o,
                                   const FeatureOptions& feature_options, RecordingReport* report) {
  FeatureStream stream(path, feature_options);
  VideoFeatures window = stream.layout();
  CycleFinder finder(o, window);
  TrialCollector collector(path, o);
  double last_pts_s = 0.0;
  while (stream.AppendNext(&window)) {
    last_pts_s = window.pts_s.back();
    collector.Step(&finder, &window, stream.layout(), stream.frames_read());
  }
  collector.End(&finder, &window);
  CheckHasFrames(path, stream.frames_read(), stream.decode_errors());
  CheckStreamComplete(path, stream.layout().info, stream.frames_read(), last_pts_s);
  std::vector<VideoTiming> trials = collector.Finish();
  CheckFoundCycles(path, o, trials, stream.frames_read());
  if (report) {
    report->frames = stream.frames_read();
    report->frames_decoded_in_full = stream.frames_read();
  }
  return trials;
}

// A skim, then every frame in full only around the cycles it saw. Empty,
// with report->fallback set, when the windows cannot be decoded exactly (the
// caller then decodes the whole recording), or when `only_with_b_frames` and
// the stream has none (a skim would cost about a full decode).
std::optional<std::vector<VideoTiming>> TimeWindowed(const std::string& path,
                                                     const TimingOptions& o,
                                                     const FeatureOptions& feature_options,
                                                     bool only_with_b_frames,
                                                     RecordingReport* report) {
  FeatureStream stream(path, feature_options, /*skim=*/true);
  VideoFeatures window = stream.layout();
  if (only_with_b_frames && !window.info.has_b_frames) {
    report->fallback = "the stream has no B-frames for a skim to leave out";
    return std::nullopt;
  }
  CycleFinder finder(o, window);
  const double scale = finder.scale();
  // Scene times (scaled) of each cycle the skim saw, preroll and gap included.
  std::vector<std::pair<double, double>> spans;
  bool all_timed = true;
  double last_pts_s = 0.0;
  while (stream.AppendNext(&window)) {
    all_timed = all_timed && window.pts_known.back();
    last_pts_s = window.pts_s.back();
    if (finder.Feed(&window) == CycleFinder::Step::kNone) continue;
    spans.emplace_back(window.pts_s.front() * scale, finder.now_s());
    window = stream.layout();
  }
  if (finder.active()) spans.emplace_back(window.pts_s.front() * scale, finder.now_s());
  const int64_t skimmed = stream.frames_read();
  CheckHasFrames(path, skimmed, stream.decode_errors());
  CheckStreamComplete(path, stream.layout().info, skimmed, last_pts_s);
  report->frames_skimmed = skimmed;
  const auto fall_back = [&](std::string why) {
    report->fallback = std::move(why);
    return std::nullopt;
  };
  if (stream.decode_errors()) return fall_back("the skim met damaged packets");
  if (!all_timed) return fall_back("a frame has no timestamp");

  // Each window starts kWindowLeadRest time constants before the cycle's
  // preroll, for the scene at rest to settle from its first frame.
  constexpr double kWindowLeadRest = 3.0;
  // How much earlier than a window a seek is asked for, in turn, s.
  constexpr double kSeekBackS[] = {0.0, 1.0, 4.0, 16.0};
  const double lead_s = kWindowLeadRest * o.trial_rest_tau_s;
  std::vector<std::pair<double, double>> windows;
  for (const auto& [from_s, to_s] : spans) {
    if (!windows.empty() && from_s - lead_s <= windows.back().second)
      windows.back().second = to_s;
    else
      windows.emplace_back(from_s - lead_s, to_s);
  }
  finder.Reset();
  TrialCollector collector(path, o);
  int64_t decoded = 0, next_index = -1;
  for (const auto& [from_s, to_s] : windows) {
    // A cycle that went on longer in full than in the skim may reach into
    // the next window: decoding then goes on from where it is.
    bool seeked = false;  // the window's one frame is the keyframe a seek landed on
    if (!(finder.now_s() >= from_s)) {
      // A container without an index of keyframes (MPEG-TS) seeks by
      // searching timestamps and may land on a frame that is not a keyframe,
      // or after the time asked: then it is asked for an earlier time.
      for (const double back_s : kSeekBackS) {
        if (!stream.SeekToKeyframe((from_s - back_s) / scale))
          return fall_back("the container cannot seek");
        window = stream.layout();
        if (!stream.AppendNext(&window)) break;
        ++decoded;
        if (stream.last_index() < 0)
          return fall_back("the frames after a seek cannot be numbered by their packets' times");
        // A window from before the stream's start begins at its first frame.
        seeked = stream.last_keyframe() &&
                 (window.pts_s.back() * scale <= from_s || stream.last_index() == 0);
        if (seeked) break;
      }
      if (!seeked) return fall_back("no seek landed on a keyframe before a window");
      finder.Reset();
      window.first_frame = stream.last_index();
      next_index = -1;
    }
    bool more = true;
    while (seeked || (more = stream.AppendNext(&window))) {
      decoded += seeked ? 0 : 1;
      seeked = false;
      const int64_t index = stream.last_index();
      if (index < 0 || (next_index >= 0 && index != next_index))
        return fall_back("a frame after a seek is not where the skim saw it");
      next_index = index + 1;
      collector.Step(&finder, &window, stream.layout(), next_index);
      if (!finder.active() && finder.now_s() >= to_s) break;
    }
    if (!more) {
      collector.End(&finder, &window);
      break;
    }
  }
  report->windowed = true;
  report->frames = stream.skimmed_packets();
  report->frames_decoded_in_full = decoded;
  std::vector<VideoTiming> trials = collector.Finish();
  CheckFoundCycles(path, o, trials, skimmed);
  return trials;
}

}  // namespace

const char* RecordingDecodeName(RecordingDecode decode) {
  switch (decode) {
    case RecordingDecode::kAuto:
      return "auto";
    case RecordingDecode::kWindowed:
      return "windowed";
    case RecordingDecode::kWhole:
      return "whole";
  }
  return "?";
}

std::vector<VideoTiming> TimeRecording(const std::string& path, const TimingOptions& o,
                                       const FeatureOptions& feature_options,
                                       RecordingDecode decode, RecordingReport* report) {
  std::string error;
  if (!o.Validate(&error)) throw InputError(error);
  RecordingReport local;
  RecordingReport& r = report ? *report : local;
  r = RecordingReport{};
  if (decode != RecordingDecode::kWhole) {
    if (IsImageSequencePath(path)) {
      r.fallback = "an image sequence is read whole";
    } else if (auto trials =
                   TimeWindowed(path, o, feature_options, decode == RecordingDecode::kAuto, &r)) {
      return std::move(*trials);
    }
  }
  return TimeWhole(path, o, feature_options, &r);
}

}  // namespace stemcut::video
