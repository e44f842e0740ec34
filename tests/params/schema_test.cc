// The parameter blob: round trips and every corruption rejected with a reason.
#include "stemcut/params/schema.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "stemcut/params/crc32.h"

namespace stemcut::params {
namespace {

// A set with every field away from its default, inside its range.
ParamSet Varied() {
  ParamSet set = Defaults();
  for (size_t i = 0; i < FieldCount(); ++i) {
    const FieldSpec& f = Fields()[i];
    SetFieldUnchecked(&set, f, f.min + (f.max - f.min) * (0.3 + 0.05 * static_cast<double>(i)));
  }
  EXPECT_TRUE(SetField(&set, *FindField("trapper_open_deg"), 85.5).ok());
  EXPECT_TRUE(SetField(&set, *FindField("trapper_closed_deg"), 121.25).ok());
  EXPECT_TRUE(SetField(&set, *FindField("expected_cut_time_s"), 3.5).ok());
  EXPECT_TRUE(SetField(&set, *FindField("laser_on_time_limit_s"), 12.75).ok());
  for (size_t i = 0; i < kProvenanceSize; ++i) set.provenance[i] = static_cast<uint8_t>(17 * i + 3);
  return set;
}

std::vector<uint8_t> Blob(const ParamSet& set) {
  std::vector<uint8_t> blob(kMaxBlobSize);
  size_t n = 0;
  EXPECT_TRUE(Encode(set, blob.data(), blob.size(), &n).ok());
  blob.resize(n);
  return blob;
}

TEST(Crc32, KnownVector) {
  const char* text = "123456789";
  EXPECT_EQ(Crc32(reinterpret_cast<const uint8_t*>(text), 9), 0xCBF43926u);
  EXPECT_EQ(Crc32(reinterpret_cast<const uint8_t*>(text + 4), 5,
                  Crc32(reinterpret_cast<const uint8_t*>(text), 4)),
            0xCBF43926u);
}

TEST(Schema, DefaultsAreValidAndFieldsAreDistinct) {
  EXPECT_TRUE(Validate(Defaults()).ok());
  EXPECT_EQ(BlobSize(), kHeaderSize + PayloadSize() + kCrcSize);
  EXPECT_LE(BlobSize(), kMaxBlobSize);
  for (size_t i = 0; i < FieldCount(); ++i) {
    for (size_t j = i + 1; j < FieldCount(); ++j) {
      EXPECT_NE(Fields()[i].offset, Fields()[j].offset);
      EXPECT_STRNE(Fields()[i].name, Fields()[j].name);
    }
    EXPECT_LE(Fields()[i].min, Fields()[i].default_value) << Fields()[i].name;
    EXPECT_GE(Fields()[i].max, Fields()[i].default_value) << Fields()[i].name;
  }
}

TEST(Schema, BinaryRoundTripKeepsEveryField) {
  const ParamSet set = Varied();
  ASSERT_TRUE(Validate(set).ok());
  const std::vector<uint8_t> blob = Blob(set);
  ASSERT_EQ(blob.size(), BlobSize());
  ParamSet back;
  ASSERT_TRUE(Decode(blob.data(), blob.size(), &back).ok());
  for (size_t i = 0; i < FieldCount(); ++i) {
    EXPECT_EQ(GetField(back, Fields()[i]), GetField(set, Fields()[i])) << Fields()[i].name;
  }
  EXPECT_EQ(std::memcmp(back.provenance, set.provenance, kProvenanceSize), 0);
  // Little-endian magic "SCP1" at the start.
  EXPECT_EQ(std::memcmp(blob.data(), "SCP1", 4), 0);
}

TEST(Schema, EverySingleBitFlipIsRejected) {
  const std::vector<uint8_t> good = Blob(Varied());
  int rejected = 0;
  for (size_t byte = 0; byte < good.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<uint8_t> bad = good;
      bad[byte] ^= static_cast<uint8_t>(1u << bit);
      ParamSet out;
      const Result r = Decode(bad.data(), bad.size(), &out);
      EXPECT_FALSE(r.ok()) << "byte " << byte << " bit " << bit;
      EXPECT_NE(std::strlen(ToString(r.status)), 0u);
      rejected += !r.ok();
    }
  }
  EXPECT_EQ(rejected, static_cast<int>(good.size() * 8));
}

TEST(Schema, EveryTruncationAndExtensionIsRejected) {
  const std::vector<uint8_t> good = Blob(Varied());
  for (size_t n = 0; n < good.size(); ++n) {
    ParamSet out;
    const Result r = Decode(good.data(), n, &out);
    EXPECT_FALSE(r.ok()) << n;
    EXPECT_TRUE(r.status == BlobStatus::kTooShort ||
                (n >= kHeaderSize && r.status != BlobStatus::kOk))
        << n;
  }
  std::vector<uint8_t> longer = good;
  longer.push_back(0);
  ParamSet out;
  EXPECT_EQ(Decode(longer.data(), longer.size(), &out).status, BlobStatus::kTooLong);
}

TEST(Schema, OutOfRangeFieldsAreNamed) {
  for (size_t i = 0; i < FieldCount(); ++i) {
    const FieldSpec& f = Fields()[i];
    ParamSet set = Varied();
    SetFieldUnchecked(&set, f, f.max + 1.0);
    const Result r = Validate(set);
    ASSERT_FALSE(r.ok()) << f.name;
    ASSERT_NE(r.field, nullptr) << f.name;
    EXPECT_STREQ(r.field->name, f.name);
    // Encoding refuses too, so an invalid set never becomes a blob.
    uint8_t buffer[kMaxBlobSize];
    size_t n = 0;
    EXPECT_FALSE(Encode(set, buffer, sizeof buffer, &n).ok());
  }
  ParamSet nan_set = Varied();
  SetFieldUnchecked(&nan_set, *FindField("lens_distance_mm"), __builtin_nan(""));
  EXPECT_EQ(Validate(nan_set).status, BlobStatus::kNotFinite);
  ParamSet swapped = Varied();
  SetFieldUnchecked(&swapped, *FindField("trapper_open_deg"), 130);
  EXPECT_EQ(Validate(swapped).status, BlobStatus::kInconsistent);
  EXPECT_EQ(Validate(swapped).rule, static_cast<uint8_t>(Rule::kTrapperOpensBelowClosed));
}

TEST(Schema, ValidCrcButOutOfRangeValueIsRejectedNamingTheField) {
  // A blob written by a buggy or hostile tool: correct CRC, bad value.
  std::vector<uint8_t> blob = Blob(Varied());
  size_t offset = kHeaderSize;
  const FieldSpec* target = FindField("laser_on_time_limit_s");
  for (size_t i = 0; &Fields()[i] != target; ++i) offset += FieldSize(Fields()[i].type);
  const float too_long = 45.0f;
  std::memcpy(blob.data() + offset, &too_long, 4);
  const uint32_t crc = Crc32(blob.data(), blob.size() - kCrcSize);
  for (int i = 0; i < 4; ++i) blob[blob.size() - 4 + i] = static_cast<uint8_t>(crc >> (8 * i));
  ParamSet out;
  const Result r = Decode(blob.data(), blob.size(), &out);
  EXPECT_EQ(r.status, BlobStatus::kFieldOutOfRange);
  ASSERT_NE(r.field, nullptr);
  EXPECT_STREQ(r.field->name, "laser_on_time_limit_s");
}

// A value is checked as the number it is, before it becomes the field's
// type: 257 is not the uint8_t 1, 65541 not the uint16_t 5.
TEST(Schema, ValuesAreCheckedBeforeTheyAreConverted) {
  const FieldSpec& focus = *FindField("focus_side");
  const FieldSpec& debounce = *FindField("beam_debounce_ms");
  const FieldSpec& spot = *FindField("spot_diameter_mm");
  EXPECT_EQ(CheckFieldValue(focus, 257).status, BlobStatus::kFieldOutOfRange);
  EXPECT_EQ(CheckFieldValue(focus, -255).status, BlobStatus::kFieldOutOfRange);
  EXPECT_EQ(CheckFieldValue(debounce, 65541).status, BlobStatus::kFieldOutOfRange);
  EXPECT_EQ(CheckFieldValue(debounce, 5.5).status, BlobStatus::kNotIntegral);
  EXPECT_EQ(CheckFieldValue(debounce, __builtin_inf()).status, BlobStatus::kNotFinite);
  EXPECT_EQ(CheckFieldValue(spot, 1e39).status,
            BlobStatus::kFieldOutOfRange);  // beyond float: not infinity
  EXPECT_EQ(CheckFieldValue(spot, __builtin_nan("")).status, BlobStatus::kNotFinite);
  EXPECT_TRUE(CheckFieldValue(focus, 1).ok());
  EXPECT_TRUE(CheckFieldValue(debounce, 10).ok());
  EXPECT_TRUE(CheckFieldValue(*FindField("expected_cut_time_s"), 0.1)
                  .ok());  // the limit as written admits itself
  ParamSet set = Defaults();
  const ParamSet before = set;
  EXPECT_FALSE(SetField(&set, focus, 257).ok());
  EXPECT_EQ(std::memcmp(&set, &before, sizeof set), 0);  // refused: unchanged
  EXPECT_EQ(FieldIndex(&focus), 2);
  EXPECT_EQ(FieldIndex(nullptr), kNoIndex);
}

TEST(Schema, TheExpectedCutTimeRuleIsNamedNotCalledARange) {
  ParamSet set = Defaults();
  set.expected_cut_time_s = 12.0f;  // inside its own range, past the 10 s on-time limit
  const Result r = Validate(set);
  EXPECT_EQ(r.status, BlobStatus::kInconsistent);
  EXPECT_EQ(r.rule, static_cast<uint8_t>(Rule::kExpectedCutWithinOnTimeLimit));
  EXPECT_STREQ(ToString(Rule::kExpectedCutWithinOnTimeLimit),
               "expected_cut_time_s must not exceed laser_on_time_limit_s");
}

}  // namespace
}  // namespace stemcut::params
