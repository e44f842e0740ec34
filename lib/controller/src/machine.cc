#include "stemcut/controller/machine.h"

#include <cstring>

namespace stemcut::controller {

bool TxRing::Push(const uint8_t* data, size_t n) {
  if (n > free()) return false;
  for (size_t i = 0; i < n; ++i) bytes_[(head_ + count_ + i) % kCapacity] = data[i];
  count_ += n;
  return true;
}

const uint8_t* TxRing::Front(size_t* n) const {
  *n = count_ < kCapacity - head_ ? count_ : kCapacity - head_;
  return bytes_ + head_;
}

void TxRing::Pop(size_t n) {
  if (n > count_) n = count_;
  head_ = (head_ + n) % kCapacity;
  count_ -= n;
}

Machine::Machine(Hal& hal, const Options& options)
    : hal_(hal), controller_(params::Defaults(), options) {}

void Machine::Boot() {
  hal_.SetLaser(false);
  hal_.SetLensStepRate(0);
  boot_ = LoadParams(hal_.flash());
  controller_.SetParams(boot_.set);
  if (boot_.fault) controller_.MarkParamsFault();
  hal_.SetServoAngle(controller_.params().trapper_open_deg);
}

bool Machine::Queue(Command command) {
  if (command == Command::kNone) return true;
  if (command == Command::kStop) {
    panel_stop_ = true;
    return true;
  }
  if (panel_count_ == kPanelQueue) return false;
  panel_[panel_count_++] = command;
  return true;
}

Inputs Machine::ReadInputs() {
  Inputs in;
  in.now_ms = hal_.NowMs();
  in.interlock_ok = hal_.ReadPin(Pin::kInterlockOk);
  in.beam_broken[0] = hal_.ReadPin(Pin::kBeam0Broken);
  in.beam_broken[1] = hal_.ReadPin(Pin::kBeam1Broken);
  in.beam_broken[2] = hal_.ReadPin(Pin::kBeam2Broken);
  in.lens_switch = hal_.ReadPin(Pin::kLensSwitch);
  in.gantry_in_position = hal_.ReadPin(Pin::kGantryInPosition);
  return in;
}

void Machine::TakePanelCommands(const Inputs& in, LinkContext* link) {
  if (panel_stop_) {
    controller_.Apply(Command::kStop, in.now_ms, in.interlock_ok);
    link->stop_taken = true;
    panel_dropped_ += static_cast<uint32_t>(panel_count_);
  } else {
    for (size_t i = 0; i < panel_count_; ++i)
      controller_.Apply(panel_[i], in.now_ms, in.interlock_ok);
  }
  panel_stop_ = false;
  panel_count_ = 0;
}

void Machine::Send(const Message& reply) {
  uint8_t frame[kMaxFrame];
  // Room for it was checked before its request was read.
  tx_.Push(frame, EncodeFrame(reply, frame));
}

void Machine::ServeLink(LinkContext* link) {
  // Every byte waiting is read, as long as the ring can take a reply; at
  // most a window of frames per tick bounds the tick's work.
  size_t frames = 0;
  while (tx_.free() >= kMaxFrame && frames <= kLinkWindow) {
    const int byte = hal_.UartRead();
    if (byte < 0) return;
    Reply error = Reply::kOk;
    const FrameDecoder::Result r = decoder_.Feed(static_cast<uint8_t>(byte), &received_, &error);
    if (r == FrameDecoder::Result::kNone) continue;
    ++frames;
    if (r == FrameDecoder::Result::kMessage) {
      ++frames_ok_;
      Send(HandleMessage(received_, controller_, hal_.flash(), link));
    } else {
      ++frames_rejected_;
      Message reply;
      reply.type = kFrameErrorReply;
      reply.body[0] = static_cast<uint8_t>(error);
      reply.length = 1;
      Send(reply);
    }
  }
}

void Machine::DrainTx() {
  // At most two contiguous runs (the ring wraps once).
  for (int run = 0; run < 2 && tx_.size() > 0; ++run) {
    size_t n = 0;
    const uint8_t* front = tx_.Front(&n);
    const size_t taken = hal_.UartWrite(front, n);
    tx_.Pop(taken);
    if (taken < n) return;  // the UART is full for this tick
  }
}

void Machine::Step() {
  Inputs in = ReadInputs();
  LinkContext link;
  link.now_ms = in.now_ms;
  link.interlock_ok = in.interlock_ok;
  TakePanelCommands(in, &link);
  ServeLink(&link);
  last_ = controller_.Tick(in);
  hal_.SetLaser(
      last_.laser_on);  // first: a laser-off decision reaches the pin before anything else
  hal_.SetServoAngle(last_.trapper_deg);
  hal_.SetLensStepRate(static_cast<int32_t>(last_.lens_speed_mm_s * config::kLensStepsPerMm));
  if (last_.gantry_move) hal_.MoveGantry(last_.gantry_target);
  DrainTx();
}

}  // namespace stemcut::controller
