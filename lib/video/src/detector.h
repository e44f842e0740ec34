// The event detector's working state and the cell-grid helpers it is built
// on (internal to the video library). The detector is split by what each
// part finds, one file each:
//   cell_grid.cc  times, gain and baseline, the grid's per-cell helpers
//   regions.cc    the spot and fruit regions, then the exit region
//   events.cc     laser_on and laser_off (the glow), pierce, detach with the
//                 ballistic release fit, and Run, which calls them in order
// timing.cc holds the public entry points, timing_json.cc the options and the
// JSON of a timing.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "stemcut/stats/order.h"
#include "stemcut/video/features.h"
#include "stemcut/video/timing.h"

namespace stemcut::video::detail {

using stats::MadSigma;
using stats::Median;

// The finite values of v[from, to), bounds clamped.
std::vector<double> Slice(const std::vector<double>& v, int64_t from, int64_t to);

// The frames whose median is the level a step at frame t rises from: up to
// step_base_frames frames before t (the frame just before left out, it may
// show part of the step), none before `from` (events.cc).
std::vector<double> FramesBefore(const std::vector<double>& s, int64_t from, int64_t t,
                                 const TimingOptions& o);
// The first frame from `from` on where `s` steps up by at least min_step (and
// threshold_sigmas sigmas of the level before it) within three frames and
// holds in the next, walked back over frames that show part of it (not past
// `floor`); -1 when none (events.cc).
int64_t FindSuddenStep(const std::vector<double>& s, int64_t from, int64_t to, double min_step,
                       double sd, int64_t floor, const TimingOptions& o);

struct CellRect {
  int c0 = 0, r0 = 0, c1 = 0, r1 = 0;  // half-open [c0, c1) × [r0, r1)
  bool empty() const { return c1 <= c0 || r1 <= r0; }
};

CellRect ToCells(const Roi& roi, const VideoFeatures& f);
Roi ToPixels(const CellRect& r, const VideoFeatures& f, int pad_cells);
// The 8-connected component of `member` cells that contains `seed`.
CellRect GrowComponent(const VideoFeatures& f, const std::vector<uint8_t>& member, int seed,
                       int* count);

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
  // A cell's lowest and highest Rise over frames [from, to): +infinity and
  // -infinity when that is empty.
  double LowestRise(int cell, int64_t from, int64_t to) const;
  double HighestRise(int cell, int64_t from, int64_t to) const;
  // A cell's Rise in every frame, into `series` (resized to the frames).
  void RiseSeries(int cell, std::vector<double>* series) const;
  // The spot and fruit regions, given or found, and each cell's onset and
  // peak; then, once the glow and the fall are timed, the exit region, and
  // all three into out->rois.
  void FindSpotAndFruit();
  void FindExit(VideoTiming* out);
  void DetectGlow(VideoTiming* out);
  void DetectPierce(VideoTiming* out);
  int64_t EarlierSuddenStep(const std::vector<double>& s, int64_t from, int64_t crossing,
                            double base, double sd) const;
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
  // The detach frame, found before the exit: an automatic exit must have
  // risen before the fall, and the pierce is looked for before it (light
  // that comes as the fruit falls is the fall's); -1 without a detach.
  int64_t fall_frame_ = -1;
  // The laser_on frame shows less than off_fraction of the glow's plateau:
  // exposed while the laser came on.
  bool on_frame_partial_ = false;
};

}  // namespace stemcut::video::detail
