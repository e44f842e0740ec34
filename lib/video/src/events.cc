// The events: laser_on and laser_off from the glow, pierce from the exit,
// detach from the fruit with the ballistic release fit; Run calls them in order.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "detector.h"
#include "stemcut/core/error.h"
#include "stemcut/core/number.h"
#include "stemcut/stats/regression.h"

namespace stemcut::video::detail {

Event Detector::MakeEvent(int64_t frame, double score) const {
  Event e;
  e.frame = frame;
  e.time_s = t_[frame];
  e.time_hi_s = t_[frame];
  e.time_lo_s = frame > 0 ? t_[frame - 1] : t_[frame];
  e.score = std::isfinite(score) ? std::round(score * 10.0) / 10.0 : 0.0;
  e.pts_estimated = !f_.pts_known[frame];
  return e;
}

std::vector<double> FramesBefore(const std::vector<double>& s, int64_t from, int64_t t,
                                 const TimingOptions& o) {
  const auto base_frames = static_cast<int64_t>(o.step_base_frames);
  return Slice(s, std::max(from, t - 1 - base_frames), t - 1);
}

namespace {

// A step found at frame t, rising from `before`, moved back (not past
// `floor`) over the frames before it that stand above `noise_floor` and show
// step_walkback_fraction of the step.
int64_t WalkBack(const std::vector<double>& s, int64_t t, double before, double noise_floor,
                 int64_t floor, const TimingOptions& o) {
  const double low = std::max(noise_floor, before + o.step_walkback_fraction * (s[t] - before));
  while (t - 1 > floor && s[t - 1] >= low) --t;
  return t;
}

}  // namespace

// The first frame at or after `from` (and before `to`) where `s` is at or above
// `threshold` in it and the next frame (or the next frame is at/after `to`),
// walked back (not past `floor`) while the frame before already shows a good
// part of the step: step_floor_sigmas noise sigmas (`sd`) above `baseline`
// and above step_walkback_fraction of the step at the crossing. (A frame
// exposed while the light came on shows part of the step; inter-frame codecs
// leak a fainter trace of a change into the frames before it, and that trace
// is not the event.)
//
// The step is measured from the level the signal held just before it: the
// median of up to step_base_frames frames before the crossing (the frame just
// before left out, it may show part of the step), when there are at least 3
// from `from` on, and never below `baseline`. Measured from `baseline`
// alone, a signal that had already risen after it (the glow's spill into the
// exit region growing after the laser_on frame) would let the walk run back
// over that whole plateau.
int64_t FindStep(const std::vector<double>& s, int64_t from, int64_t to, double baseline,
                 double threshold, double sd, int64_t floor, const TimingOptions& o) {
  for (int64_t t = from; t < to; ++t) {
    if (!(s[t] >= threshold)) continue;
    if (t + 1 < to && !(s[t + 1] >= threshold)) continue;
    const auto window = FramesBefore(s, from, t, o);
    const double before = window.size() >= 3 ? std::max(baseline, Median(window)) : baseline;
    return WalkBack(s, t, before, baseline + o.step_floor_sigmas * sd, floor, o);
  }
  return -1;
}

// A sudden step too small for the level threshold: the first frame t from
// `from` on (before `to`) where s[t] and s[t + 1] stand `min_step` (and
// threshold_sigmas noise sigmas of the level before it) above that level,
// the median of up to step_base_frames frames before t, and s[t + 1] stands as
// much above s[t - 2]: a rise within three frames, not a slow climb that the
// median lags behind. Walked back like FindStep.
int64_t FindSuddenStep(const std::vector<double>& s, int64_t from, int64_t to, double min_step,
                       double sd, int64_t floor, const TimingOptions& o) {
  for (int64_t t = from + 3; t + 1 < to; ++t) {
    const auto window = FramesBefore(s, from, t, o);
    if (window.size() < 3) continue;
    const double before = Median(window);
    const double step = std::max(min_step, o.threshold_sigmas * std::max(sd, MadSigma(window)));
    if (!(s[t] - before >= step && s[t + 1] - before >= step && s[t + 1] - s[t - 2] >= step)) {
      continue;
    }
    return WalkBack(s, t, before, before + o.step_floor_sigmas * sd, floor, o);
  }
  return -1;
}

void Detector::DetectGlow(VideoTiming* out) {
  EventResult& on = out->events[static_cast<int>(EventKind::kLaserOn)];
  EventResult& off = out->events[static_cast<int>(EventKind::kLaserOff)];
  if (!spot_ || spot_->empty()) {
    on.reason = "no glow found: no region brightened after the baseline (give --roi spot=x,y,w,h)";
    off.reason = "no laser_on";
    return;
  }
  const std::vector<double> s = MaxRise(*spot_);
  const auto base = Slice(s, 0, k_);
  const double b = Median(base);
  const double sd = std::max({o_.min_noise_sigma, MadSigma(base), sigma_});
  const double rise = std::max(o_.on_min_rise, o_.threshold_sigmas * sd);
  on_frame_ = FindStep(s, 1, n_, b, b + rise, sd, 0, o_);
  out->signals.push_back(Signal{"spot rise", s, b, b + rise});
  if (on_frame_ < 0) {
    on.reason = fmt::format(
        "no glow: the spot region never rose {:.0f} luma levels above its baseline", rise);
    off.reason = "no laser_on";
    return;
  }
  const auto plateau_values = Slice(s, on_frame_, on_frame_ + Frames(o_.plateau_s, 3));
  const double plateau = Median(plateau_values);
  on.event = MakeEvent(on_frame_, (plateau - b) / sd);
  on_frame_partial_ = s[on_frame_] - b < o_.off_fraction * (plateau - b);
  // The glow is often saturated, so its fall at laser_off shows as a drop to
  // well under the plateau rather than to the baseline.
  const double off_level = b + o_.off_fraction * (plateau - b);
  const auto hold = static_cast<int64_t>(o_.off_hold_frames);
  for (int64_t t = on_frame_ + 1; t < n_; ++t) {
    bool below = true;
    for (int64_t u = t; u < std::min(n_, t + hold) && below; ++u) below = s[u] < off_level;
    if (below) {
      off_frame_ = t;
      break;
    }
  }
  if (off_frame_ < 0) {
    off.reason = "the glow lasts to the end of the video";
  } else {
    off.event = MakeEvent(off_frame_, (plateau - b) / sd);
  }
}

// The light through a pierced stem often comes in two stages: a sudden step
// as the hole opens, then a slower climb as it widens. When the step alone
// stays under the level threshold, the threshold is first crossed on the
// climb, frames after the step, and the crossing's walk back stops at once:
// the frames before it already stand on the step's level. So a crossing at
// `crossing` is moved to a sudden step of exit_min_step found between `from`
// and it (FindSuddenStep) when the signal held at least that step above
// `base` on every frame after the step up to the crossing, and at least
// step_walkback_fraction of the crossing's own rise: the rise that reached
// the threshold started there. A step that fell back before the crossing (a
// flicker, an exposure dip's recovery) is not its start, nor is the fainter
// trace an inter-frame codec leaks into the frames before a sudden change.
int64_t Detector::EarlierSuddenStep(const std::vector<double>& s, int64_t from, int64_t crossing,
                                    double base, double sd) const {
  if (crossing < 0) return crossing;
  const int64_t step = FindSuddenStep(s, from, crossing + 1, o_.exit_min_step, sd, on_frame_, o_);
  if (step < 0 || step >= crossing) return crossing;
  const auto held = Slice(s, step + 1, crossing + 1);
  const double lowest = *std::min_element(held.begin(), held.end());
  const double held_rise =
      std::max(o_.exit_min_step, o_.step_walkback_fraction * (s[crossing] - base));
  return lowest - base >= held_rise ? step : crossing;
}

void Detector::DetectPierce(VideoTiming* out) {
  EventResult& pierce = out->events[static_cast<int>(EventKind::kPierce)];
  if (!exit_ || exit_->empty()) {
    pierce.reason = on_frame_ < 0
                        ? "no laser_on"
                        : "no light emerged beside the glow on the beam line (no exit region)";
    return;
  }
  const std::vector<double> e = MaxRise(*exit_);
  const auto base = Slice(e, 0, k_);
  double b = Median(base);
  const double sd = std::max({o_.min_noise_sigma, MadSigma(base), sigma_});
  const double rise = std::max(o_.exit_min_rise, o_.threshold_sigmas * sd);
  if (on_frame_ < 0) {
    out->signals.push_back(Signal{"exit rise", e, b, kNaN});
    pierce.reason = "no laser_on";
    return;
  }
  // Light through the stem comes before the stem is cut through: the pierce
  // is looked for between laser_on and the fall, or laser_off. Exit light
  // that comes as the fruit falls is the fall's (the cut stem and the fruit
  // moving off the beam line), and a step found there would hide a fainter
  // pierce before it. The fall starts fall_lead_s before the detach frame,
  // where the fruit's edge has moved beyond its shake.
  const int64_t fall_start =
      fall_frame_ >= 0 ? std::max(on_frame_ + 1, fall_frame_ - Frames(o_.fall_lead_s, 0)) : -1;
  const bool ends_at_fall = fall_start >= 0 && (off_frame_ < 0 || fall_start < off_frame_);
  const int64_t end = ends_at_fall ? fall_start : off_frame_ >= 0 ? off_frame_ : n_;
  // Light that reached the exit region with the glow itself is not a pierce:
  // its lowest level over the spill window is the pierce's base. A laser_on
  // frame exposed while the laser came on is left out when the window has
  // more: it shows only part of the spill, and would let the rest of it pass
  // for a pierce. It shows less than off_fraction of the glow, or, when the
  // glow saturates the spot from the first frame, less than off_fraction of
  // the spill the exit region shows in the next frame. Only when nothing
  // rises above the full spill is the laser_on frame's level taken as the
  // base after all: a pierce in the frame after laser_on (which the data
  // checks flag as too soon to resolve).
  const double b0 = b;
  const int64_t spill_end = std::min(end, on_frame_ + Frames(o_.glow_spill_s, 2));
  const bool spill_partial =
      on_frame_ + 1 < n_ && e[on_frame_] - b0 < o_.off_fraction * (e[on_frame_ + 1] - b0);
  const int64_t spill_begin = on_frame_partial_ || spill_partial
                                  ? std::min(on_frame_ + 1, std::max(on_frame_, spill_end - 1))
                                  : on_frame_;
  const auto spill_level = [&](int64_t from) {
    const auto after_on = Slice(e, from, spill_end);
    return after_on.empty() ? b0
                            : std::max(b0, *std::min_element(after_on.begin(), after_on.end()));
  };
  // The level step over the base b, from laser_on, moved to an earlier
  // sudden step from `from` on that led up to it.
  const auto level_step = [&](int64_t from) {
    return EarlierSuddenStep(
        e, from, FindStep(e, on_frame_ + 1, end, b, b + rise, sd, on_frame_, o_), b, sd);
  };
  b = spill_level(spill_begin);
  int64_t t = level_step(spill_begin);
  bool faint = false;
  if (t < 0 && o_.exit_min_step < rise) {
    t = FindSuddenStep(e, spill_begin, end, o_.exit_min_step, sd, on_frame_, o_);
    faint = t >= 0;
  }
  if (t < 0 && spill_partial && !on_frame_partial_ && spill_begin > on_frame_) {
    b = spill_level(on_frame_);
    t = level_step(on_frame_);
  }
  // The region's brightest cell may be the glow's halo, whose level hides a
  // dimmer cell's step (exit light of a few pixels beside the halo, in a
  // region larger than it). Then each cell is measured over its own level
  // through the spill (its lowest over spill_begin..spill_end), and the
  // signal is the largest such rise. Only a sudden step counts here, of
  // exit_min_step within three frames, that climbs on to the full rise
  // within glow_spill_s: the halo's cells brighten slowly as the glow
  // blooms, and none of them is held down by the brightest cell's level.
  int cell_of_step = -1;
  std::vector<double> own;
  if (t < 0 && (exit_->c1 - exit_->c0) * (exit_->r1 - exit_->r0) > 1 && spill_begin < spill_end) {
    std::vector<double> level;
    for (int y = exit_->r0; y < exit_->r1; ++y) {
      for (int x = exit_->c0; x < exit_->c1; ++x)
        level.push_back(std::max(0.0, LowestRise(y * f_.cols + x, spill_begin, spill_end)));
    }
    own.assign(n_, -kInfinity);
    for (int64_t u = 0; u < n_; ++u) {
      size_t i = 0;
      for (int y = exit_->r0; y < exit_->r1; ++y) {
        for (int x = exit_->c0; x < exit_->c1; ++x, ++i)
          own[u] = std::max(own[u], Rise(u, y * f_.cols + x) - level[i]);
      }
    }
    const int64_t step =
        FindSuddenStep(own, spill_begin, end, std::min(rise, o_.exit_min_step), sd, on_frame_, o_);
    if (step >= 0) {
      const auto after = Slice(own, step, std::min(end, step + Frames(o_.glow_spill_s, 2)));
      if (!after.empty() && *std::max_element(after.begin(), after.end()) >= rise) {
        t = step;
        size_t i = 0, best = 0;
        double top = -kInfinity;
        const int64_t at = std::min(n_ - 1, step + 1);
        for (int y = exit_->r0; y < exit_->r1; ++y) {
          for (int x = exit_->c0; x < exit_->c1; ++x, ++i) {
            const double v = Rise(at, y * f_.cols + x) - level[i];
            if (v > top) top = v, best = i, cell_of_step = y * f_.cols + x;
          }
        }
        b = level[best];
      }
    }
  }
  if (cell_of_step >= 0) {
    // The plot shows the cell-by-cell signal the step was found in.
    out->signals.push_back(Signal{"exit rise over each cell's spill", own, 0.0, rise});
  } else {
    out->signals.push_back(Signal{"exit rise", e, b, b + rise});
  }
  if (t < 0) {
    pierce.reason = fmt::format(
        "no light emerged in the exit region between laser_on and {} (needs a rise of {:.0f} luma "
        "levels, or a sudden one of {:.0f}){}",
        ends_at_fall      ? fmt::format("the detach at frame {}", fall_frame_)
        : off_frame_ >= 0 ? "laser_off"
                          : "the end",
        rise, std::min(rise, o_.exit_min_step),
        ends_at_fall ? "; light that came as the fruit fell is the fall's, not a pierce's (set a "
                       "fainter pierce by hand on the review page)"
                     : "");
    return;
  }
  if (faint) {
    out->warnings.push_back(fmt::format(
        "faint pierce: the exit light rose suddenly but stayed under the {:.0f} levels of "
        "exit_min_rise; check it on the review page",
        rise));
  }
  if (cell_of_step >= 0) {
    // The step's own cell: its level after the step, over the level it held
    // through the spill (b); its rise at laser_on is that spill level.
    std::vector<double> cell;
    RiseSeries(cell_of_step, &cell);
    const double level = Median(Slice(cell, t, std::min(end, t + Frames(o_.glow_spill_s, 2))));
    pierce.event = MakeEvent(t, (level - b) / sd);
    if (level > 0.0) out->exit_rise_at_laser_on = b / level;
    return;
  }
  const double level = Median(Slice(e, t, std::min(end, t + Frames(o_.glow_spill_s, 2))));
  pierce.event = MakeEvent(t, (level - b) / sd);
  if (level > b0) out->exit_rise_at_laser_on = (b - b0) / (level - b0);
}

void Detector::DetectDetach(VideoTiming* out) {
  EventResult& detach = out->events[static_cast<int>(EventKind::kDetach)];
  if (!fruit_ || fruit_->empty()) {
    detach.reason = "no fruit found: no red region below the spot (give --roi fruit=x,y,w,h)";
    return;
  }
  // The tracking band: the fruit's columns (widened by half) from a little
  // above its top to the bottom of the frame.
  const CellRect& fr = *fruit_;
  const int w = fr.c1 - fr.c0, h = fr.r1 - fr.r0;
  const int c0 = std::max(0, fr.c0 - w / 2), c1 = std::min(f_.cols, fr.c1 + w / 2);
  const int r0 = std::max(0, fr.r0 - std::max(1, h / 4)), r1 = f_.rows;
  const int band_rows = r1 - r0;
  std::vector<double> mass(band_rows);
  std::vector<double> top(n_, kNaN), total(n_, 0.0), row_peak(n_, 0.0);
  std::vector<std::vector<double>> masses(n_);
  for (int64_t t = 0; t < n_; ++t) {
    for (int y = r0; y < r1; ++y) {
      double m = 0.0;
      for (int x = c0; x < c1; ++x) {
        const int c = y * f_.cols + x;
        m += std::max(0.0, Redness(t, c) - o_.red_min);
      }
      mass[y - r0] = m;
      total[t] += m;
      row_peak[t] = std::max(row_peak[t], m);
    }
    masses[t] = mass;
  }
  const double half = 0.5 * Median(Slice(row_peak, 0, k_));
  const double mass0 = Median(Slice(total, 0, k_));
  if (!(half > 0.0)) {
    detach.reason = "the fruit region holds no red in the baseline frames";
    return;
  }
  // Top edge: where the row mass first crosses half the fruit's widest row,
  // interpolated between row centres; in pixels.
  for (int64_t t = 0; t < n_; ++t) {
    const auto& m = masses[t];
    for (int y = 0; y < band_rows; ++y) {
      if (m[y] < half) continue;
      double row = y;
      if (y > 0) row = (y - 1) + (half - m[y - 1]) / (m[y] - m[y - 1]);
      top[t] = (r0 + row + 0.5) * f_.cell_px;
      break;
    }
  }
  const auto rest = Slice(top, 0, k_);
  const double y0 = Median(rest);
  const double sd = std::max(o_.min_edge_sigma_px, MadSigma(rest));
  const double threshold = o_.fall_min_px + o_.fall_noise_sigmas * sd;
  std::vector<double> drop(n_, kNaN);
  for (int64_t t = 0; t < n_; ++t) drop[t] = top[t] - y0;
  out->signals.push_back(Signal{"fruit drop (px)", drop, 0.0, threshold});
  if (on_frame_ < 0) {
    detach.reason = "no laser_on";
    return;
  }
  auto gone = [&](int64_t t) {
    return std::isnan(top[t]) && total[t] < o_.gone_mass_fraction * mass0;
  };
  auto moving = [&](int64_t t) { return gone(t) || drop[t] >= threshold; };
  // Still falling in the next frame: lower still, gone, or its edge lost (a
  // fast fall under a long exposure smears the fruit over many rows, none
  // of them red enough to be its top; a fruit at rest keeps its edge).
  auto falling_on = [&](int64_t t) {
    return gone(t + 1) || std::isnan(top[t + 1]) || (moving(t + 1) && drop[t + 1] >= drop[t] - sd);
  };
  int64_t frame = -1;
  for (int64_t t = on_frame_ + 1; t < n_; ++t) {
    if (!moving(t)) continue;
    if (t + 1 < n_ && !falling_on(t)) continue;
    frame = t;
    break;
  }
  if (frame < 0) {
    detach.reason = "the fruit did not fall after laser_on";
    return;
  }
  // A fruit gone from the band fell at least to the band's bottom.
  const double frame_bottom_px = f_.rows * f_.cell_px;
  Event e = MakeEvent(frame, (gone(frame) ? frame_bottom_px - y0 : drop[frame]) / sd);
  // Release time from the fall: sqrt(drop) is linear in time from rest. The
  // frames just before the detach frame whose edge had already moved beyond
  // its shake at rest, though under the threshold, are the start of the fall
  // and join the fit (at a low frame rate they may be the only other point),
  // each lower than the frame after it by more than the shake: a falling
  // fruit gains speed, while one that sagged as the stem gave way holds
  // its new level, and such frames would pull the fitted release early.
  std::vector<double> ts, roots;
  int64_t first = frame;
  const auto lower_than = [&](int64_t a, int64_t b) {
    return std::isnan(drop[b]) || drop[a] < drop[b] - sd;
  };
  while (first - 1 > on_frame_ && !std::isnan(drop[first - 1]) &&
         drop[first - 1] >= o_.fall_noise_sigmas * sd && lower_than(first - 1, first)) {
    --first;
  }
  for (int64_t t = first; t < frame; ++t) {
    ts.push_back(t_[t]);
    roots.push_back(std::sqrt(drop[t]));
  }
  for (int64_t t = frame; t < n_ && static_cast<double>(ts.size()) < o_.ballistic_max_frames; ++t) {
    if (std::isnan(drop[t]) || drop[t] < threshold) break;
    if (top[t] > (f_.rows - 1) * f_.cell_px) break;  // the edge leaves the frame
    if (!roots.empty() && std::sqrt(drop[t]) < roots.back()) break;
    ts.push_back(t_[t]);
    roots.push_back(std::sqrt(drop[t]));
  }
  bool fitted = false;
  // sqrt(drop) against time is a line through the release (a fall from rest
  // drops ½ g (t − t0)²): its crossing of zero is the release time.
  if (const auto line = stats::LeastSquaresLine(ts, roots)) {
    if (line->slope > 0) {
      const double slope = line->slope;  // sqrt(px) per s
      const double t0 = line->XAtZero();
      // The fruit was still within half the threshold of rest at t_rest, so
      // it cannot have let go more than sqrt(threshold / 2) / slope before.
      int64_t at_rest = first - 1;
      while (at_rest > 0 && !(drop[at_rest] < 0.5 * threshold)) --at_rest;
      const double earliest = (at_rest >= 0 ? t_[at_rest] : t_[0]) -
                              std::sqrt(0.5 * threshold) / slope - 0.5 * interval_;
      if (t0 >= earliest && t0 <= e.time_s) {
        e.refined_time_s = t0;
        e.refined_method = "ballistic_fit";
        fitted = true;
      }
    }
  }
  if (!fitted) {
    e.refined_time_s = 0.5 * (e.time_lo_s + e.time_hi_s);
    e.refined_method = "bracket_mid";
  }
  detach.event = e;
}

VideoTiming Detector::Run() {
  VideoTiming out;
  out.path = f_.info.path;
  out.info = f_.info;
  out.frames = n_;
  out.decode_errors = f_.decode_errors;
  ComputeTimes(&out);
  out.frame_times_s = t_;
  const Roi frame{0, 0, f_.info.width, f_.info.height};
  for (RoiKind k : kRoiKinds) {
    const auto& r = o_.region(k);
    if (r && (r->x + r->width > frame.width || r->y + r->height > frame.height)) {
      throw InputError(InFile(f_.info.path),
                       fmt::format("ROI {}={} lies outside the {}x{} frame", ToString(k),
                                   r->ToString(), frame.width, frame.height));
    }
  }
  ComputeGainAndBaseline();
  FindSpotAndFruit();
  DetectGlow(&out);
  // The fall is timed before the exit region is looked for (a cell the fall
  // lights is no exit); its signal is still plotted after the exit's.
  const size_t signals_before_fall = out.signals.size();
  DetectDetach(&out);
  std::vector<Signal> fall_signals(
      out.signals.begin() + static_cast<std::ptrdiff_t>(signals_before_fall), out.signals.end());
  out.signals.resize(signals_before_fall);
  if (const auto& fall = out.at(EventKind::kDetach).event) fall_frame_ = fall->frame;
  FindExit(&out);
  DetectPierce(&out);
  out.signals.insert(out.signals.end(), fall_signals.begin(), fall_signals.end());
  UpdateDurations(&out);
  if (out.decode_errors > 0) {
    out.warnings.push_back(
        fmt::format("{} damaged packets or frames were skipped", out.decode_errors));
  }
  if (out.pts_unknown_frames > 0) {
    out.warnings.push_back(fmt::format(
        "{} frames had no usable timestamp; their times are interpolated", out.pts_unknown_frames));
  }
  if (n_ < 2 * k_) out.warnings.push_back("the video is too short for a reliable baseline");
  return out;
}

}  // namespace stemcut::video::detail
