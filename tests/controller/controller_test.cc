// The controller state machine: the laser-safety invariants checked on every
// tick of a million random input steps, and each fault ending in its alarm
// with the laser off.
#include <gtest/gtest.h>

#include <random>

#include "stemcut/controller/controller.h"

namespace stemcut::controller {
namespace {

params::ParamSet Params() {
  params::ParamSet p = params::Defaults();
  p.laser_on_time_limit_s = 3.0f;
  p.lateral_speed_mm_s = 96.0f;
  p.lateral_stroke_mm = 4.0f;
  return p;
}

// A little plant: the lens stage's position (the switch at ≤ 0) and time.
struct Bench {
  explicit Bench(const Options& options = {}) : c(Params(), options) {}
  Controller c;
  Inputs in;
  double lens_mm = 2.0;
  Outputs Step(Command cmd = Command::kNone) {
    in.now_ms += 1;
    in.command = cmd;
    in.lens_switch = lens_mm <= 0.0;
    const Outputs out = c.Tick(in);
    lens_mm += static_cast<double>(out.lens_speed_mm_s) * 0.001;
    if (lens_mm < -0.5) lens_mm = -0.5;  // the hard stop behind the switch
    return out;
  }
};

void CheckInvariants(const Controller& c, const Inputs& in, const Outputs& out, uint64_t step) {
  if (!out.laser_on) return;
  ASSERT_EQ(c.status().state, State::kCut) << "S1 at step " << step;
  ASSERT_TRUE(c.trapper_settled_closed()) << "S2 at step " << step;
  ASSERT_TRUE(in.interlock_ok) << "S3 at step " << step;
  ASSERT_LT(c.laser_on_ms(in.now_ms), static_cast<uint32_t>(c.params().laser_on_time_limit_s * 1000)) << "S4 " << step;
  ASSERT_EQ(c.status().alarm, Alarm::kNone) << "S5 at step " << step;
  ASSERT_FALSE(in.beam_broken[0] || in.beam_broken[1] || in.beam_broken[2]) << "S6 at step " << step;
  ASSERT_NE(in.command, Command::kReset) << "reset at step " << step;
  ASSERT_NE(in.command, Command::kStop) << "stop at step " << step;
}

// A million random steps of one controller configuration.
void RandomWalk(const Options& options, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Bench b(options);
  const Target targets[3] = {{100, 200, 50, 80}, {150, 220, 40, 75}, {60, 180, 55, 90}};
  ASSERT_TRUE(b.c.SetTargets(targets, 3));
  uint64_t laser_ticks = 0, cuts = 0, alarms = 0, boots = 0;
  int interlock_off = 0, beam_stuck = 0;
  bool switch_dead = false;
  State previous = b.c.status().state;
  for (uint64_t step = 0; step < 1'000'000; ++step) {
    // Random but plausible inputs, with faults: interlock drops, stuck or
    // glitching beams, a dead switch, commands at any time.
    if (interlock_off > 0) --interlock_off;
    else if (u(rng) < 2e-5) interlock_off = 1 + static_cast<int>(u(rng) * 200);
    b.in.interlock_ok = interlock_off == 0;
    if (beam_stuck > 0) --beam_stuck;
    else if (u(rng) < 1e-5) beam_stuck = static_cast<int>(u(rng) * 500);
    const bool cutting = b.c.status().state == State::kCut;
    for (bool& beam : b.in.beam_broken) beam = beam_stuck > 0 || u(rng) < (cutting ? 5e-4 : 2e-5);
    b.in.gantry_in_position = u(rng) < 0.02;
    if (u(rng) < 2e-6) switch_dead = !switch_dead;
    Command cmd = Command::kNone;
    const double r = u(rng);
    if (r < 0.002) cmd = Command::kHome;
    else if (r < 0.004) cmd = Command::kStart;
    else if (r < 0.0041) cmd = Command::kReset;
    else if (r < 0.00412) cmd = Command::kStop;
    if (switch_dead) b.lens_mm = std::max(b.lens_mm, 0.1);  // the switch never closes
    if (u(rng) < 1e-6) {  // power cycle: a new controller, as at boot
      b.c = Controller(Params(), options);
      ASSERT_TRUE(b.c.SetTargets(targets, 3));
      ++boots;
    }
    const bool was_booted = b.c.status().state == State::kAlarm && b.c.status().alarm == Alarm::kNotHomed;
    const Outputs out = b.Step(cmd);
    CheckInvariants(b.c, b.in, out, step);
    if (was_booted && cmd != Command::kHome) {
      ASSERT_FALSE(out.laser_on) << "S7 at step " << step;
    }
    laser_ticks += out.laser_on;
    const State now = b.c.status().state;
    if (previous == State::kCut && now == State::kOpen) ++cuts;
    if (previous != State::kAlarm && now == State::kAlarm) ++alarms;
    if (now == State::kAlarm) {
      ASSERT_FALSE(out.laser_on);
    }
    previous = now;
  }
  // The walk must actually have cut, alarmed and rebooted, or it proved nothing.
  EXPECT_GT(cuts, 20u);
  EXPECT_GT(laser_ticks, 10'000u);
  EXPECT_GT(alarms, 50u);
  ::testing::Test::RecordProperty("cuts", static_cast<int>(cuts));
  ::testing::Test::RecordProperty("alarms", static_cast<int>(alarms));
  ::testing::Test::RecordProperty("laser_ticks", static_cast<int>(laser_ticks));
  ::testing::Test::RecordProperty("boots", static_cast<int>(boots));
}

TEST(ControllerProperty, SafetyInvariantsHoldOnEveryTickOfAMillionRandomSteps) { RandomWalk(Options{}, 20261212); }

TEST(ControllerProperty, SafetyInvariantsHoldOnEveryTickOfAMillionRandomStepsWithOverlaps) {
  Options overlapped;
  overlapped.rehome_lens_while_moving = true;
  overlapped.descend_while_traversing = true;
  RandomWalk(overlapped, 20261213);
}

// Drives a bench to the cut of its first target; false if it never gets there.
bool RunToCut(Bench& b) {
  b.in.interlock_ok = true;
  b.Step(Command::kHome);
  for (int i = 0; i < 3000 && b.c.status().state != State::kIdle; ++i) b.Step();
  b.Step(Command::kStart);
  for (int i = 0; i < 5000 && b.c.status().state != State::kCut; ++i) {
    b.in.gantry_in_position = true;
    b.Step();
  }
  return b.c.status().state == State::kCut;
}

TEST(Controller, BootsInAlarmNotHomedWithTheLaserOff) {
  Bench b;
  b.in.interlock_ok = true;
  const Outputs out = b.Step(Command::kStart);
  EXPECT_FALSE(out.laser_on);
  EXPECT_EQ(b.c.status().state, State::kAlarm);
  EXPECT_EQ(b.c.status().alarm, Alarm::kNotHomed);
}

TEST(Controller, AFullCycleCutsUntilABeamBreaksThenRehomesAndMovesOn) {
  Bench b;
  const Target targets[2] = {{100, 200, 50, 80}, {150, 220, 40, 75}};
  ASSERT_TRUE(b.c.SetTargets(targets, 2));
  ASSERT_TRUE(RunToCut(b));
  EXPECT_TRUE(b.Step().laser_on);
  for (int i = 0; i < 500; ++i) ASSERT_TRUE(b.Step().laser_on);
  b.in.beam_broken[1] = true;
  EXPECT_FALSE(b.Step().laser_on);  // off in the same tick
  EXPECT_EQ(b.c.status().state, State::kOpen);
  EXPECT_EQ(b.c.status().harvested, 1u);
  EXPECT_NEAR(b.c.status().last_on_time_ms, 502, 2);
  b.in.beam_broken[1] = false;
  for (int i = 0; i < 2000 && b.c.status().target == 0; ++i) b.Step();
  EXPECT_EQ(b.c.status().target, 1u);
  EXPECT_EQ(b.c.status().state, State::kMoveBelow);
}

// Runs a bench through the first fruit's cut to the first tick of the move
// to the second, and returns that tick's outputs.
Outputs FirstMoveToSecondTarget(Bench& b) {
  EXPECT_TRUE(RunToCut(b));
  b.in.beam_broken[0] = true;
  b.Step();
  b.in.beam_broken[0] = false;
  Outputs out;
  for (int i = 0; i < 3000 && b.c.status().target == 0; ++i) out = b.Step();
  EXPECT_EQ(b.c.status().state, State::kMoveBelow);
  return out;
}

TEST(Controller, TheMoveToTheNextFruitDescendsFirstThenTraverses) {
  Bench b;
  const Target targets[2] = {{100, 200, 50, 80}, {150, 220, 40, 75}};
  ASSERT_TRUE(b.c.SetTargets(targets, 2));
  Outputs out = FirstMoveToSecondTarget(b);
  // Descend where the last fruit was (retracted), to 30 mm below the next one.
  ASSERT_TRUE(out.gantry_move);
  EXPECT_FLOAT_EQ(out.gantry_target[0], 100.0f);
  EXPECT_FLOAT_EQ(out.gantry_target[1], 200.0f - config::kRetractMm);
  EXPECT_FLOAT_EQ(out.gantry_target[2], 40.0f - 30.0f);
  b.in.gantry_in_position = false;
  for (int i = 0; i < 50; ++i) {  // the descent holds until the gantry reports it done
    out = b.Step();
    ASSERT_FLOAT_EQ(out.gantry_target[0], 100.0f) << "tick " << i;
    ASSERT_FLOAT_EQ(out.gantry_target[2], 10.0f) << "tick " << i;
  }
  b.in.gantry_in_position = true;
  out = b.Step();
  b.in.gantry_in_position = false;
  out = b.Step();
  EXPECT_FLOAT_EQ(out.gantry_target[0], 150.0f);  // then across at that height
  EXPECT_FLOAT_EQ(out.gantry_target[1], 220.0f);
  EXPECT_FLOAT_EQ(out.gantry_target[2], 10.0f);
}

TEST(Controller, ADescentNeverMovesUpAndTheOverlapGoesStraight) {
  // The next fruit's approach height (200 - 30) is above the gantry (80 + 20).
  for (const bool overlap : {false, true}) {
    Options options;
    options.descend_while_traversing = overlap;
    Bench b(options);
    const Target high[2] = {{100, 200, 50, 80}, {150, 220, 200, 240}};
    const Target low[2] = {{100, 200, 50, 80}, {150, 220, 40, 75}};
    ASSERT_TRUE(b.c.SetTargets(overlap ? low : high, 2));
    const Outputs out = FirstMoveToSecondTarget(b);
    EXPECT_FLOAT_EQ(out.gantry_target[0], 150.0f) << "overlap " << overlap;
    EXPECT_FLOAT_EQ(out.gantry_target[1], 220.0f) << "overlap " << overlap;
  }
}

TEST(Controller, EachFaultEndsInItsAlarmWithTheLaserOff) {
  {  // the on-time limit
    Bench b;
    const Target t{100, 200, 50, 80};
    b.c.SetTargets(&t, 1);
    ASSERT_TRUE(RunToCut(b));
    Outputs out;
    for (int i = 0; i < 4000 && b.c.status().state == State::kCut; ++i) out = b.Step();
    EXPECT_FALSE(out.laser_on);
    EXPECT_EQ(b.c.status().alarm, Alarm::kCutTimeout);
    EXPECT_EQ(b.c.status().last_on_time_ms, 3000u);
  }
  {  // the interlock opening mid-cut
    Bench b;
    const Target t{100, 200, 50, 80};
    b.c.SetTargets(&t, 1);
    ASSERT_TRUE(RunToCut(b));
    b.Step();
    b.in.interlock_ok = false;
    EXPECT_FALSE(b.Step().laser_on);
    EXPECT_EQ(b.c.status().alarm, Alarm::kInterlockOpen);
  }
  {  // a beam broken before the cut (a dead emitter reads as broken)
    Bench b;
    const Target t{100, 200, 50, 80};
    b.c.SetTargets(&t, 1);
    b.in.beam_broken[2] = true;
    EXPECT_FALSE(RunToCut(b));
    EXPECT_EQ(b.c.status().alarm, Alarm::kBeamBlockedBeforeCut);
  }
  {  // a dead limit switch: homing never finds it
    Bench b;
    b.lens_mm = 1000.0;  // far away: never reaches the switch
    b.in.interlock_ok = true;
    b.Step(Command::kHome);
    for (int i = 0; i < 2000; ++i) b.Step();
    EXPECT_EQ(b.c.status().alarm, Alarm::kHomeSwitchNotFound);
  }
  {  // a stuck switch: pull-off never clears it
    Bench b;
    b.in.interlock_ok = true;
    b.Step(Command::kHome);
    for (int i = 0; i < 2000; ++i) {
      b.lens_mm = -0.1;  // stuck closed
      b.Step();
    }
    EXPECT_EQ(b.c.status().alarm, Alarm::kHomePullOffFailed);
  }
  {  // reset mid-cut
    Bench b;
    const Target t{100, 200, 50, 80};
    b.c.SetTargets(&t, 1);
    ASSERT_TRUE(RunToCut(b));
    EXPECT_FALSE(b.Step(Command::kReset).laser_on);
    EXPECT_EQ(b.c.status().alarm, Alarm::kNotHomed);
  }
}

TEST(Alarms, EveryCodeHasItsText) {
  EXPECT_STREQ(ToString(Alarm::kCutTimeout), "laser on-time limit reached without the fruit falling");
  EXPECT_STREQ(ToString(static_cast<Alarm>(200)), "unknown alarm");
}

}  // namespace
}  // namespace stemcut::controller
