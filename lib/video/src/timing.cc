#include "stemcut/video/timing.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <fmt/format.h>

#include "stemcut/core/error.h"
#include "stemcut/core/number.h"
#include "stemcut/core/output_table.h"
#include "stemcut/stats/order.h"

namespace stemcut::video {

const char* ToString(EventKind kind) {
  switch (kind) {
    case EventKind::kLaserOn: return "laser_on";
    case EventKind::kPierce: return "pierce";
    case EventKind::kDetach: return "detach";
    case EventKind::kLaserOff: return "laser_off";
  }
  return "?";
}

bool FromString(std::string_view name, EventKind* kind) {
  for (EventKind k : kEventKinds) {
    if (name == ToString(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

const char* ToString(RoiKind kind) {
  switch (kind) {
    case RoiKind::kSpot: return "spot";
    case RoiKind::kExit: return "exit";
    case RoiKind::kFruit: return "fruit";
  }
  return "?";
}

bool FromString(std::string_view name, RoiKind* kind) {
  for (RoiKind k : kRoiKinds) {
    if (name == ToString(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

std::optional<Roi>& TimingOptions::region(RoiKind kind) {
  switch (kind) {
    case RoiKind::kSpot: return spot;
    case RoiKind::kExit: return exit;
    case RoiKind::kFruit: break;
  }
  return fruit;
}

const std::optional<Roi>& TimingOptions::region(RoiKind kind) const {
  return const_cast<TimingOptions*>(this)->region(kind);
}

void TimingOptions::SetRegions(const std::array<std::optional<Roi>, 3>& regions) {
  for (RoiKind k : kRoiKinds) {
    if (const auto& r = regions[static_cast<int>(k)]) region(k) = r;
  }
}

bool TimingOptions::Validate(std::string* error) const {
  if (!(capture_fps == 0.0 || (capture_fps >= 1.0 && capture_fps <= 100000.0))) {
    *error = "capture_fps must be 0 (the container's timestamps are the scene's) or in [1, 100000] frames/s";
    return false;
  }
  for (const TimingSettingInfo& s : kTimingSettings) {
    const double v = this->*s.field;
    if (v >= s.min && v <= s.max) continue;  // false for NaN
    *error = fmt::format("{} must be in [{:g}, {:g}] {}, got {:g}", s.key, s.min, s.max, s.unit, v);
    return false;
  }
  if (trial_preroll_s < baseline_s) {
    *error = fmt::format("trial_preroll_s ({:g} s) must be at least baseline_s ({:g} s): each trial's baseline "
                         "comes from its preroll", trial_preroll_s, baseline_s);
    return false;
  }
  return true;
}

nlohmann::json TimingOptions::ToJson() const {
  auto roi = [](const std::optional<Roi>& r) -> nlohmann::json {
    return r ? nlohmann::json(r->ToString()) : nlohmann::json(nullptr);
  };
  nlohmann::json j = {{"roi_spot", roi(spot)}, {"roi_exit", roi(exit)}, {"roi_fruit", roi(fruit)},
                      {"capture_fps", capture_fps}};
  for (const TimingSettingInfo& s : kTimingSettings) j[std::string(s.key)] = this->*s.field;
  return j;
}

nlohmann::json TimingOptions::ConfigJson() const {
  nlohmann::json roi = nlohmann::json::object();
  for (RoiKind k : kRoiKinds) {
    if (const auto& r = region(k)) roi[ToString(k)] = {r->x, r->y, r->width, r->height};
  }
  nlohmann::json j = {{"roi", roi}, {"capture_fps", capture_fps}};
  for (const TimingSettingInfo& s : kTimingSettings) j[std::string(s.key)] = this->*s.field;
  return j;
}

namespace {

using stats::Median;
using stats::MadSigma;

std::vector<double> Slice(const std::vector<double>& v, int64_t from, int64_t to) {
  from = std::clamp<int64_t>(from, 0, static_cast<int64_t>(v.size()));
  to = std::clamp<int64_t>(to, from, static_cast<int64_t>(v.size()));
  std::vector<double> out;
  for (int64_t i = from; i < to; ++i) {
    if (!std::isnan(v[i])) out.push_back(v[i]);
  }
  return out;
}

// Cells of the grid covered (even partly) by a rectangle in pixels.
struct CellRect {
  int c0 = 0, r0 = 0, c1 = 0, r1 = 0;  // half-open [c0, c1) × [r0, r1)
  bool empty() const { return c1 <= c0 || r1 <= r0; }
};

CellRect ToCells(const Roi& roi, const VideoFeatures& f) {
  CellRect r;
  r.c0 = std::clamp(roi.x / f.cell_px, 0, f.cols);
  r.r0 = std::clamp(roi.y / f.cell_px, 0, f.rows);
  r.c1 = std::clamp((roi.x + roi.width + f.cell_px - 1) / f.cell_px, r.c0, f.cols);
  r.r1 = std::clamp((roi.y + roi.height + f.cell_px - 1) / f.cell_px, r.r0, f.rows);
  if (r.c1 == r.c0 && r.c0 < f.cols) ++r.c1;
  if (r.r1 == r.r0 && r.r0 < f.rows) ++r.r1;
  return r;
}

Roi ToPixels(const CellRect& r, const VideoFeatures& f, int pad_cells) {
  const int c0 = std::max(0, r.c0 - pad_cells), r0 = std::max(0, r.r0 - pad_cells);
  const int c1 = std::min(f.cols, r.c1 + pad_cells), r1 = std::min(f.rows, r.r1 + pad_cells);
  return Roi{c0 * f.cell_px, r0 * f.cell_px, (c1 - c0) * f.cell_px, (r1 - r0) * f.cell_px};
}

// The 8-connected component of `member` cells that contains `seed`.
CellRect GrowComponent(const VideoFeatures& f, const std::vector<uint8_t>& member, int seed,
                       int* count) {
  std::vector<uint8_t> seen(member.size(), 0);
  std::deque<int> queue{seed};
  seen[seed] = 1;
  CellRect box{seed % f.cols, seed / f.cols, seed % f.cols + 1, seed / f.cols + 1};
  *count = 0;
  while (!queue.empty()) {
    const int c = queue.front();
    queue.pop_front();
    ++*count;
    const int x = c % f.cols, y = c / f.cols;
    box.c0 = std::min(box.c0, x);
    box.r0 = std::min(box.r0, y);
    box.c1 = std::max(box.c1, x + 1);
    box.r1 = std::max(box.r1, y + 1);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= f.cols || ny >= f.rows) continue;
        const int nc = ny * f.cols + nx;
        if (member[nc] && !seen[nc]) {
          seen[nc] = 1;
          queue.push_back(nc);
        }
      }
    }
  }
  return box;
}

// The working state of one detection.
class Detector {
 public:
  Detector(const VideoFeatures& f, const TimingOptions& o) : f_(f), o_(o), n_(f.frames) {}

  VideoTiming Run();

 private:
  void ComputeTimes(VideoTiming* out);
  void ComputeGainAndBaseline();
  // Gain-corrected luma of a cell over its baseline, less the cell's own
  // restlessness at rest (edges that shake or flicker need a larger rise).
  double Rise(int64_t t, int cell) const {
    return f_.Luma(t)[cell] / gain_[t] - baseline_[cell] - restless_[cell];
  }
  double Redness(int64_t t, int cell) const {
    return (double(f_.Cr(t)[cell]) - double(f_.Cb(t)[cell])) / gain_[t];
  }
  std::vector<double> MaxRise(const CellRect& r) const;
  void FindRois(VideoTiming* out);
  void DetectGlow(VideoTiming* out);
  void DetectPierce(VideoTiming* out);
  void DetectDetach(VideoTiming* out);
  Event MakeEvent(int64_t frame, double score) const;
  int64_t Frames(double seconds, int64_t at_least) const {
    return std::max<int64_t>(at_least, std::llround(seconds / interval_));
  }

  const VideoFeatures& f_;
  const TimingOptions& o_;
  const int64_t n_;
  std::vector<double> t_;  // scaled presentation times
  double interval_ = 0.0;  // median frame interval, scaled
  int64_t k_ = 5;          // baseline frames
  std::vector<double> gain_;
  std::vector<double> baseline_;  // per cell
  std::vector<double> restless_;  // per cell: baseline swing beyond plain noise, levels
  double sigma_ = 1.0;            // noise of one cell's corrected luma, levels
  std::optional<CellRect> spot_, exit_, fruit_;
  std::vector<int64_t> onset_;  // per cell: first frame of a lasting rise, -1 when none
  std::vector<double> peak_;    // per cell: largest rise
  int64_t on_frame_ = -1, off_frame_ = -1;
  // The laser_on frame shows less than off_fraction of the glow's plateau:
  // exposed while the laser came on.
  bool on_frame_partial_ = false;
};

void Detector::ComputeTimes(VideoTiming* out) {
  // The stream's frame rate. A variable-rate stream's container average
  // counts its dropped frames (a 60 fps clip with gaps averages 52.8 frames/s),
  // so when the timestamps are unevenly spaced the rate is that of their
  // usual spacing, the median interval, to 0.001 frames/s.
  std::vector<double> stamped;
  for (int64_t i = 1; i < n_; ++i) {
    if (f_.pts_known[i] && f_.pts_known[i - 1]) stamped.push_back(f_.pts_s[i] - f_.pts_s[i - 1]);
  }
  if (!stamped.empty()) {
    const double usual = Median(stamped);
    const double tolerance = std::max(0.05 * usual, 1.5 * f_.info.timestamp_tick_s);
    const bool uneven =
        std::any_of(stamped.begin(), stamped.end(), [&](double d) { return std::abs(d - usual) > tolerance; });
    if (uneven && usual > 0.0) out->info.fps_nominal = std::round(1000.0 / usual) / 1000.0;
  }
  out->time_scale = o_.TimeScale(out->info.fps_nominal);
  t_.resize(n_);
  for (int64_t i = 0; i < n_; ++i) t_[i] = f_.pts_s[i] * out->time_scale;
  std::vector<double> intervals;
  for (int64_t i = 1; i < n_; ++i) intervals.push_back(t_[i] - t_[i - 1]);
  interval_ = intervals.empty() ? (out->info.fps_nominal > 0 ? out->time_scale / out->info.fps_nominal : 1.0)
                                : Median(intervals);
  if (!(interval_ > 0.0)) interval_ = 1e-3;
  out->median_frame_interval_s = interval_;
  const double rounding = std::max(0.05 * interval_, 1.5 * f_.info.timestamp_tick_s * out->time_scale);
  for (int64_t i = 1; i < n_; ++i) {
    const double d = t_[i] - t_[i - 1];
    out->max_frame_gap_s = std::max(out->max_frame_gap_s, d);
    if (f_.pts_known[i] && f_.pts_known[i - 1] && std::abs(d - interval_) > rounding) out->vfr = true;
  }
  for (uint8_t k : f_.pts_known) out->pts_unknown_frames += k ? 0 : 1;
  k_ = std::clamp<int64_t>(std::llround(o_.baseline_s / interval_), 5, std::max<int64_t>(5, n_ / 4));
  k_ = std::min(k_, n_);
}

void Detector::ComputeGainAndBaseline() {
  const size_t cells = f_.cells();
  std::vector<double> medians(n_);
  for (int64_t t = 0; t < n_; ++t) {
    int histogram[256] = {};
    const uint8_t* y = f_.Luma(t);
    for (size_t c = 0; c < cells; ++c) ++histogram[y[c]];
    size_t seen = 0;
    int level = 0;
    while (level < 255 && (seen += histogram[level]) * 2 < cells) ++level;
    medians[t] = std::max(1, level);
  }
  const double reference = Median(Slice(medians, 0, k_));
  gain_.resize(n_);
  for (int64_t t = 0; t < n_; ++t) gain_[t] = std::max(0.05, medians[t] / reference);
  baseline_.assign(cells, 0.0);
  std::vector<double> values(k_), residuals;
  residuals.reserve(cells * k_);
  for (size_t c = 0; c < cells; ++c) {
    for (int64_t t = 0; t < k_; ++t) values[t] = f_.Luma(t)[c] / gain_[t];
    baseline_[c] = Median(values);
    for (double v : values) residuals.push_back(v - baseline_[c]);
  }
  sigma_ = std::max(o_.min_noise_sigma, MadSigma(residuals));
  // A cell whose baseline swings more than noise does (an edge under shake)
  // must rise by that much more before it counts.
  restless_.assign(cells, 0.0);
  for (size_t c = 0; c < cells; ++c) {
    double swing = 0.0;
    for (int64_t t = 0; t < k_; ++t) swing = std::max(swing, std::abs(residuals[c * k_ + t]));
    restless_[c] = std::max(0.0, o_.restless_gain * swing - o_.restless_free_sigmas * sigma_);
  }
}

std::vector<double> Detector::MaxRise(const CellRect& r) const {
  std::vector<double> s(n_, -kInfinity);
  for (int64_t t = 0; t < n_; ++t) {
    for (int y = r.r0; y < r.r1; ++y) {
      for (int x = r.c0; x < r.c1; ++x) s[t] = std::max(s[t], Rise(t, y * f_.cols + x));
    }
  }
  return s;
}

void Detector::FindRois(VideoTiming* out) {
  const int cells = static_cast<int>(f_.cells());
  const double low = std::min(o_.on_min_rise, o_.exit_min_rise);
  const double threshold = std::max(low, o_.threshold_sigmas * sigma_);
  // Onset of a lasting rise in every cell (two frames in a row above threshold).
  onset_.assign(cells, -1);
  peak_.assign(cells, 0.0);
  for (int64_t t = 1; t < n_; ++t) {
    for (int c = 0; c < cells; ++c) {
      const double rise = Rise(t, c);
      peak_[c] = std::max(peak_[c], rise);
      if (onset_[c] < 0 && rise >= threshold && (t + 1 == n_ || Rise(t + 1, c) >= threshold)) {
        onset_[c] = t;
      }
    }
  }
  const int64_t same = Frames(o_.onset_merge_s, 2);  // onsets this close count as one event
  const double on_threshold = std::max(o_.on_min_rise, o_.threshold_sigmas * sigma_);
  if (o_.spot) {
    spot_ = ToCells(*o_.spot, f_);
  } else {
    int64_t first = -1;
    for (int c = 0; c < cells; ++c) {
      if (onset_[c] >= 0 && peak_[c] >= on_threshold && (first < 0 || onset_[c] < first)) first = onset_[c];
    }
    if (first >= 0) {
      std::vector<uint8_t> member(cells, 0);
      int seed = -1;
      for (int c = 0; c < cells; ++c) {
        member[c] = onset_[c] >= 0 && onset_[c] <= first + same && peak_[c] >= on_threshold;
        if (member[c] && (seed < 0 || peak_[c] > peak_[seed])) seed = c;
      }
      int count = 0;
      spot_ = GrowComponent(f_, member, seed, &count);
      const CellRect padded{std::max(0, spot_->c0 - 1), std::max(0, spot_->r0 - 1),
                            std::min(f_.cols, spot_->c1 + 1), std::min(f_.rows, spot_->r1 + 1)};
      spot_ = padded;
    }
  }
  if (o_.exit) {
    exit_ = ToCells(*o_.exit, f_);
  } else if (spot_) {
    const CellRect s = *spot_;
    const int h = std::max(2, s.r1 - s.r0);
    const int64_t spot_onset = [&] {
      int64_t first = -1;
      for (int y = s.r0; y < s.r1; ++y) {
        for (int x = s.c0; x < s.c1; ++x) {
          const int64_t o = onset_[y * f_.cols + x];
          if (o >= 0 && (first < 0 || o < first)) first = o;
        }
      }
      return first;
    }();
    const double exit_threshold = std::max(o_.exit_min_rise, o_.threshold_sigmas * sigma_);
    // Candidates: cells that rise later than the glow, high enough, in the
    // rows beside the spot, outside `excluded`, in `rows`.
    std::vector<uint8_t> member(cells, 0);
    int seed = -1;
    const auto search = [&](const std::vector<uint8_t>& excluded, int row0, int row1) {
      std::fill(member.begin(), member.end(), 0);
      seed = -1;
      for (int y = std::max(0, row0); y < std::min(f_.rows, row1); ++y) {
        for (int x = 0; x < f_.cols; ++x) {
          const int c = y * f_.cols + x;
          if (excluded[c]) continue;
          if (onset_[c] < 0 || peak_[c] < exit_threshold) continue;
          if (spot_onset >= 0 && onset_[c] <= spot_onset + same) continue;  // lit with the glow
          member[c] = 1;
          if (seed < 0 || onset_[c] < onset_[seed] || (onset_[c] == onset_[seed] && peak_[c] > peak_[seed])) {
            seed = c;
          }
        }
      }
    };
    // First beyond the spot's box and its rim (the columns it spans): its
    // rim brightens as the glow blooms and smoke rises through it.
    std::vector<uint8_t> strip(cells, 0);
    for (int y = 0; y < f_.rows; ++y) {
      for (int x = std::max(0, s.c0 - 1); x < std::min(f_.cols, s.c1 + 1); ++x) strip[y * f_.cols + x] = 1;
    }
    search(strip, s.r0 - h, s.r1 + h);
    if (seed < 0) {
      // An exit a few pixels from the glow (a thin stem, a close camera)
      // lies inside the spot's box: then only the glow's own cells, grown by
      // one, are left out, and the candidates must lie level with the glow's
      // cells, on the beam line, not above them where smoke rises.
      std::vector<uint8_t> near_glow(cells, 0);
      int core_r0 = f_.rows, core_r1 = 0;
      for (int y = s.r0; y < s.r1; ++y) {
        for (int x = s.c0; x < s.c1; ++x) {
          const int c = y * f_.cols + x;
          if (onset_[c] < 0 || spot_onset < 0 || onset_[c] > spot_onset + same) continue;
          core_r0 = std::min(core_r0, y);
          core_r1 = std::max(core_r1, y + 1);
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              if (y + dy >= 0 && y + dy < f_.rows && x + dx >= 0 && x + dx < f_.cols) {
                near_glow[(y + dy) * f_.cols + x + dx] = 1;
              }
            }
          }
        }
      }
      if (core_r0 < core_r1) search(near_glow, core_r0, core_r1);
    }
    if (seed >= 0) {
      int count = 0;
      const CellRect e = GrowComponent(f_, member, seed, &count);
      exit_ = CellRect{std::max(0, e.c0 - 1), std::max(0, e.r0 - 1), std::min(f_.cols, e.c1 + 1),
                       std::min(f_.rows, e.r1 + 1)};
    }
  }
  if (o_.fruit) {
    fruit_ = ToCells(*o_.fruit, f_);
  } else {
    std::vector<uint8_t> member(cells, 0);
    std::vector<double> values(k_);
    const int first_row = spot_ ? spot_->r1 : 0;
    for (int c = first_row * f_.cols; c < cells; ++c) {
      for (int64_t t = 0; t < k_; ++t) values[t] = Redness(t, static_cast<int>(c));
      member[c] = Median(values) >= o_.red_min;
    }
    int best_count = 0;
    std::vector<uint8_t> done(cells, 0);
    for (int c = 0; c < cells; ++c) {
      if (!member[c] || done[c]) continue;
      int count = 0;
      const CellRect box = GrowComponent(f_, member, c, &count);
      for (int y = box.r0; y < box.r1; ++y) {
        for (int x = box.c0; x < box.c1; ++x) done[y * f_.cols + x] = 1;
      }
      if (count > best_count && count >= 4) {
        best_count = count;
        fruit_ = box;
      }
    }
  }
  const std::optional<CellRect>* found[3] = {&spot_, &exit_, &fruit_};
  for (RoiKind kind : kRoiKinds) {
    const int k = static_cast<int>(kind);
    const std::optional<Roi>& given = o_.region(kind);
    out->roi_given[k] = given.has_value();
    if (given) out->rois[k] = *given;
    else if (*found[k]) out->rois[k] = ToPixels(**found[k], f_, 0);
  }
}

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

// The first frame at or after `from` (and before `to`) where `s` is at or above
// `threshold` in it and the next frame (or the next frame is at/after `to`),
// walked back (not past `floor`) while the frame before already shows a good
// part of the step: above `noise_floor` and above 40% of the step at the
// crossing. (Inter-frame codecs leak a faint trace of a change into the frames
// before it; that trace is not the event.)
int64_t FindStep(const std::vector<double>& s, int64_t from, int64_t to, double baseline,
                 double threshold, double noise_floor, int64_t floor, double walkback_fraction) {
  for (int64_t t = from; t < to; ++t) {
    if (!(s[t] >= threshold)) continue;
    if (t + 1 < to && !(s[t + 1] >= threshold)) continue;
    const double low = std::max(noise_floor, baseline + walkback_fraction * (s[t] - baseline));
    while (t - 1 > floor && s[t - 1] >= low) --t;
    return t;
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
  on_frame_ = FindStep(s, 1, n_, b, b + rise, b + o_.step_floor_sigmas * sd, 0, o_.step_walkback_fraction);
  out->signals.push_back(Signal{"spot rise", s, b, b + rise});
  if (on_frame_ < 0) {
    on.reason = fmt::format("no glow: the spot region never rose {:.0f} luma levels above its baseline",
                            rise);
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

void Detector::DetectPierce(VideoTiming* out) {
  EventResult& pierce = out->events[static_cast<int>(EventKind::kPierce)];
  if (!exit_ || exit_->empty()) {
    pierce.reason = on_frame_ < 0 ? "no laser_on"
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
  const int64_t end = off_frame_ >= 0 ? off_frame_ : n_;
  // Light that reached the exit region with the glow itself is not a pierce:
  // its lowest level over the spill window is the pierce's base. A laser_on
  // frame exposed while the laser came on (it shows less than off_fraction of
  // the glow) is left out when the window has more: it shows only part of the
  // spill, and would let the rest of it pass for a pierce.
  const double b0 = b;
  const int64_t spill_end = std::min(end, on_frame_ + Frames(o_.glow_spill_s, 2));
  const int64_t spill_begin = on_frame_partial_ ? std::min(on_frame_ + 1, std::max(on_frame_, spill_end - 1)) : on_frame_;
  const auto after_on = Slice(e, spill_begin, spill_end);
  if (!after_on.empty()) b = std::max(b, *std::min_element(after_on.begin(), after_on.end()));
  const int64_t t = FindStep(e, on_frame_ + 1, end, b, b + rise, b + o_.step_floor_sigmas * sd, on_frame_,
                            o_.step_walkback_fraction);
  out->signals.push_back(Signal{"exit rise", e, b, b + rise});
  if (t < 0) {
    pierce.reason = fmt::format(
        "no light emerged in the exit region between laser_on and {} (needs a rise of {:.0f} luma levels)",
        off_frame_ >= 0 ? "laser_off" : "the end", rise);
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
  auto gone = [&](int64_t t) { return std::isnan(top[t]) && total[t] < o_.gone_mass_fraction * mass0; };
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
  // and join the fit (at a low frame rate they may be the only other point).
  std::vector<double> ts, roots;
  int64_t first = frame;
  const auto lower_than = [&](int64_t a, int64_t b) { return std::isnan(drop[b]) || drop[a] < drop[b]; };
  while (first - 1 > on_frame_ && !std::isnan(drop[first - 1]) && drop[first - 1] >= o_.fall_noise_sigmas * sd &&
         lower_than(first - 1, first)) {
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
  if (ts.size() >= 2) {
    double mt = 0, mr = 0;
    for (size_t i = 0; i < ts.size(); ++i) {
      mt += ts[i];
      mr += roots[i];
    }
    mt /= ts.size();
    mr /= ts.size();
    double sxy = 0, sxx = 0;
    for (size_t i = 0; i < ts.size(); ++i) {
      sxy += (ts[i] - mt) * (roots[i] - mr);
      sxx += (ts[i] - mt) * (ts[i] - mt);
    }
    if (sxx > 0 && sxy > 0) {
      const double slope = sxy / sxx;  // sqrt(px) per s
      const double t0 = mt - mr / slope;
      // The fruit was still within half the threshold of rest at t_rest, so
      // it cannot have let go more than sqrt(threshold / 2) / slope before.
      int64_t at_rest = first - 1;
      while (at_rest > 0 && !(drop[at_rest] < 0.5 * threshold)) --at_rest;
      const double earliest = (at_rest >= 0 ? t_[at_rest] : t_[0]) - std::sqrt(0.5 * threshold) / slope - 0.5 * interval_;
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
                       fmt::format("ROI {}={} lies outside the {}x{} frame", ToString(k), r->ToString(),
                                   frame.width, frame.height));
    }
  }
  ComputeGainAndBaseline();
  FindRois(&out);
  DetectGlow(&out);
  DetectPierce(&out);
  DetectDetach(&out);
  UpdateDurations(&out);
  if (out.decode_errors > 0) {
    out.warnings.push_back(fmt::format("{} damaged packets or frames were skipped", out.decode_errors));
  }
  if (out.pts_unknown_frames > 0) {
    out.warnings.push_back(fmt::format("{} frames had no usable timestamp; their times are interpolated",
                                       out.pts_unknown_frames));
  }
  if (n_ < 2 * k_) out.warnings.push_back("the video is too short for a reliable baseline");
  return out;
}

nlohmann::json RoiJson(const std::optional<Roi>& r, bool given) {
  if (!r) return nullptr;
  return {{"x", r->x}, {"y", r->y}, {"w", r->width}, {"h", r->height}, {"source", given ? "given" : "auto"}};
}

}  // namespace

void UpdateDurations(VideoTiming* timing) {
  const auto& on = timing->at(EventKind::kLaserOn).event;
  const auto& pierce = timing->at(EventKind::kPierce).event;
  const auto& detach = timing->at(EventKind::kDetach).event;
  timing->pierce_time_s.reset();
  timing->cut_time_s.reset();
  if (on && pierce) timing->pierce_time_s = pierce->time_s - on->time_s;
  if (on && detach) timing->cut_time_s = detach->refined_time_s.value_or(detach->time_s) - on->time_s;
}

VideoTiming DetectEvents(const VideoFeatures& features, const TimingOptions& options) {
  std::string error;
  if (!options.Validate(&error)) throw InputError(error);
  return Detector(features, options).Run();
}

VideoTiming TimeVideo(const std::string& path, const TimingOptions& options,
                      const FeatureOptions& feature_options) {
  std::string error;
  if (!options.Validate(&error)) throw InputError(error);
  return DetectEvents(ExtractFeatures(path, feature_options), options);
}

nlohmann::json ToJson(const VideoTiming& v) {
  nlohmann::json events = nlohmann::json::object(), reasons = nlohmann::json::object(),
                 corrections = nlohmann::json::object();
  for (EventKind k : kEventKinds) {
    const EventResult& r = v.at(k);
    if (r.correction) {
      corrections[ToString(k)] = {{"detected_time_s", OptionalJson(r.correction->detected_time_s)},
                                  {"who", r.correction->who},
                                  {"why", r.correction->why}};
    }
    if (!r.event) {
      events[ToString(k)] = nullptr;
      reasons[ToString(k)] = r.reason;
      continue;
    }
    const Event& e = *r.event;
    nlohmann::json j = {{"frame", e.frame},       {"time_s", e.time_s}, {"time_lo_s", e.time_lo_s},
                        {"time_hi_s", e.time_hi_s}, {"score", e.score},   {"pts_estimated", e.pts_estimated},
                        {"refined_time_s", OptionalJson(e.refined_time_s)}};
    if (e.refined_time_s) j["refined_method"] = e.refined_method;
    events[ToString(k)] = j;
  }
  nlohmann::json rois = nlohmann::json::object();
  for (RoiKind k : kRoiKinds) {
    rois[ToString(k)] = RoiJson(v.rois[static_cast<int>(k)], v.roi_given[static_cast<int>(k)]);
  }
  nlohmann::json j = {{"path", v.path},
          {"width", v.info.width},
          {"height", v.info.height},
          {"codec", v.info.codec},
          {"fps_nominal", v.info.fps_nominal},
          {"time_source", v.info.time_source},
          {"start_time_s", v.info.start_time_s},
          {"vfr", v.vfr},
          {"frames", v.frames},
          {"container_frames", v.info.container_frames},
          {"median_frame_interval_s", v.median_frame_interval_s},
          {"max_frame_gap_s", v.max_frame_gap_s},
          {"pts_unknown_frames", v.pts_unknown_frames},
          {"decode_errors", v.decode_errors},
          {"time_scale", v.time_scale},
          {"rois", rois},
          {"events", events},
          {"reasons", reasons},
          {"corrections", corrections},
          {"pierce_time_s", OptionalJson(v.pierce_time_s)},
          {"cut_time_s", OptionalJson(v.cut_time_s)},
          {"exit_rise_at_laser_on", OptionalJson(v.exit_rise_at_laser_on)},
          {"warnings", v.warnings}};
  if (v.trial) {  // only for split recordings: single videos keep their schema
    j["trial"] = {{"index", v.trial->index},
                  {"first_frame", v.trial->first_frame},
                  {"frames", v.trial->frames},
                  {"start_s", v.trial->start_s},
                  {"end_s", v.trial->end_s}};
  }
  return j;
}

VideoTiming VideoTimingFromJson(const nlohmann::json& j) {
  VideoTiming v;
  v.path = j.at("path").get<std::string>();
  v.info.path = v.path;
  v.info.width = j.at("width").get<int>();
  v.info.height = j.at("height").get<int>();
  v.info.codec = j.at("codec").get<std::string>();
  v.info.fps_nominal = j.at("fps_nominal").get<double>();
  v.info.time_source = j.at("time_source").get<std::string>();
  v.info.start_time_s = j.value("start_time_s", 0.0);  // documents of earlier versions counted from 0 too
  v.info.container_frames = j.at("container_frames").get<int64_t>();
  v.vfr = j.at("vfr").get<bool>();
  v.frames = j.at("frames").get<int64_t>();
  v.median_frame_interval_s = j.at("median_frame_interval_s").get<double>();
  v.max_frame_gap_s = j.at("max_frame_gap_s").get<double>();
  v.pts_unknown_frames = j.at("pts_unknown_frames").get<int64_t>();
  v.decode_errors = j.at("decode_errors").get<int64_t>();
  v.time_scale = j.at("time_scale").get<double>();
  for (RoiKind k : kRoiKinds) {
    const auto& r = j.at("rois").at(ToString(k));
    if (r.is_null()) continue;
    v.rois[static_cast<int>(k)] = Roi{r.at("x").get<int>(), r.at("y").get<int>(), r.at("w").get<int>(),
                                      r.at("h").get<int>()};
    v.roi_given[static_cast<int>(k)] = r.at("source").get<std::string>() == "given";
  }
  for (EventKind k : kEventKinds) {
    EventResult& r = v.events[static_cast<int>(k)];
    if (j.at("corrections").contains(ToString(k))) {
      const auto& c = j.at("corrections").at(ToString(k));
      r.correction = ManualCorrection{OptionalFromJson(c, "detected_time_s"), c.at("who").get<std::string>(),
                                      c.at("why").get<std::string>()};
    }
    const auto& e = j.at("events").at(ToString(k));
    if (e.is_null()) {
      r.reason = j.at("reasons").at(ToString(k)).get<std::string>();
      continue;
    }
    Event ev;
    ev.frame = e.at("frame").get<int64_t>();
    ev.time_s = e.at("time_s").get<double>();
    ev.time_lo_s = e.at("time_lo_s").get<double>();
    ev.time_hi_s = e.at("time_hi_s").get<double>();
    ev.score = e.at("score").get<double>();
    ev.pts_estimated = e.at("pts_estimated").get<bool>();
    ev.refined_time_s = OptionalFromJson(e, "refined_time_s");
    if (ev.refined_time_s) ev.refined_method = e.at("refined_method").get<std::string>();
    r.event = ev;
  }
  v.pierce_time_s = OptionalFromJson(j, "pierce_time_s");
  v.cut_time_s = OptionalFromJson(j, "cut_time_s");
  v.exit_rise_at_laser_on = OptionalFromJson(j, "exit_rise_at_laser_on");
  v.warnings = j.at("warnings").get<std::vector<std::string>>();
  if (j.contains("trial")) {
    const auto& t = j.at("trial");
    v.trial = TrialSpan{t.at("index").get<int>(), t.at("first_frame").get<int64_t>(), t.at("frames").get<int64_t>(),
                        t.at("start_s").get<double>(), t.at("end_s").get<double>()};
  }
  return v;
}

}  // namespace stemcut::video
