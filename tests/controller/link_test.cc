// The serial link: COBS framing, CRC checking, resynchronisation, a fuzz of
// random bytes through the frame decoder and the command handler, and the
// parameter write path refusing a corrupted blob.
#include "stemcut/controller/link.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "fake_flash.h"
#include "stemcut/controller/param_store.h"
#include "stemcut/params/crc32.h"

namespace stemcut::controller {
namespace {

std::vector<uint8_t> Frame(const Message& m) {
  std::vector<uint8_t> out(kMaxFrame);
  out.resize(EncodeFrame(m, out.data()));
  return out;
}

// Feeds bytes; returns the messages and errors seen.
struct Received {
  std::vector<Message> messages;
  std::vector<Reply> errors;
};
Received Feed(FrameDecoder& d, const std::vector<uint8_t>& bytes) {
  Received r;
  for (uint8_t b : bytes) {
    Message m;
    Reply e;
    const auto result = d.Feed(b, &m, &e);
    if (result == FrameDecoder::Result::kMessage) r.messages.push_back(m);
    if (result == FrameDecoder::Result::kError) r.errors.push_back(e);
  }
  return r;
}

TEST(Cobs, RoundTripsAnyPayloadAndLeavesNoZeros) {
  std::mt19937 rng(7);
  for (size_t n : {0, 1, 2, 253, 254, 255, 256, 508, 600}) {
    for (int variant = 0; variant < 4; ++variant) {
      std::vector<uint8_t> in(n);
      for (auto& b : in)
        b = variant == 0   ? 0
            : variant == 1 ? 0x11
                           : static_cast<uint8_t>(rng() % (variant == 2 ? 3 : 256));
      std::vector<uint8_t> enc(n + n / 254 + 2), dec(n + 1);
      const size_t e = CobsEncode(in.data(), n, enc.data());
      for (size_t i = 0; i < e; ++i) ASSERT_NE(enc[i], 0) << n;
      size_t d = 0;
      ASSERT_TRUE(CobsDecode(enc.data(), e, dec.data(), dec.size(), &d)) << n;
      dec.resize(d);
      EXPECT_EQ(dec, in) << "n " << n << " variant " << variant;
    }
  }
}

TEST(FrameDecoder, DecodesFramesAndResynchronisesAfterGarbage) {
  Message ping;
  ping.type = static_cast<uint8_t>(MessageType::kPing);
  ping.seq = 42;
  Message status;
  status.type = static_cast<uint8_t>(MessageType::kStatus);
  status.seq = 43;
  std::vector<uint8_t> stream = {0x13, 0x37, 0x99};  // joined mid-stream
  stream.push_back(0);
  for (uint8_t b : Frame(ping)) stream.push_back(b);
  for (uint8_t b : Frame(status)) stream.push_back(b);
  FrameDecoder d;
  const Received r = Feed(d, stream);
  ASSERT_EQ(r.messages.size(), 2u);
  EXPECT_EQ(r.messages[0].seq, 42);
  EXPECT_EQ(r.messages[1].type, static_cast<uint8_t>(MessageType::kStatus));
  EXPECT_EQ(r.errors.size(), 1u);  // the garbage before the first delimiter
}

TEST(FrameDecoder, EverySingleBitFlipIsRejected) {
  Message m;
  m.type = static_cast<uint8_t>(MessageType::kWriteParams);
  m.seq = 5;
  m.length = 71;
  for (size_t i = 0; i < m.length; ++i) m.body[i] = static_cast<uint8_t>(i * 37);
  const std::vector<uint8_t> frame = Frame(m);
  for (size_t byte = 0; byte + 1 < frame.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<uint8_t> bad = frame;
      bad[byte] ^= static_cast<uint8_t>(1u << bit);
      FrameDecoder d;
      const Received r = Feed(d, bad);
      EXPECT_TRUE(r.messages.empty()) << "byte " << byte << " bit " << bit;
      EXPECT_FALSE(r.errors.empty()) << "byte " << byte << " bit " << bit;
    }
  }
}

TEST(LinkFuzz, RandomBytesNeverCrashTheDecoderOrTheHandler) {
  std::mt19937_64 rng(99);
  FakeFlash flash;
  Controller controller(params::Defaults());
  FrameDecoder d;
  int messages = 0, errors = 0;
  for (int i = 0; i < 300'000; ++i) {
    // Mostly random bytes, sometimes a valid frame of a random command with a random body.
    std::vector<uint8_t> chunk;
    if (rng() % 50 == 0) {
      Message m;
      m.type = static_cast<uint8_t>(rng() % 12 == 0 ? rng() : rng() % 12);
      m.seq = static_cast<uint8_t>(rng());
      m.length = rng() % (kMaxBody + 1);
      for (size_t k = 0; k < m.length; ++k) m.body[k] = static_cast<uint8_t>(rng());
      chunk = Frame(m);
    } else {
      chunk.push_back(rng() % 20 == 0 ? 0 : static_cast<uint8_t>(rng()));
    }
    for (uint8_t b : chunk) {
      Message m;
      Reply e;
      const auto result = d.Feed(b, &m, &e);
      if (result == FrameDecoder::Result::kError) ++errors;
      if (result != FrameDecoder::Result::kMessage) continue;
      ++messages;
      ASSERT_LE(m.length, kMaxBody);
      LinkContext context;
      context.now_ms = static_cast<uint32_t>(i);
      context.interlock_ok = true;
      const Message reply = HandleMessage(m, controller, flash, &context);
      ASSERT_LE(reply.length, kMaxBody);
      ASSERT_EQ(reply.type, m.type == 0 || m.type >= 0x80 ? kErrorReply : 0x80 | m.type);
      ASSERT_EQ(reply.seq, m.seq);
      controller.Tick(Inputs{static_cast<uint32_t>(i), true, {}, false, false, Command::kNone});
    }
  }
  EXPECT_GT(messages, 200);  // frames that follow garbage without a delimiter are (rightly) lost
  EXPECT_GT(errors, 1000);
}

TEST(Link, WriteParamsStoresAGoodBlobAndRefusesACorruptedOne) {
  FakeFlash flash;
  Controller controller(params::Defaults());
  params::ParamSet set = params::Defaults();
  set.spot_diameter_mm = 0.766f;
  set.lens_distance_mm = 267.4f;
  Message w;
  w.type = static_cast<uint8_t>(MessageType::kWriteParams);
  params::Encode(set, w.body, kMaxBody, &w.length);
  LinkContext cmd;
  cmd.interlock_ok = true;
  Message r = HandleMessage(w, controller, flash, &cmd);
  ASSERT_EQ(r.body[0], static_cast<uint8_t>(Reply::kOk)) << ToString(static_cast<Reply>(r.body[0]));
  EXPECT_FLOAT_EQ(controller.params().spot_diameter_mm, 0.766f);
  EXPECT_FLOAT_EQ(LoadParams(flash).set.lens_distance_mm, 267.4f);
  // Read back.
  Message read;
  read.type = static_cast<uint8_t>(MessageType::kReadParams);
  r = HandleMessage(read, controller, flash, &cmd);
  ASSERT_EQ(r.body[0], 0);
  EXPECT_EQ(r.length, 1 + w.length);
  EXPECT_EQ(std::memcmp(r.body + 1, w.body, w.length), 0);
  // A corrupted blob (its own CRC no longer matches): refused, nothing changes.
  Message bad = w;
  bad.body[10] ^= 0x40;
  const std::vector<uint8_t> before = flash.bytes();
  r = HandleMessage(bad, controller, flash, &cmd);
  EXPECT_EQ(r.body[0], static_cast<uint8_t>(Reply::kParamsRejected));
  EXPECT_EQ(flash.bytes(), before);
  EXPECT_FLOAT_EQ(controller.params().spot_diameter_mm, 0.766f);
  // Unknown commands and wrong lengths get their codes.
  Message unknown;
  unknown.type = 0x70;
  EXPECT_EQ(HandleMessage(unknown, controller, flash, &cmd).body[0],
            static_cast<uint8_t>(Reply::kUnknownCommand));
  Message targets;
  targets.type = static_cast<uint8_t>(MessageType::kLoadTargets);
  targets.length = 4;
  targets.body[0] = 1;
  targets.body[2] = 1;  // one target announced, none carried
  EXPECT_EQ(HandleMessage(targets, controller, flash, &cmd).body[0],
            static_cast<uint8_t>(Reply::kBadLength));
  Message home;
  home.type = static_cast<uint8_t>(MessageType::kHome);
  EXPECT_EQ(HandleMessage(home, controller, flash, &cmd).body[0], 0);
  EXPECT_EQ(controller.status().state, State::kHoming);  // taken at once
  Message start;
  start.type = static_cast<uint8_t>(MessageType::kStart);
  EXPECT_EQ(HandleMessage(start, controller, flash, &cmd).body[0],
            static_cast<uint8_t>(Reply::kNotNow));
}

TEST(Link, TypesOutsideTheCommandRangeGetTheErrorReplyNotAnotherCommandsReply) {
  FakeFlash flash;
  Controller controller(params::Defaults());
  for (const int type : {0x00, 0x80, 0x81, 0x88, 0xFF}) {
    Message m;
    m.type = static_cast<uint8_t>(type);
    m.seq = 77;
    LinkContext context;
    const Message r = HandleMessage(m, controller, flash, &context);
    EXPECT_EQ(r.type, kErrorReply) << type;
    EXPECT_EQ(r.seq, 77) << type;
    ASSERT_EQ(r.length, 2u);
    EXPECT_EQ(r.body[0], static_cast<uint8_t>(Reply::kUnknownCommand));
    EXPECT_EQ(r.body[1], type);
  }
}

TEST(Link, ARefusedBlobSaysWhichCheckFailed) {
  FakeFlash flash;
  Controller controller(params::Defaults());
  params::ParamSet set = params::Defaults();
  set.expected_cut_time_s = 12.0f;  // within its own range, beyond the on-time limit (10 s)
  // Encode refuses an invalid set, so build the blob by hand: valid CRC, broken rule.
  Message w;
  w.type = static_cast<uint8_t>(MessageType::kWriteParams);
  params::ParamSet valid = params::Defaults();
  ASSERT_TRUE(params::Encode(valid, w.body, kMaxBody, &w.length).ok());
  size_t offset = params::kHeaderSize;
  const params::FieldSpec* field = params::FindField("expected_cut_time_s");
  for (size_t i = 0; &params::Fields()[i] != field; ++i)
    offset += params::FieldSize(params::Fields()[i].type);
  std::memcpy(w.body + offset, &set.expected_cut_time_s, 4);
  const uint32_t crc = params::Crc32(w.body, w.length - 4);
  for (int i = 0; i < 4; ++i) w.body[w.length - 4 + i] = static_cast<uint8_t>(crc >> (8 * i));
  const std::vector<uint8_t> before = flash.bytes();
  LinkContext context;
  const Message r = HandleMessage(w, controller, flash, &context);
  ASSERT_EQ(r.length, 4u);
  EXPECT_EQ(r.body[0], static_cast<uint8_t>(Reply::kParamsRejected));
  EXPECT_EQ(r.body[1], static_cast<uint8_t>(params::BlobStatus::kInconsistent));
  EXPECT_EQ(r.body[2], params::FieldIndex(field));
  EXPECT_EQ(r.body[3], static_cast<uint8_t>(params::Rule::kExpectedCutWithinOnTimeLimit));
  EXPECT_EQ(flash.bytes(), before);
}

}  // namespace
}  // namespace stemcut::controller
