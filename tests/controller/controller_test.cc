// The controller state machine on its own: each step of the cycle, each
// fault ending in its alarm with the laser off, commands taken or refused
// with their reason, the debounce. (The safety rules under random steps are
// checked against the plant's pins in safety_walk_test.cc.)
#include "stemcut/controller/controller.h"

#include <gtest/gtest.h>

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
  for (int i = 1; i < b.c.params().beam_debounce_ms; ++i)
    EXPECT_FALSE(b.Step().laser_on);  // the fall confirmed
  EXPECT_EQ(b.c.status().state, State::kOpen);
  EXPECT_EQ(b.c.status().harvested, 1u);
  EXPECT_NEAR(b.c.status().last_on_time_ms, 506, 2);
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
  for (int i = 0; i < b.c.params().beam_debounce_ms; ++i) b.Step();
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

TEST(Controller, CommandsAreTakenOrRefusedWithTheirReason) {
  Bench b;
  b.in.interlock_ok = true;
  EXPECT_EQ(b.c.Apply(Command::kStart, 1, true), Reply::kNotNow);  // not homed
  EXPECT_EQ(b.c.Apply(Command::kHome, 1, false), Reply::kInterlockOpen);
  EXPECT_EQ(b.c.Apply(Command::kHome, 1, true), Reply::kOk);
  EXPECT_EQ(b.c.status().state, State::kHoming);                  // at once, not at the next tick
  EXPECT_EQ(b.c.Apply(Command::kHome, 2, true), Reply::kNotNow);  // already homing
  for (int i = 0; i < 3000 && b.c.status().state != State::kIdle; ++i) b.Step();
  ASSERT_EQ(b.c.status().state, State::kIdle);
  EXPECT_EQ(b.c.Apply(Command::kStart, b.in.now_ms, true), Reply::kNoTargets);
  const Target t{100, 200, 50, 80};
  ASSERT_TRUE(b.c.SetTargets(&t, 1));
  EXPECT_EQ(b.c.Apply(Command::kStart, b.in.now_ms, false), Reply::kInterlockOpen);
  EXPECT_EQ(b.c.Apply(Command::kStart, b.in.now_ms, true), Reply::kOk);
  EXPECT_EQ(b.c.status().state, State::kMoveBelow);
  EXPECT_EQ(b.c.Apply(Command::kStop, b.in.now_ms, true), Reply::kOk);
  EXPECT_EQ(b.c.status().alarm, Alarm::kStopped);
  EXPECT_EQ(b.c.Apply(Command::kStop, b.in.now_ms, true), Reply::kOk);  // always taken
  EXPECT_EQ(b.c.Apply(Command::kHome, b.in.now_ms, true),
            Reply::kNotNow);  // alarm 8 needs a reset first
  EXPECT_EQ(b.c.Apply(Command::kReset, b.in.now_ms, true), Reply::kOk);
  EXPECT_EQ(b.c.status().alarm, Alarm::kNotHomed);
}

TEST(Controller, AStopMidCutRecordsTheCutsOnTime) {
  Bench b;
  const Target t{100, 200, 50, 80};
  b.c.SetTargets(&t, 1);
  ASSERT_TRUE(RunToCut(b));
  for (int i = 0; i < 400; ++i) b.Step();
  EXPECT_FALSE(b.Step(Command::kStop).laser_on);
  EXPECT_NEAR(b.c.status().last_on_time_ms, 401, 2);
}

// The beams are debounced on the way in (beam_debounce_ms), but the laser
// never waits for that: off in the first broken tick, on again after a
// glitch, and the fall counted once confirmed.
TEST(Controller, BeamsAreDebouncedButTheLaserGoesOffAtTheFirstBrokenTick) {
  Bench b;
  const Target t{100, 200, 50, 80};
  b.c.SetTargets(&t, 1);
  ASSERT_TRUE(RunToCut(b));
  ASSERT_EQ(b.c.params().beam_debounce_ms, 5);
  ASSERT_TRUE(b.Step().laser_on);
  b.in.beam_broken[0] = true;  // a 3 ms glitch
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(b.Step().laser_on) << i;
  b.in.beam_broken[0] = false;
  EXPECT_TRUE(b.Step().laser_on);
  EXPECT_EQ(b.c.status().state, State::kCut);
  EXPECT_EQ(b.c.status().harvested, 0u);
  b.in.beam_broken[2] = true;  // the fruit falls: confirmed at the 5th broken tick
  for (int i = 0; i < 4; ++i) {
    EXPECT_FALSE(b.Step().laser_on);
    EXPECT_EQ(b.c.status().state, State::kCut) << i;
  }
  EXPECT_FALSE(b.Step().laser_on);
  EXPECT_EQ(b.c.status().state, State::kOpen);
  EXPECT_EQ(b.c.status().harvested, 1u);
}

TEST(Controller, ABeamGlitchBeforeTheCutIsNoAlarmButABlockedBeamIs) {
  Bench b;
  const Target t{100, 200, 50, 80};
  b.c.SetTargets(&t, 1);
  b.in.interlock_ok = true;
  b.Step(Command::kHome);
  for (int i = 0; i < 3000 && b.c.status().state != State::kIdle; ++i) b.Step();
  b.Step(Command::kStart);
  for (int i = 0; i < 5000 && b.c.status().state != State::kClose; ++i) {
    b.in.gantry_in_position = true;
    b.Step();
  }
  ASSERT_EQ(b.c.status().state, State::kClose);
  b.in.beam_broken[1] = true;
  for (int i = 0; i < 3; ++i) b.Step();
  b.in.beam_broken[1] = false;
  EXPECT_EQ(b.c.status().state, State::kClose);  // a glitch: no alarm
  b.in.beam_broken[1] = true;
  for (int i = 0; i < 6; ++i) b.Step();
  EXPECT_EQ(b.c.status().alarm, Alarm::kBeamBlockedBeforeCut);
}

TEST(States, EveryStateHasItsWireNumberAndName) {
  EXPECT_EQ(static_cast<int>(State::kAlarm), 0);
  EXPECT_EQ(static_cast<int>(State::kCut), 7);
  EXPECT_EQ(static_cast<int>(State::kRehome), 9);
  EXPECT_STREQ(ToString(State::kClose), "close_trapper");
  EXPECT_STREQ(ToString(static_cast<State>(200)), "unknown");
  EXPECT_STREQ(ToString(static_cast<Reply>(13)),
               "a stop was taken in this tick; nothing else is until the next");
}

TEST(Alarms, EveryCodeHasItsText) {
  EXPECT_STREQ(ToString(Alarm::kCutTimeout),
               "laser on-time limit reached without the fruit falling");
  EXPECT_STREQ(ToString(static_cast<Alarm>(200)), "unknown alarm");
}

}  // namespace
}  // namespace stemcut::controller
