#include "stemcut/paramio/param_files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>

#include "stemcut/core/error.h"
#include "test_util.h"

namespace stemcut::paramio {
namespace {

using ::testing::HasSubstr;

TEST(ParamFiles, RoundTripEveryFormBitExact) {
  params::ParamSet set = params::Defaults();
  ASSERT_TRUE(params::SetField(&set, *params::FindField("spot_diameter_mm"), 0.7656636).ok());
  ASSERT_TRUE(params::SetField(&set, *params::FindField("lens_distance_mm"), 267.3988).ok());
  ASSERT_TRUE(params::SetField(&set, *params::FindField("focus_side"), 0).ok());
  ASSERT_TRUE(params::SetField(&set, *params::FindField("laser_on_time_limit_s"), 12.3456789).ok());
  ASSERT_TRUE(params::SetField(&set, *params::FindField("beam_debounce_ms"), 7).ok());
  for (size_t i = 0; i < params::kProvenanceSize; ++i)
    set.provenance[i] = static_cast<uint8_t>(250 - 9 * i);
  const auto dir = stemcut::testing::ScratchDir("param_files");
  const params::ParamSet from_json = ParamsFromJson(ParamsToJson(set), "p.json");
  const params::ParamSet from_header = ParamsFromHeader(ParamsToHeader(set, "test"), "p.h");
  const params::ParamSet from_blob = ParamsFromBlob(ParamsToBlob(set), "p.bin");
  for (const params::ParamSet* back : {&from_json, &from_header, &from_blob}) {
    for (size_t i = 0; i < params::FieldCount(); ++i) {
      const params::FieldSpec& f = params::Fields()[i];
      EXPECT_EQ(params::GetField(*back, f), params::GetField(set, f)) << f.name;
    }
    EXPECT_EQ(std::memcmp(back->provenance, set.provenance, params::kProvenanceSize), 0);
  }
  // Files: detected by content.
  const auto bin = ParamsToBlob(set);
  stemcut::testing::WriteText(dir / "a.bin", std::string(bin.begin(), bin.end()));
  stemcut::testing::WriteText(dir / "a.json", ParamsToJson(set));
  stemcut::testing::WriteText(dir / "a.h", ParamsToHeader(set, "test"));
  ParamForm form;
  ReadParamFile((dir / "a.bin").string(), &form);
  EXPECT_EQ(form, ParamForm::kBin);
  ReadParamFile((dir / "a.json").string(), &form);
  EXPECT_EQ(form, ParamForm::kJson);
  ReadParamFile((dir / "a.h").string(), &form);
  EXPECT_EQ(form, ParamForm::kHeader);
  EXPECT_EQ(ConstantName("laser_on_time_limit_s"), "kLaserOnTimeLimitS");
  EXPECT_THAT(ParamsToHeader(set, "x"),
              HasSubstr("inline constexpr float kLateralSpeedMmS = 96.0f;"));
}

TEST(ParamFiles, BadFilesNameTheProblem) {
  params::ParamSet set = params::Defaults();
  std::string json = ParamsToJson(set);
  const std::string key = "\"laser_on_time_limit_s\": 10";
  const auto pos = json.find(key);
  ASSERT_NE(pos, std::string::npos);
  json.replace(pos, key.size(), "\"laser_on_time_limit_s\": 45");
  try {
    ParamsFromJson(json, "p.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(
        e.what(),
        HasSubstr(
            "p.json: field laser_on_time_limit_s = 45 is out of range (expected [0.5, 30] s)"));
  }
  auto blob = ParamsToBlob(set);
  blob[12] ^= 0x10;
  try {
    ParamsFromBlob(blob, "p.bin");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("p.bin: CRC-32 mismatch"));
  }
  EXPECT_THROW(ParamsFromJson("{\"schema\": \"other\"}", "x.json"), InputError);
  EXPECT_THROW(ParamsFromHeader("namespace stemcut::params::tuned {}", "x.h"), InputError);
}

}  // namespace
}  // namespace stemcut::paramio
