// The event detector on a cell grid written by hand, where the truth is the
// grid itself: which frame first shows each change.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <functional>

#include "stemcut/video/features.h"
#include "stemcut/video/timing.h"

namespace stemcut::video {
namespace {

constexpr int kCols = 8, kRows = 6, kCellPx = 2;
constexpr double kFps = 50.0;

// A grid of `frames` frames at 50 fps, every cell at luma `level(frame,
// cell)` (plus a ±1 dither so the noise is measurable), neutral colour or
// red where red(frame, cell).
VideoFeatures Grid(int64_t frames, const std::function<int(int64_t, int)>& level,
                   const std::function<bool(int64_t, int)>& red = nullptr) {
  VideoFeatures f;
  f.info.width = kCols * kCellPx;
  f.info.height = kRows * kCellPx;
  f.info.fps_nominal = kFps;
  f.info.codec = "rawvideo";
  f.cell_px = kCellPx;
  f.cols = kCols;
  f.rows = kRows;
  f.frames = frames;
  for (int64_t t = 0; t < frames; ++t) {
    f.pts_s.push_back(static_cast<double>(t) / kFps);
    f.pts_known.push_back(1);
    for (int c = 0; c < kCols * kRows; ++c) {
      f.luma.push_back(static_cast<uint8_t>(level(t, c) + ((t + c) % 2 == 0 ? 1 : -1)));
      const bool is_red = red && red(t, c);
      f.cb.push_back(is_red ? 100 : 128);
      f.cr.push_back(is_red ? 200 : 128);
    }
  }
  return f;
}

constexpr int Cell(int x, int y) {
  return y * kCols + x;
}
Roi CellRoi(int x, int y) {
  return Roi{x * kCellPx, y * kCellPx, kCellPx, kCellPx};
}

// The grid timed with the spot at cell (1, 1), the exit at (4, 1), the fruit
// (no fall) at (6, 2).
VideoTiming Time(const VideoFeatures& f) {
  TimingOptions o;
  o.spot = CellRoi(1, 1);
  o.exit = CellRoi(4, 1);
  o.fruit = CellRoi(6, 2);
  return DetectEvents(f, o);
}

// The laser_on and pierce frames found (-1: none).
struct Found {
  int64_t on = -1, pierce = -1;
};
Found OnAndPierce(const VideoFeatures& f) {
  const VideoTiming t = Time(f);
  const auto& on = t.events[static_cast<int>(EventKind::kLaserOn)].event;
  const auto& pierce = t.events[static_cast<int>(EventKind::kPierce)].event;
  return Found{on ? on->frame : -1, pierce ? pierce->frame : -1};
}

// A grid where the spot is at `spot_level` and the exit at exit_level(t) in
// frames [on, off), both at 20 before and after, as is every other cell.
VideoFeatures LitGrid(int64_t frames, int64_t on, int64_t off, int spot_level,
                      const std::function<int(int64_t)>& exit_level) {
  return Grid(frames, [&](int64_t t, int c) {
    const bool lit = t >= on && t < off;
    if (c == Cell(1, 1)) return lit ? spot_level : 20;
    if (c == Cell(4, 1)) return lit ? exit_level(t) : 20;
    return 20;
  });
}

// The glow's spill into the exit region grows after the laser_on frame and
// holds, well above the baseline, until the pierce adds a step on top of it.
// The pierce is the frame that first shows that step, not the first frame of
// the plateau: the step is measured from the level the region held before it.
TEST(DetectorGrid, APierceOnTopOfTheGlowsSpillIsTheFrameOfTheStep) {
  constexpr int64_t kOn = 19, kPierce = 36, kOff = 50;
  const VideoFeatures f = Grid(60, [&](int64_t t, int c) {
    const bool lit = t >= kOn && t < kOff;
    if (c == Cell(1, 1)) return lit ? 220 : 20;
    if (c == Cell(4, 1)) {
      if (!lit) return 20;
      if (t == kOn) return 20 + 33;  // exposed while the spill came up
      if (t < kPierce) return 20 + 52 + static_cast<int>(t % 3);
      if (t == kPierce) return 20 + 110;  // the light through the stem, part of a frame
      return 20 + 130;
    }
    return 20;
  });
  const VideoTiming t = Time(f);
  const auto& on = t.events[static_cast<int>(EventKind::kLaserOn)].event;
  const auto& pierce = t.events[static_cast<int>(EventKind::kPierce)].event;
  ASSERT_TRUE(on && pierce);
  EXPECT_EQ(on->frame, kOn);
  EXPECT_EQ(pierce->frame, kPierce);
  ASSERT_TRUE(t.pierce_time_s);
  EXPECT_NEAR(*t.pierce_time_s, (kPierce - kOn) / kFps, 1e-9);
}

// A step out of a flat baseline is still walked back over the one frame that
// was exposed while the light came on (it shows more than 40% of the step).
TEST(DetectorGrid, AFrameExposedWhileTheLightCameOnIsTheEventsFrame) {
  constexpr int64_t kOn = 15, kPierce = 30;
  const VideoFeatures f = Grid(50, [&](int64_t t, int c) {
    if (c == Cell(1, 1)) return t >= kOn ? 220 : 20;
    if (c == Cell(4, 1)) {
      if (t < kPierce) return 20;
      return t == kPierce ? 20 + 60 : 20 + 110;
    }
    return 20;
  });
  const VideoTiming t = Time(f);
  const auto& pierce = t.events[static_cast<int>(EventKind::kPierce)].event;
  ASSERT_TRUE(pierce);
  EXPECT_EQ(pierce->frame, kPierce);
}

// The glow saturates the spot from its first frame, so only the exit region
// shows that the laser_on frame was exposed while the laser came on: half of
// the spill there, all of it in the next frame. The spill's level is that of
// the next frame, and the rest of the spill is not a pierce.
TEST(DetectorGrid, AHalfExposedSpillUnderASaturatedGlowIsNotAPierce) {
  constexpr int64_t kOn = 12, kPierce = 19, kOff = 34;
  const Found found = OnAndPierce(LitGrid(45, kOn, kOff, 250, [&](int64_t t) {
    if (t == kOn) return 20 + 30;
    return t < kPierce ? 20 + 70 : 20 + 125;
  }));
  EXPECT_EQ(found.on, kOn);
  EXPECT_EQ(found.pierce, kPierce);
}

// A faint exit (20 levels over the glow's spill, under exit_min_rise) that
// comes within one frame is a pierce; the same 20 levels reached by a slow
// climb, or a spill that flickers by 10 levels from frame to frame, are not.
TEST(DetectorGrid, AFaintButSuddenExitIsAPierceAndASlowClimbOrAFlickerIsNot) {
  constexpr int64_t kOn = 15, kPierce = 32, kOff = 55;
  const auto pierce_of = [&](const std::function<int(int64_t)>& exit_level) {
    return OnAndPierce(LitGrid(64, kOn, kOff, 220, exit_level)).pierce;
  };
  EXPECT_EQ(pierce_of([&](int64_t t) { return t < kPierce ? 40 : 60; }), kPierce);
  // Such a pierce comes with a warning that says so; a full one does not.
  const auto warned = [&](int exit_step) {
    const auto w = Time(LitGrid(64, kOn, kOff, 220, [&](int64_t t) {
                     return t < kPierce ? 40 : 40 + exit_step;
                   })).warnings;
    return std::any_of(w.begin(), w.end(),
                       [](const std::string& s) { return s.find("faint pierce") == 0; });
  };
  EXPECT_TRUE(warned(20));
  EXPECT_FALSE(warned(60));
  // Partly exposed: the frame that first shows the light is still the event.
  EXPECT_EQ(pierce_of([&](int64_t t) { return t < kPierce ? 40 : (t == kPierce ? 50 : 60); }),
            kPierce);
  // 20 levels over 10 frames, then held.
  EXPECT_EQ(pierce_of([&](int64_t t) {
              return 40 + static_cast<int>(std::clamp<int64_t>(2 * (t - kPierce), 0, 20));
            }),
            -1);
  EXPECT_EQ(pierce_of([&](int64_t t) { return 40 + static_cast<int>((t * 7) % 3) * 5; }), -1);
}

// Automatic regions, an exit inside the glow's halo: the glow's core at cell
// (3, 1), its halo lighting the cells on both sides of it with the glow (so
// their onset cannot tell the exit from the glow), and light through the
// stem stepping up in the cell on one side only. That cell is the exit; the
// same step on both sides (the glow blooming) is not a pierce.
TEST(DetectorGrid, AnExitInTheGlowsHaloIsFoundByItsOneSidedStep) {
  constexpr int64_t kOn = 15, kPierce = 30, kOff = 45;
  const auto time = [&](bool both_sides) {
    return DetectEvents(Grid(56,
                             [&](int64_t t, int c) {
                               const bool lit = t >= kOn && t < kOff;
                               if (!lit) return 20;
                               if (c == Cell(3, 1)) return 220;
                               const bool step = t >= kPierce;
                               if (c == Cell(4, 1)) return 20 + 35 + (step ? 60 : 0);
                               if (c == Cell(2, 1)) return 20 + 35 + (step && both_sides ? 60 : 0);
                               return 20;
                             }),
                        TimingOptions{});
  };
  const VideoTiming one_side = time(false);
  const auto& pierce = one_side.events[static_cast<int>(EventKind::kPierce)].event;
  ASSERT_TRUE(pierce) << one_side.events[static_cast<int>(EventKind::kPierce)].reason;
  EXPECT_EQ(pierce->frame, kPierce);
  const auto& exit = one_side.rois[static_cast<int>(RoiKind::kExit)];
  ASSERT_TRUE(exit);
  EXPECT_EQ(exit->ToString(), CellRoi(4, 1).ToString());
  const VideoTiming bloom = time(true);
  EXPECT_FALSE(bloom.events[static_cast<int>(EventKind::kPierce)].event);
}

// Automatic regions: the exit lies next to the glow (found level with it),
// and the fruit below, off to the side, falls after the pierce and uncovers a
// brighter background. The uncovered cells rise later than the glow, as exit
// light does, but lie on the fruit: the exit is still the cell beside the
// glow, and the pierce its step.
TEST(DetectorGrid, AFruitThatFallsIsNotTakenForTheExit) {
  constexpr int64_t kOn = 15, kPierce = 30, kFall = 36, kOff = 45;
  const auto on_fruit = [](int c) {
    const int x = c % kCols, y = c / kCols;
    return x >= 4 && x <= 5 && y >= 3 && y <= 4;
  };
  const VideoFeatures f = Grid(
      56,
      [&](int64_t t, int c) {
        if (on_fruit(c)) return t >= kFall ? 80 : 20;
        if (t < kOn || t >= kOff) return 20;
        if (c == Cell(1, 1)) return 220;
        if (c == Cell(3, 1)) return t >= kPierce ? 120 : 20;
        return 20;
      },
      [&](int64_t t, int c) { return on_fruit(c) && t < kFall; });
  const VideoTiming timing = DetectEvents(f, TimingOptions{});
  const auto& exit = timing.rois[static_cast<int>(RoiKind::kExit)];
  ASSERT_TRUE(exit);
  // The cell (3, 1) and one cell around it.
  EXPECT_EQ(exit->ToString(), (Roi{2 * kCellPx, 0, 3 * kCellPx, 3 * kCellPx}).ToString());
  const auto& pierce = timing.events[static_cast<int>(EventKind::kPierce)].event;
  ASSERT_TRUE(pierce);
  EXPECT_EQ(pierce->frame, kPierce);
}

}  // namespace
}  // namespace stemcut::video
