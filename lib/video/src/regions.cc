// Detector::FindSpotAndFruit and Detector::FindExit: the regions, given or
// found.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "detector.h"
#include "stemcut/core/number.h"

namespace stemcut::video::detail {

void Detector::FindSpotAndFruit() {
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
      if (onset_[c] >= 0 && peak_[c] >= on_threshold && (first < 0 || onset_[c] < first))
        first = onset_[c];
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
}

void Detector::FindExit(VideoTiming* out) {
  const int cells = static_cast<int>(f_.cells());
  const int64_t same = Frames(o_.onset_merge_s, 2);  // onsets this close count as one event
  if (o_.exit) {
    exit_ = ToCells(*o_.exit, f_);
  } else if (spot_) {
    // The fruit (found from the baseline frames alone) and a cell around it are
    // never the exit: a fruit that sways or falls uncovers a brighter
    // background after laser_on, later than the glow, like exit light.
    std::vector<uint8_t> fruit_zone(cells, 0);
    if (fruit_) {
      for (int y = std::max(0, fruit_->r0 - 1); y < std::min(f_.rows, fruit_->r1 + 1); ++y) {
        for (int x = std::max(0, fruit_->c0 - 1); x < std::min(f_.cols, fruit_->c1 + 1); ++x)
          fruit_zone[y * f_.cols + x] = 1;
      }
    }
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
    // Each cell's level through the glow's spill: its lowest rise over the
    // glow_spill_s after the spot's onset frame (that frame left out, it may
    // be exposed while the laser came on). A cell of the glow's halo that
    // hovers at the threshold crosses it at a frame set by noise, later than
    // the glow; it has not risen beyond its spill, and is not exit light.
    const int64_t spill_frames = Frames(o_.glow_spill_s, 2);
    const auto spill = [&](int c) {
      return spot_onset >= 0 && spot_onset + 1 < n_
                 ? std::max(0.0, LowestRise(c, spot_onset + 1, spot_onset + 1 + spill_frames))
                 : 0.0;
    };
    // Light through the stem comes before the stem is cut through: a cell
    // the fall lights (the cut stem and the fruit moving off a brighter
    // background) is no exit unless it had risen by exit_min_step over its
    // spill before the fall (an exit too faint for a lasting rise still
    // shows there; its cell may pass the threshold only as the fall uncovers
    // it). The fall starts fall_lead_s before the detach frame, where the
    // fruit's edge has moved beyond its shake; a rise in the frame before
    // the detach frame cannot be told from the fall's start either.
    const double faint = std::min(o_.exit_min_step, exit_threshold);
    const int64_t risen_by = fall_frame_ >= 0 ? fall_frame_ - Frames(o_.fall_lead_s, 1) : n_;
    const auto before_fall = [&](int c) {
      return fall_frame_ >= 0 && spot_onset >= 0 ? HighestRise(c, spot_onset + 1, risen_by)
                                                 : kInfinity;
    };
    // A cell of the halo hovers at the threshold and crosses it by noise; a
    // faint exit that shares its cell with darker pixels may rise less than
    // exit_threshold, over the baseline or over its spill, but it steps: by
    // exit_min_step within three frames (FindSuddenStep), after the spill
    // and before the fall, as the hole through the stem opens. The frame of
    // that step, or -1.
    std::vector<double> rise_of_cell;
    const auto step_after_spill = [&](int c) -> int64_t {
      if (spot_onset < 0) return -1;
      RiseSeries(c, &rise_of_cell);
      const int64_t from = spot_onset + spill_frames;
      return FindSuddenStep(rise_of_cell, from, risen_by, faint, sigma_, from, o_);
    };
    // Candidates: cells that rise later than the glow, high enough over the
    // baseline and over their level through the spill (or, when `faint_ok`,
    // suddenly: then the step's frame is the cell's onset), before the fall,
    // in the rows beside the spot, outside `excluded`, in rows row0..row1.
    std::vector<uint8_t> member(cells, 0);
    std::vector<int64_t> candidate_onset(cells, -1);
    int seed = -1;
    const auto search = [&](const std::vector<uint8_t>& excluded, int row0, int row1,
                            bool faint_ok) {
      std::fill(member.begin(), member.end(), 0);
      seed = -1;
      for (int y = std::max(0, row0); y < std::min(f_.rows, row1); ++y) {
        for (int x = 0; x < f_.cols; ++x) {
          const int c = y * f_.cols + x;
          if (excluded[c] || fruit_zone[c] || peak_[c] < faint) continue;
          const bool lasting = onset_[c] >= 0 && peak_[c] >= exit_threshold;
          if (!lasting && !faint_ok) continue;
          if (lasting && spot_onset >= 0 && onset_[c] <= spot_onset + same) {
            continue;  // lit with the glow
          }
          const double spill_c = spill(c);
          if (before_fall(c) - spill_c < faint) continue;  // lit by the fall
          int64_t on = onset_[c];
          if (!lasting || peak_[c] - spill_c < exit_threshold) {
            // the halo at the threshold, or a faint exit
            if (!faint_ok || (on = step_after_spill(c)) < 0) continue;
          }
          member[c] = 1;
          candidate_onset[c] = on;
          if (seed < 0 || on < candidate_onset[seed] ||
              (on == candidate_onset[seed] && peak_[c] > peak_[seed])) {
            seed = c;
          }
        }
      }
    };
    // First beyond the spot's box and its rim (the columns it spans): its
    // rim brightens as the glow blooms and smoke rises through it.
    std::vector<uint8_t> strip(cells, 0);
    for (int y = 0; y < f_.rows; ++y) {
      for (int x = std::max(0, s.c0 - 1); x < std::min(f_.cols, s.c1 + 1); ++x)
        strip[y * f_.cols + x] = 1;
    }
    search(strip, s.r0 - h, s.r1 + h, false);
    if (seed < 0) {
      // An exit a few pixels from the glow (a thin stem, a close camera)
      // lies inside the spot's box: then only the glow's own cells, grown by
      // one, are left out, and the candidates must lie level with the glow's
      // cells, on the beam line, not above them where smoke rises.
      std::vector<uint8_t> near_glow(cells, 0);
      int core_r0 = f_.rows, core_r1 = 0, core_c0 = f_.cols, core_c1 = 0;
      for (int y = s.r0; y < s.r1; ++y) {
        for (int x = s.c0; x < s.c1; ++x) {
          const int c = y * f_.cols + x;
          if (onset_[c] < 0 || spot_onset < 0 || onset_[c] > spot_onset + same) continue;
          core_r0 = std::min(core_r0, y);
          core_r1 = std::max(core_r1, y + 1);
          core_c0 = std::min(core_c0, x);
          core_c1 = std::max(core_c1, x + 1);
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              if (y + dy >= 0 && y + dy < f_.rows && x + dx >= 0 && x + dx < f_.cols) {
                near_glow[(y + dy) * f_.cols + x + dx] = 1;
              }
            }
          }
        }
      }
      if (core_r0 < core_r1) search(near_glow, core_r0, core_r1, false);
      if (seed < 0 && core_r0 < core_r1) {
        // An exit inside the glow's own halo lights with the glow, so its
        // onset cannot tell it apart. Light through the stem still comes
        // later, suddenly, and on one side of the glow only: a cell level with
        // the glow's core, within the spot's box or a box's width beside it,
        // whose level steps up by exit_min_rise within three frames after the
        // glow's spill has settled, while the cell mirrored across the core's
        // centre does not rise by exit_mirror_fraction as much (a glow that grows or blooms
        // brightens both sides). The step may also be a sudden one of
        // exit_min_step that climbs on to exit_min_rise within glow_spill_s
        // (an exit of a few pixels grows over several frames in a cell it
        // shares with the halo). The earliest such step wins; its cells alone
        // are the region (grown, it would take in the glow).
        const int64_t from = spot_onset + Frames(o_.glow_spill_s, 2);
        const int w = std::max(2, s.c1 - s.c0);
        std::vector<double> sc, sm;
        int64_t best_t = -1;
        std::fill(member.begin(), member.end(), 0);
        for (int y = core_r0; y < core_r1; ++y) {
          for (int x = std::max(0, s.c0 - w); x < std::min(f_.cols, s.c1 + w); ++x) {
            const int c = y * f_.cols + x, xm = core_c0 + core_c1 - 1 - x;
            if (xm == x || fruit_zone[c] || peak_[c] < exit_threshold) continue;
            RiseSeries(c, &sc);
            int64_t at = FindSuddenStep(sc, from, n_, exit_threshold, sigma_, from, o_);
            bool climbs = false;
            if (at < 0 && o_.exit_min_step < exit_threshold) {
              at = FindSuddenStep(sc, from, n_, o_.exit_min_step, sigma_, from, o_);
              climbs = at >= 0;
            }
            if (at < 0 || (fall_frame_ >= 0 && at >= fall_frame_)) continue;
            // The step of a series at `at`: to the next frame, or for a step
            // that climbs, to its highest level within glow_spill_s.
            const auto step_of = [&](const std::vector<double>& series) {
              double top = series[std::min(n_ - 1, at + 1)];
              if (climbs) {
                for (int64_t t = at; t < std::min(n_, at + spill_frames); ++t)
                  top = std::max(top, series[t]);
              }
              return top - Median(FramesBefore(series, from, at, o_));
            };
            const double step = step_of(sc);
            if (climbs && step < exit_threshold) continue;
            // Whether the cell at column `col` of this row steps as much.
            const auto steps_too = [&](int col) {
              RiseSeries(y * f_.cols + col, &sm);
              return step_of(sm) >= o_.exit_mirror_fraction * step;
            };
            if (xm >= 0 && xm < f_.cols && steps_too(xm)) continue;
            // A step that climbs must also be the cell's own: the cell next
            // to it towards the core rises by less than exit_mirror_fraction
            // as much (light through the stem lands beyond the stem, which
            // stays dark; a glow that blooms on one side, or smoke in it,
            // brightens the cells nearer the core more).
            const int xi = x + (2 * x < core_c0 + core_c1 - 1 ? 1 : -1);
            if (climbs && xi != xm && xi >= 0 && xi < f_.cols && steps_too(xi)) continue;
            member[c] = 1;
            if (best_t < 0 || at < best_t || (at == best_t && peak_[c] > peak_[seed])) {
              best_t = at;
              seed = c;
            }
          }
        }
        if (seed >= 0) {
          int count = 0;
          exit_ = GrowComponent(f_, member, seed, &count);
        }
      }
      if (seed < 0) {
        // Only when no exit is found that rises exit_threshold over its
        // spill, a faint one that steps suddenly (step_after_spill), first
        // beyond the spot's box, then level with the glow: the outskirts of
        // an exit whose core lies in the box's rim may be faint too.
        search(strip, s.r0 - h, s.r1 + h, true);
        if (seed < 0 && core_r0 < core_r1) search(near_glow, core_r0, core_r1, true);
      }
    }
    if (seed >= 0 && !exit_) {
      // The exit's cells, grown by one cell on each side (exit light that
      // spreads or shakes), except on a side where the added row or column
      // holds the glow's halo and no exit light: a cell lit by exit_min_step
      // or more through the spill that never rises exit_threshold beyond it,
      // and none that does. The pierce is read from the region's brightest
      // cell, and the halo's level would hide the exit's step. (A halo cell
      // the exit light reaches rises beyond its spill, and belongs in the
      // region.)
      int count = 0;
      const CellRect e = GrowComponent(f_, member, seed, &count);
      const auto halo_in = [&](int x0, int y0, int x1, int y1) {
        bool halo = false;
        for (int y = std::max(0, y0); y < std::min(f_.rows, y1); ++y) {
          for (int x = std::max(0, x0); x < std::min(f_.cols, x1); ++x) {
            const int c = y * f_.cols + x;
            const double spill_c = spill(c);
            if (peak_[c] - spill_c >= exit_threshold) return false;  // exit light
            halo = halo || spill_c >= faint;
          }
        }
        return halo;
      };
      CellRect grown = e;
      if (!halo_in(e.c0 - 1, e.r0, e.c0, e.r1)) grown.c0 = std::max(0, e.c0 - 1);
      if (!halo_in(e.c1, e.r0, e.c1 + 1, e.r1)) grown.c1 = std::min(f_.cols, e.c1 + 1);
      if (!halo_in(grown.c0, e.r0 - 1, grown.c1, e.r0)) grown.r0 = std::max(0, e.r0 - 1);
      if (!halo_in(grown.c0, e.r1, grown.c1, e.r1 + 1)) grown.r1 = std::min(f_.rows, e.r1 + 1);
      exit_ = grown;
    }
  }
  const std::optional<CellRect>* found[3] = {&spot_, &exit_, &fruit_};
  for (RoiKind kind : kRoiKinds) {
    const int k = static_cast<int>(kind);
    const std::optional<Roi>& given = o_.region(kind);
    out->roi_given[k] = given.has_value();
    if (given)
      out->rois[k] = *given;
    else if (*found[k])
      out->rois[k] = ToPixels(**found[k], f_, 0);
  }
}

}  // namespace stemcut::video::detail
