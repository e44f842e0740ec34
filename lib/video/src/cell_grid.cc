// The detector's times, gain and baseline, and the cell grid's helpers.
#include <algorithm>
#include <cmath>
#include <deque>

#include "detector.h"
#include "stemcut/core/number.h"

namespace stemcut::video::detail {

std::vector<double> Slice(const std::vector<double>& v, int64_t from, int64_t to) {
  from = std::clamp<int64_t>(from, 0, static_cast<int64_t>(v.size()));
  to = std::clamp<int64_t>(to, from, static_cast<int64_t>(v.size()));
  std::vector<double> out;
  for (int64_t i = from; i < to; ++i) {
    if (!std::isnan(v[i])) out.push_back(v[i]);
  }
  return out;
}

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
    const bool uneven = std::any_of(stamped.begin(), stamped.end(),
                                    [&](double d) { return std::abs(d - usual) > tolerance; });
    if (uneven && usual > 0.0) out->info.fps_nominal = std::round(1000.0 / usual) / 1000.0;
  }
  out->time_scale = o_.TimeScale(out->info.fps_nominal);
  t_.resize(n_);
  for (int64_t i = 0; i < n_; ++i) t_[i] = f_.pts_s[i] * out->time_scale;
  std::vector<double> intervals;
  for (int64_t i = 1; i < n_; ++i) intervals.push_back(t_[i] - t_[i - 1]);
  interval_ = intervals.empty()
                  ? (out->info.fps_nominal > 0 ? out->time_scale / out->info.fps_nominal : 1.0)
                  : Median(intervals);
  if (!(interval_ > 0.0)) interval_ = 1e-3;
  out->median_frame_interval_s = interval_;
  const double rounding =
      std::max(0.05 * interval_, 1.5 * f_.info.timestamp_tick_s * out->time_scale);
  for (int64_t i = 1; i < n_; ++i) {
    const double d = t_[i] - t_[i - 1];
    out->max_frame_gap_s = std::max(out->max_frame_gap_s, d);
    if (f_.pts_known[i] && f_.pts_known[i - 1] && std::abs(d - interval_) > rounding)
      out->vfr = true;
  }
  for (uint8_t k : f_.pts_known) out->pts_unknown_frames += k ? 0 : 1;
  k_ =
      std::clamp<int64_t>(std::llround(o_.baseline_s / interval_), 5, std::max<int64_t>(5, n_ / 4));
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

double Detector::LowestRise(int cell, int64_t from, int64_t to) const {
  double lowest = kInfinity;
  for (int64_t t = std::max<int64_t>(0, from); t < std::min(n_, to); ++t)
    lowest = std::min(lowest, Rise(t, cell));
  return lowest;
}

double Detector::HighestRise(int cell, int64_t from, int64_t to) const {
  double highest = -kInfinity;
  for (int64_t t = std::max<int64_t>(0, from); t < std::min(n_, to); ++t)
    highest = std::max(highest, Rise(t, cell));
  return highest;
}

void Detector::RiseSeries(int cell, std::vector<double>* series) const {
  series->resize(static_cast<size_t>(n_));
  for (int64_t t = 0; t < n_; ++t) (*series)[static_cast<size_t>(t)] = Rise(t, cell);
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

}  // namespace stemcut::video::detail
