// `stemcut run`: manifests, the join of video times, and the reproducibility
// of the committed outputs of the shipped studies, byte for byte.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "run_json_keys.h"
#include "stemcut/study/run.h"
#include "test_util.h"

namespace stemcut::study {
namespace {

namespace fs = std::filesystem;
using namespace stemcut::testing;  // ScratchDir, ReadText, WriteText, ...

std::set<std::string> FilesUnder(const fs::path& dir) {
  std::set<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files.insert(fs::relative(e.path(), dir).generic_string());
  }
  return files;
}

// The outputs of `study` run under the scratch tree `root` (a copy of data/)
// against the committed fits/<study> and reports/<study>.
void ExpectCommittedFiles(const fs::path& root, const std::string& study) {
  for (const char* kind : {"fits", "reports"}) {
    const fs::path committed = SourcePath(std::string(kind) + "/" + study);
    const fs::path fresh = root / kind / study;
    const auto want = FilesUnder(committed), got = FilesUnder(fresh);
    EXPECT_EQ(want, got) << kind << "/" << study
                         << ": the run writes other files than are committed";
    for (const auto& f : want) {
      if (!got.count(f)) continue;
      EXPECT_TRUE(ReadText(committed / f) == ReadText(fresh / f))
          << kind << "/" << study << "/" << f
          << " differs from a fresh run (rerun scripts/main.sh and commit)";
    }
  }
}

// A copy of the repository's data/ in a scratch tree, run there, compared
// with the committed fits/<study> and reports/<study>.
void ExpectReproduces(const std::string& study) {
  const fs::path root = ScratchDir("reproduce_" + study);
  fs::copy(SourcePath("data"), root / "data", fs::copy_options::recursive);
  const Manifest manifest = ReadManifest((root / "data/studies" / study / "study.yaml").string());
  RunOptions options;  // no cache: every video decoded
  const StudyResult result = RunStudy(manifest, options);
  EXPECT_FALSE(result.written.empty());
  ExpectCommittedFiles(root, study);
}

TEST(Reproducibility, PaperStudyGivesTheCommittedFilesByteForByte) {
  ExpectReproduces("paper");
}

TEST(Reproducibility, SyntheticStudyGivesTheCommittedFilesByteForByte) {
  ExpectReproduces("synthetic");
}

// Through the timing cache: a first run fills it, a second reads every
// video's timing from it (decoding none), and both give the committed files.
TEST(Reproducibility, SyntheticStudyFromTheTimingCacheGivesTheCommittedFiles) {
  const fs::path root = ScratchDir("reproduce_cached");
  fs::copy(SourcePath("data"), root / "data", fs::copy_options::recursive);
  const Manifest manifest = ReadManifest((root / "data/studies/synthetic/study.yaml").string());
  RunOptions options;
  options.cache_dir = (root / "cache").string();
  const StudyResult first = RunStudy(manifest, options);
  ASSERT_FALSE(fs::is_empty(root / "cache")) << "the first run filled the cache";
  for (const auto& v : first.videos) EXPECT_FALSE(v.from_cache) << v.path;
  const StudyResult second = RunStudy(manifest, options);
  ASSERT_FALSE(second.videos.empty());
  for (const auto& v : second.videos) EXPECT_TRUE(v.from_cache) << v.path << " was decoded again";
  ExpectCommittedFiles(root, "synthetic");
}

// Two studies at once in one process, each on its own thread, against the
// files two separate `stemcut run` processes committed: no state is shared
// between runs (no working directory, no globals), so they must be the same.
TEST(Reproducibility, TwoStudiesOnTwoThreadsGiveWhatTwoProcessesGave) {
  const fs::path root = ScratchDir("reproduce_concurrent");
  fs::copy(SourcePath("data"), root / "data", fs::copy_options::recursive);
  std::string errors[2];
  const std::string studies[2] = {"paper", "synthetic"};
  std::vector<std::thread> threads;
  for (int i = 0; i < 2; ++i) {
    threads.emplace_back([&, i] {
      try {
        RunStudy(ReadManifest((root / "data/studies" / studies[i] / "study.yaml").string()),
                 RunOptions{});
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(errors[i], "") << studies[i];
    ExpectCommittedFiles(root, studies[i]);
  }
}

// Every key of the manifest's table is in the effective configuration a run
// writes beside its outputs (the localize keys: LocalizeStage's test). The
// paper study, given a sequence frame rate, and the synthetic one, given a
// trial and a video to leave out, hold every other key between them.
TEST(RunJson, EveryManifestKeyIsRecorded) {
  const fs::path root = ScratchDir("run_json_keys");
  fs::copy(SourcePath("data"), root / "data", fs::copy_options::recursive);
  const fs::path paper = root / "data/studies/paper/study.yaml";
  WriteText(paper, ReadText(paper) + "videos:\n  frame_rate: 1000\n");
  const fs::path synthetic = root / "data/studies/synthetic/study.yaml";
  WriteText(synthetic, ReadText(synthetic) +
                           "checks:\n  exclude:\n    - {trial: p0001, reason: a test}\n"
                           "    - {video: ../../videos/trial03_cut_120fps.mp4, reason: a test}\n");
  for (const fs::path& manifest : {paper, synthetic})
    RunStudy(ReadManifest(manifest.string()), RunOptions{});
  const nlohmann::json records[] = {
      nlohmann::json::parse(ReadText(root / "fits/paper/run.json")),
      nlohmann::json::parse(ReadText(root / "fits/synthetic/run.json"))};
  for (const ManifestKey& k : kManifestKeys) {
    if (k.section == "localize" || k.key == "localize") continue;
    const std::string at = stemcut::testing::RunJsonPointer(k);
    EXPECT_TRUE(stemcut::testing::RunJsonHolds(records[0], at) ||
                stemcut::testing::RunJsonHolds(records[1], at))
        << k.section << "." << k.key << " is not in run.json at " << at;
  }
  // ... and every row of the timing settings' table, with its value.
  for (const video::TimingSettingInfo& s : video::kTimingSettings) {
    EXPECT_EQ(records[1]["timing_settings"].value(std::string(s.key), -1.0), s.default_value)
        << s.key;
  }
  EXPECT_EQ(records[0]["timing_settings"]["sequence_fps"], 1000.0);
  EXPECT_EQ(records[0]["lateral"]["tables"][0], "../../paper/table1_lateral_speed.csv");
}

TEST(RunStudy, VideoTimesFillTheRowsThatNameAVideo) {
  const fs::path root = ScratchDir("run_join");
  fs::copy(SourcePath("data"), root / "data", fs::copy_options::recursive);
  const StudyResult r =
      RunStudy(ReadManifest((root / "data/studies/synthetic/study.yaml").string()), {});
  ASSERT_EQ(r.videos.size(), 4u);
  const video::VideoTiming* pierce = nullptr;
  for (const auto& v : r.videos) {
    if (v.path.find("trial01") != std::string::npos) pierce = &*v.timing;
  }
  ASSERT_TRUE(pierce && pierce->pierce_time_s);
  bool found = false;
  for (const Trial& t : r.trials.trials) {
    if (t.trial_id != "v0001") continue;
    found = true;
    ASSERT_TRUE(t.pierce_time_s);
    EXPECT_NEAR(*t.pierce_time_s, *pierce->pierce_time_s, 1e-5);
  }
  EXPECT_TRUE(found);
  // The report shows the optimum and the robust placement.
  const std::string html = ReadText(root / "reports/synthetic/index.html");
  EXPECT_NE(html.find("Optimum spot diameter"), std::string::npos);
  EXPECT_NE(html.find("robust"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  // The page's per-setting tables are compact, the full ones linked as CSV
  // beside it: the 0.4 mm setting's mean C_p and its interval on the page
  // are the full table's mean and bounds.
  const std::string md = ReadText(root / "reports/synthetic/report.md");
  EXPECT_NE(
      md.find("| session | spot_diameter_mm | n | φ_s (mm) | t_p (s) | v_p (mm/s) | C_p (mm²/s) |"),
      std::string::npos);
  const std::string full = ReadText(root / "reports/synthetic/tables/spot_coarse.csv");
  EXPECT_NE(full.find("pierce_constant_mm2_s_ci95_lo"), std::string::npos);
  EXPECT_NE(md.find("[the full table: tables/spot_coarse.csv](tables/spot_coarse.csv)"),
            std::string::npos);
  for (const TabulateRow& row : r.tabulate.rows) {
    if (row.experiment != Experiment::kSpotCoarse || row.spot_diameter_mm != 0.4) continue;
    const auto& cp = row.stats[Index(Quantity::kPierceConstant)];
    ASSERT_TRUE(cp && cp->ci95_lo && cp->ci95_hi);
    const std::string cell =
        fmt::format("{:.4g} [{:.4g}, {:.4g}]", cp->mean, *cp->ci95_lo, *cp->ci95_hi);
    EXPECT_NE(md.find("| synthetic | 0.4 | 4 |"), std::string::npos);
    EXPECT_NE(md.find(cell + " |\n"), std::string::npos) << cell;
  }
}

TEST(Manifest, ErrorsNameFileLineAndKey) {
  const fs::path dir = ScratchDir("manifest_errors");
  WriteText(dir / "t.csv",
            "trial_id,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\nt1,spot_fine,0.5,"
            "2.2,1\n");
  const std::string base = "study: s\ntables: [t.csv]\nfits:\n  - name: f\n    tables: [t.csv]\n";
  const std::string outputs = "outputs: {fits: out/fits, reports: out/reports}\n";
  auto message = [&](const std::string& name, const std::string& text) {
    const std::string path = WriteText(dir / name, text);
    return InputErrorMessage([&] { ReadManifest(path); });
  };
  EXPECT_EQ(message("typo.yaml", base + outputs + "tabels: [t.csv]\n")
                .find((dir / "typo.yaml").string() + ":7 (tabels): unknown key"),
            0u);
  EXPECT_NE(message("missing.yaml", "study: s\ntables: [nope.csv]\nfits: []\n" + outputs)
                .find(":2 (tables): 'tables': no such file: nope.csv"),
            std::string::npos);
  EXPECT_NE(message("tune.yaml",
                    base + outputs +
                        "tune: {fit: g, optics: t.csv, harvester: t.csv, cut_tables: [t.csv]}\n")
                .find("no fit named 'g'"),
            std::string::npos);
  EXPECT_NE(message("name.yaml", "study: Bad Name\n" + base.substr(9) + outputs)
                .find("study name must match"),
            std::string::npos);
  EXPECT_NE(message("loss.yaml", base + "    loss: l2\n" + outputs)
                .find("loss must be none, huber or cauchy"),
            std::string::npos);
  EXPECT_NE(message("exp.yaml", base + "    experiments: [harvest]\n" + outputs)
                .find("not a pierce experiment"),
            std::string::npos);
  const Manifest kept =
      ReadManifest(WriteText(dir / "kept.yaml", base + "    sessions: [a, b]\n" + outputs));
  EXPECT_EQ(kept.fits[0].data.sessions, (std::vector<std::string>{"a", "b"}));
  const std::string ok = WriteText(dir / "ok.yaml", base + outputs);
  const Manifest m = ReadManifest(ok);
  EXPECT_EQ(m.study, "s");
  EXPECT_EQ(m.fits[0].options.model, "auto");
  EXPECT_EQ(m.fits_dir, "out/fits");
}

}  // namespace
}  // namespace stemcut::study
