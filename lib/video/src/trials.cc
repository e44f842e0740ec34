#include "stemcut/video/trials.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "stemcut/core/error.h"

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

}  // namespace

std::vector<VideoTiming> TimeRecording(const std::string& path, const TimingOptions& o,
                                       const FeatureOptions& feature_options) {
  std::string error;
  if (!o.Validate(&error)) throw InputError(error);
  FeatureStream stream(path, feature_options);
  VideoFeatures window = stream.layout();
  const size_t cells = window.cells();
  const size_t max_glow_cells =
      std::max<size_t>(1, static_cast<size_t>(o.trial_max_glow_fraction * double(cells)));
  const double scale = o.TimeScale(window.info.fps_nominal);
  std::vector<float> rest;
  std::vector<uint8_t> spot;  // per cell: lit when the cycle opened, or next to such a cell
  std::vector<uint8_t> lit_now(cells);
  bool active = false;
  int dropped = 0;  // cycles without a laser_on, left out
  std::string dropped_at;
  int glow_run = 0;
  double cycle_start_s = 0.0, last_glow_s = 0.0,
         previous_s = std::numeric_limits<double>::quiet_NaN();
  double last_pts_s = 0.0;
  std::vector<VideoTiming> trials;

  // The lights left out since the last trial, for the warning of the trial
  // `where` ("before" or "after") them.
  const auto dropped_note = [&](const char* where) {
    return fmt::format("{} light{} {} this trial had no laser_on and {} left out ({})", dropped,
                       dropped == 1 ? "" : "s", where, dropped == 1 ? "was" : "were", dropped_at);
  };
  const auto close = [&](bool by_limit) {
    // The scene after a cycle (a fruit gone, a new one hung) is the new rest.
    const uint8_t* last = window.Luma(window.frames - 1);
    rest.assign(last, last + cells);
    VideoTiming t = TimeCycle(path, std::move(window), o, static_cast<int>(trials.size()) + 1);
    if (!t.at(EventKind::kLaserOn).event) {
      // A light that is not the laser (a reflection, a lamp in view): no trial.
      dropped_at +=
          fmt::format("{}{:.3f}-{:.3f} s", dropped ? ", " : "", t.trial->start_s, t.trial->end_s);
      ++dropped;
    } else {
      if (by_limit) {
        t.warnings.push_back(fmt::format(
            "the glow lasted over trial_max_s ({:g} s); the trial was ended there", o.trial_max_s));
      }
      if (dropped) {
        t.warnings.push_back(dropped_note("before"));
        dropped = 0;
        dropped_at.clear();
      }
      trials.push_back(std::move(t));
    }
    window = stream.layout();
    window.first_frame = stream.frames_read();
    active = false;
    glow_run = 0;
  };

  while (stream.AppendNext(&window)) {
    const int64_t i = window.frames - 1;
    // A frame without a timestamp takes its predecessor's for this pass.
    const double now_s =
        window.pts_known[i] || std::isnan(previous_s) ? window.pts_s[i] * scale : previous_s;
    last_pts_s = window.pts_s[i];
    const double dt = std::isnan(previous_s) ? 0.0 : std::max(0.0, now_s - previous_s);
    previous_s = now_s;
    const uint8_t* y = window.Luma(i);
    if (rest.empty()) rest.assign(y, y + cells);
    // Branch-free loops over the cells (they vectorise): this runs on
    // every frame of the recording.
    size_t lit = 0;
    const float on_min_rise = float(o.on_min_rise);
    for (size_t c = 0; c < cells; ++c) {
      lit_now[c] = float(y[c]) - rest[c] >= on_min_rise ? 1 : 0;
      lit += lit_now[c];
    }
    bool spot_lit = false;
    if (active) {
      uint8_t any = 0;
      for (size_t c = 0; c < cells; ++c) any |= lit_now[c] & spot[c];
      spot_lit = any != 0;
    }
    // Before a cycle: a small bright change anywhere; during one: the spot lit.
    const bool glow = active ? spot_lit : lit >= 1 && lit <= max_glow_cells;
    const float alpha = static_cast<float>(1.0 - std::exp(-dt / o.trial_rest_tau_s));
    const bool quiet = !active && !glow;
    const float follow_below = quiet ? std::numeric_limits<float>::infinity() : 0.5f * on_min_rise;
    for (size_t c = 0; c < cells; ++c) {
      const float d = float(y[c]) - rest[c];
      rest[c] = d < follow_below ? rest[c] + alpha * d : rest[c];
    }
    if (!active) {
      glow_run = glow ? glow_run + 1 : 0;
      const double keep_from_s = now_s - o.trial_preroll_s - (glow_run ? dt : 0.0);
      if (glow_run >= 2) {
        // The spot: the cells lit now, grown by one cell for shake.
        spot.assign(cells, 0);
        const int cols = window.cols, rows = window.rows;
        for (int row = 0; row < rows; ++row) {
          for (int col = 0; col < cols; ++col) {
            if (!lit_now[static_cast<size_t>(row) * cols + col]) continue;
            for (int dr = -1; dr <= 1; ++dr) {
              for (int dc = -1; dc <= 1; ++dc) {
                const int rr = row + dr, cc = col + dc;
                if (rr >= 0 && rr < rows && cc >= 0 && cc < cols)
                  spot[static_cast<size_t>(rr) * cols + cc] = 1;
              }
            }
          }
        }
        active = true;
        cycle_start_s = now_s;
        last_glow_s = now_s;
      }
      // Keep only the preroll before the current frame (dropped in chunks).
      int64_t first_kept = 0;
      while (first_kept < window.frames - 1 && window.pts_s[first_kept] * scale < keep_from_s)
        ++first_kept;
      if (active || first_kept > std::max<int64_t>(32, window.frames / 2))
        DropFrontFrames(&window, first_kept);
      continue;
    }
    if (glow) last_glow_s = now_s;
    if (now_s - last_glow_s >= o.trial_gap_s)
      close(false);
    else if (now_s - cycle_start_s >= o.trial_max_s)
      close(true);
  }
  if (active) close(false);
  if (dropped && !trials.empty()) {
    trials.back().warnings.push_back(dropped_note("after"));
  }
  CheckHasFrames(path, stream.frames_read(), stream.decode_errors());
  CheckStreamComplete(path, stream.layout().info, stream.frames_read(), last_pts_s);
  if (trials.empty()) {
    throw InputError(
        InFile(path),
        fmt::format(
            "no laser cycle found: no glow of {:g} luma levels over the scene at rest in {} frames",
            o.on_min_rise, stream.frames_read()));
  }
  return trials;
}

}  // namespace stemcut::video
