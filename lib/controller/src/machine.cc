#include "stemcut/controller/machine.h"

namespace stemcut::controller {

Machine::Machine(Hal& hal, const Options& options) : hal_(hal), controller_(params::Defaults(), options) {}

void Machine::Boot() {
  hal_.SetLaser(false);
  hal_.SetLensStepRate(0);
  boot_ = LoadParams(hal_.flash());
  controller_.SetParams(boot_.set);
  if (boot_.fault) controller_.MarkParamsFault();
  hal_.SetServoAngle(controller_.params().trapper_open_deg);
}

void Machine::ServeLink() {
  // At most one frame's worth of bytes per tick bounds the tick's work.
  for (size_t i = 0; i < kMaxFrame; ++i) {
    const int byte = hal_.UartRead();
    if (byte < 0) return;
    Message m;
    Reply error = Reply::kOk;
    const FrameDecoder::Result r = decoder_.Feed(static_cast<uint8_t>(byte), &m, &error);
    if (r == FrameDecoder::Result::kNone) continue;
    Message reply;
    if (r == FrameDecoder::Result::kMessage) {
      ++frames_ok_;
      Command command = Command::kNone;
      reply = HandleMessage(m, controller_, hal_.flash(), &command);
      if (command != Command::kNone) pending_ = command;
    } else {
      ++frames_rejected_;
      reply.type = kFrameErrorReply;
      reply.body[0] = static_cast<uint8_t>(error);
      reply.length = 1;
    }
    uint8_t frame[kMaxFrame];
    hal_.UartWrite(frame, EncodeFrame(reply, frame));
  }
}

void Machine::Step() {
  ServeLink();
  Inputs in;
  in.now_ms = hal_.NowMs();
  in.interlock_ok = hal_.ReadPin(Pin::kInterlockOk);
  in.beam_broken[0] = hal_.ReadPin(Pin::kBeam0Broken);
  in.beam_broken[1] = hal_.ReadPin(Pin::kBeam1Broken);
  in.beam_broken[2] = hal_.ReadPin(Pin::kBeam2Broken);
  in.lens_switch = hal_.ReadPin(Pin::kLensSwitch);
  in.gantry_in_position = hal_.ReadPin(Pin::kGantryInPosition);
  in.command = pending_;
  pending_ = Command::kNone;
  last_ = controller_.Tick(in);
  hal_.SetLaser(last_.laser_on);  // first: a laser-off decision reaches the pin before anything else
  hal_.SetServoAngle(last_.trapper_deg);
  hal_.SetLensStepRate(static_cast<int32_t>(last_.lens_speed_mm_s * config::kLensStepsPerMm));
  if (last_.gantry_move) hal_.MoveGantry(last_.gantry_target);
}

}  // namespace stemcut::controller
