// Power-loss safety of the parameter store: power is cut after every byte of
// a save (erase included), and every bit of the stored slots is flipped; each
// time the controller must boot with the old set or the new one, never a mix.
#include "stemcut/controller/param_store.h"

#include <gtest/gtest.h>

#include <cstring>

#include "fake_flash.h"
#include "stemcut/params/crc32.h"

namespace stemcut::controller {
namespace {

params::ParamSet SetWith(float spot_mm, uint8_t tag) {
  params::ParamSet s = params::Defaults();
  s.spot_diameter_mm = spot_mm;
  s.provenance[0] = tag;
  return s;
}

bool Same(const params::ParamSet& a, const params::ParamSet& b) {
  uint8_t ea[params::kMaxBlobSize], eb[params::kMaxBlobSize];
  size_t na = 0, nb = 0;
  params::Encode(a, ea, sizeof ea, &na);
  params::Encode(b, eb, sizeof eb, &nb);
  return na == nb && std::memcmp(ea, eb, na) == 0;
}

TEST(ParamStore, EmptyFlashBootsOnDefaultsWithAFault) {
  FakeFlash flash;
  const LoadResult r = LoadParams(flash);
  EXPECT_TRUE(r.fault);
  EXPECT_EQ(r.source, LoadSource::kDefaults);
  EXPECT_TRUE(Same(r.set, params::Defaults()));
}

TEST(ParamStore, SavesAlternateSlotsAndTheNewestWins) {
  FakeFlash flash;
  for (int i = 1; i <= 5; ++i) {
    ASSERT_TRUE(SaveParams(flash, SetWith(0.5f + 0.1f * i, static_cast<uint8_t>(i))));
    const LoadResult r = LoadParams(flash);
    EXPECT_FALSE(r.fault);
    EXPECT_EQ(r.sequence, static_cast<uint32_t>(i));
    EXPECT_EQ(r.source, i % 2 ? LoadSource::kSlot0 : LoadSource::kSlot1);
    EXPECT_TRUE(Same(r.set, SetWith(0.5f + 0.1f * i, static_cast<uint8_t>(i))));
    EXPECT_EQ(r.valid_slots, i == 1 ? 1 : 2);
  }
  params::ParamSet bad = SetWith(0.7f, 9);
  bad.laser_on_time_limit_s = 1000.0f;  // beyond the hard limit: refused, nothing written
  const long long before = flash.used();
  EXPECT_FALSE(SaveParams(flash, bad));
  EXPECT_EQ(flash.used(), before);
}

TEST(ParamStore, PowerCutAfterEveryByteLeavesTheOldOrTheNewSetNeverAMix) {
  const params::ParamSet old_set = SetWith(0.6f, 1), new_set = SetWith(0.8f, 2);
  for (int history = 0; history < 3;
       ++history) {  // the old set in slot 0, in slot 1, or no old set
    FakeFlash base;
    for (int k = 0; k < history; ++k)
      ASSERT_TRUE(SaveParams(base, k + 1 == history ? old_set : SetWith(0.55f, 7)));
    FakeFlash probe = base;
    ASSERT_TRUE(SaveParams(probe, new_set));
    const long long total = probe.used() - base.used();
    ASSERT_GT(total, static_cast<long long>(FakeFlash::kSector));  // the erase and the record
    int olds = 0, news = 0;
    for (long long cut = 0; cut <= total; ++cut) {
      FakeFlash flash = base;
      flash.SetBudget(cut);
      const bool saved = SaveParams(flash, new_set);
      EXPECT_EQ(saved, cut == total) << "cut " << cut;
      flash.SetBudget(-1);  // power back
      const LoadResult r = LoadParams(flash);
      if (Same(r.set, new_set)) {
        ++news;
        EXPECT_EQ(cut, total) << "the new set checks before its CRC is written";
      } else if (history > 0) {
        ++olds;
        EXPECT_TRUE(Same(r.set, old_set)) << "history " << history << " cut " << cut;
        EXPECT_FALSE(r.fault);
      } else {
        EXPECT_TRUE(r.fault) << "cut " << cut;
        EXPECT_TRUE(Same(r.set, params::Defaults()));
      }
      // And the next save after the power comes back works.
      ASSERT_TRUE(SaveParams(flash, SetWith(0.9f, 3)));
      EXPECT_TRUE(Same(LoadParams(flash).set, SetWith(0.9f, 3)));
    }
    EXPECT_EQ(news, 1);
    EXPECT_EQ(olds, history > 0 ? total : 0);
  }
}

TEST(ParamStore, EveryFlippedBitOfEitherSlotGivesOneOfTheTwoSetsWhole) {
  const params::ParamSet a = SetWith(0.6f, 1), b = SetWith(0.8f, 2);
  FakeFlash base;
  ASSERT_TRUE(SaveParams(base, a));  // slot 0
  ASSERT_TRUE(SaveParams(base, b));  // slot 1, newest
  const size_t record = kStoreHeaderSize + params::BlobSize() + 4;
  int fell_back = 0;
  for (size_t slot = 0; slot < 2; ++slot) {
    for (size_t byte = 0; byte < record; ++byte) {
      for (int bit = 0; bit < 8; ++bit) {
        FakeFlash flash = base;
        flash.bytes()[slot * FakeFlash::kSector + byte] ^= static_cast<uint8_t>(1u << bit);
        const LoadResult r = LoadParams(flash);
        EXPECT_FALSE(r.fault);
        EXPECT_EQ(r.valid_slots, 1) << "slot " << slot << " byte " << byte << " bit " << bit;
        // A flip in the newest record falls back to the older one; a flip in
        // the older one leaves the newest.
        EXPECT_TRUE(Same(r.set, slot == 1 ? a : b));
        fell_back += slot == 1;
      }
    }
  }
  EXPECT_EQ(fell_back, static_cast<int>(record * 8));
}

TEST(ParamStore, SequenceNumbersWrapAround) {
  FakeFlash flash;
  ASSERT_TRUE(SaveParams(flash, SetWith(0.6f, 1)));
  // Rewrite slot 0 as if at sequence 0xFFFFFFFF by hand, then save: the
  // next sequence wraps to 0 and must still count as newer.
  uint8_t record[kStoreRecordMax];
  ASSERT_TRUE(flash.Read(0, record, kStoreHeaderSize + params::BlobSize() + 4));
  record[8] = record[9] = record[10] = record[11] = 0xFF;
  const size_t n = kStoreHeaderSize + params::BlobSize();
  const uint32_t crc = params::Crc32(record, n);
  for (int i = 0; i < 4; ++i) record[n + i] = static_cast<uint8_t>(crc >> (8 * i));
  ASSERT_TRUE(flash.Erase(0));
  ASSERT_TRUE(flash.Write(0, record, n + 4));
  ASSERT_EQ(LoadParams(flash).sequence, 0xFFFFFFFFu);
  ASSERT_TRUE(SaveParams(flash, SetWith(0.8f, 2)));
  const LoadResult r = LoadParams(flash);
  EXPECT_EQ(r.sequence, 0u);
  EXPECT_TRUE(Same(r.set, SetWith(0.8f, 2)));
}

}  // namespace
}  // namespace stemcut::controller
