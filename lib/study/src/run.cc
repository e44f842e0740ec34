#include "stemcut/core/json_input.h"
#include "stemcut/study/run.h"

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <set>

#include "stemcut/analysis/render.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/csv.h"
#include "stemcut/core/error.h"
#include "stemcut/core/number.h"
#include "stemcut/core/sha256.h"
#include "stemcut/core/vocabulary.h"
#include "stemcut/optimum/cp_data.h"
#include "stemcut/optimum/cp_report.h"
#include "stemcut/study/report.h"
#include "stemcut/trials/table_reader.h"
#include "stemcut/tune/param_files.h"
#include "stemcut/version.h"

namespace stemcut::study {
namespace {

namespace fs = std::filesystem;

// Runs in `dir` and returns to where it was, also on an exception.
class WorkingDirectory {
 public:
  explicit WorkingDirectory(const std::string& dir) : previous_(fs::current_path()) {
    if (!dir.empty()) fs::current_path(dir);
  }
  ~WorkingDirectory() {
    std::error_code ec;
    fs::current_path(previous_, ec);
  }
  WorkingDirectory(const WorkingDirectory&) = delete;
  WorkingDirectory& operator=(const WorkingDirectory&) = delete;

 private:
  fs::path previous_;
};

// A path relative to `base_dir` (the manifest's directory), in generic form.
std::string RelativeTo(const fs::path& path, const fs::path& base_dir) {
  return fs::relative(fs::absolute(path), fs::absolute(base_dir)).generic_string();
}

// A video named in `table`'s `video` column (written relative to the
// table's directory), as a path relative to the manifest.
std::string VideoPath(const std::string& table, const std::string& video) {
  return (fs::path(table).parent_path() / video).lexically_normal().generic_string();
}

// Videos named in the tables' `video` column, as paths relative to the manifest.
std::vector<std::string> VideosInTables(const std::map<std::string, CsvTable>& tables) {
  std::vector<std::string> refs;
  for (const auto& [table, csv] : tables) {
    const auto column = csv.Find(col::kVideo);
    if (!column) continue;
    for (const CsvRow& row : csv.rows) {
      const std::string& v = row.fields[*column];
      if (v.empty()) continue;
      const std::string p = VideoPath(table, v);
      std::error_code ec;
      if (!fs::exists(p, ec)) throw InputError(csv.Where(row, *column), "no such video: " + v);
      refs.push_back(p);
    }
  }
  return refs;
}

// Writes a copy of `table` (read as `csv`) with the times measured in its
// videos filled in where a row has a video and no time; returns the path
// read from then on.
std::string JoinTimes(const std::string& table, CsvTable csv,
                      const std::map<std::string, const video::VideoTiming*>& timings, const std::string& out_dir,
                      std::vector<std::string>* written) {
  const auto video_col = csv.Find(col::kVideo);
  if (!video_col) return table;
  const int experiment_col = csv.Require(col::kExperiment, "rows with a video need their experiment");
  auto column_of = [&](std::string_view name) {
    if (auto c = csv.Find(name)) return *c;
    csv.header.emplace_back(name);
    for (auto& row : csv.rows) row.fields.emplace_back();
    return static_cast<int>(csv.header.size()) - 1;
  };
  const int pierce_col = column_of(col::kPierceTime);
  const int cut_col = column_of(col::kCutTime);
  bool changed = false;
  for (CsvRow& row : csv.rows) {
    const std::string& v = row.fields[*video_col];
    if (v.empty()) continue;
    Experiment e;
    if (!FromString(row.fields[experiment_col], &e)) continue;  // the table reader reports it
    const bool pierce = MeasuresPierce(e);
    std::string& field = row.fields[pierce ? pierce_col : cut_col];
    if (!field.empty()) continue;  // a time typed in wins
    const video::VideoTiming& t = *timings.at(VideoPath(table, v));
    const std::optional<double> time = pierce ? t.pierce_time_s : t.cut_time_s;
    if (!time) {
      const video::EventKind k = pierce ? video::EventKind::kPierce : video::EventKind::kDetach;
      throw InputError(csv.Where(row, *video_col),
                       fmt::format("video {} gives no {} time: {}", v, pierce ? "pierce" : "cut",
                                   t.at(k).reason.empty() ? "no laser_on" : t.at(k).reason));
    }
    field = fmt::format("{:.6g}", *time);
    changed = true;
  }
  if (!changed) return table;
  std::string text = "# " + table + " with times measured in its videos by stemcut time\n";
  for (size_t i = 0; i < csv.header.size(); ++i) text += (i ? "," : "") + CsvEscape(csv.header[i]);
  text += "\n";
  for (const CsvRow& row : csv.rows) {
    for (size_t i = 0; i < row.fields.size(); ++i) text += (i ? "," : "") + CsvEscape(row.fields[i]);
    text += "\n";
  }
  const std::string out = (fs::path(out_dir) / "tables" / fs::path(table).filename()).generic_string();
  WriteFileAtomic(out, text);
  written->push_back(out);
  return out;
}

TrialSet Read(const std::vector<std::string>& tables) {
  ReadReport report;
  return ReadTrialTables(tables, &report);
}

}  // namespace

StudyResult RunStudy(const Manifest& manifest, const RunOptions& options) {
  StudyResult r;
  r.manifest = manifest;
  // Output overrides are given relative to where the run was started.
  const fs::path manifest_dir = manifest.dir.empty() ? fs::current_path() : fs::absolute(manifest.dir);
  if (!options.fits_dir.empty()) r.manifest.fits_dir = RelativeTo(options.fits_dir, manifest_dir);
  if (!options.reports_dir.empty()) r.manifest.reports_dir = RelativeTo(options.reports_dir, manifest_dir);
  std::string cache_dir = options.cache_dir.empty() ? "" : fs::absolute(options.cache_dir).string();
  WorkingDirectory here(manifest.dir);
  const Manifest& m = r.manifest;
  const int stages = 7;
  auto stage = [&](int k, const std::string& what) {
    if (options.progress) options.progress(k, stages, what);
  };

  // 1. Videos.
  stage(1, "timing videos");
  std::vector<std::string> all_tables = m.tables;
  for (const auto& f : m.fits) all_tables.insert(all_tables.end(), f.tables.begin(), f.tables.end());
  all_tables.insert(all_tables.end(), m.lateral_tables.begin(), m.lateral_tables.end());
  if (m.tune) all_tables.insert(all_tables.end(), m.tune->cut_tables.begin(), m.tune->cut_tables.end());
  std::sort(all_tables.begin(), all_tables.end());
  all_tables.erase(std::unique(all_tables.begin(), all_tables.end()), all_tables.end());
  std::map<std::string, CsvTable> csvs;  // each table read once, for its videos and the join
  for (const auto& t : all_tables) csvs.emplace(t, ReadCsvFile(t));
  std::vector<std::string> videos = m.video_files;
  for (const auto& path : VideosInTables(csvs)) videos.push_back(path);
  std::sort(videos.begin(), videos.end());
  videos.erase(std::unique(videos.begin(), videos.end()), videos.end());
  std::map<std::string, const video::VideoTiming*> timings;
  if (!videos.empty()) {
    video::BatchOptions batch;
    batch.timing = m.timing;
    batch.jobs = options.jobs;
    batch.cache_dir = cache_dir;
    r.videos = video::TimeVideos(videos, batch);
    for (const auto& o : r.videos) {
      if (!o.timing) throw InputError(o.error);
      timings[o.path] = &*o.timing;
    }
    const std::string out = (fs::path(m.fits_dir) / "timing.json").generic_string();
    WriteFileAtomic(out, DumpJson(video::BatchJson(r.videos, batch)) + "\n");
    r.written.push_back(out);
  }

  // 2. Join measured times to the tables.
  stage(2, "joining video times to the tables");
  std::map<std::string, std::string> read_as;
  for (const auto& t : all_tables) read_as[t] = JoinTimes(t, csvs.at(t), timings, m.fits_dir, &r.written);
  auto mapped = [&](const std::vector<std::string>& tables) {
    std::vector<std::string> out;
    for (const auto& t : tables) out.push_back(read_as.at(t));
    return out;
  };
  std::set<std::string> inputs(all_tables.begin(), all_tables.end());
  inputs.insert(videos.begin(), videos.end());
  if (m.tune) {
    inputs.insert(m.tune->optics);
    inputs.insert(m.tune->harvester);
  }
  for (const auto& path : inputs) r.inputs.emplace_back(path, ToHex(Sha256File(path)));

  // 3. Tabulate.
  stage(3, "tabulating");
  r.tables = mapped(m.tables);
  r.trials = Read(r.tables);
  r.tabulate = Tabulate(r.trials);

  // 4. Lateral speed.
  stage(4, "lateral-speed analysis");
  if (!m.lateral_tables.empty()) {
    LateralOptions lateral;
    lateral.alpha = m.lateral_alpha;
    r.lateral = AnalyzeLateral(Read(mapped(m.lateral_tables)), lateral);
  }

  // 5. Fits.
  stage(5, "fitting C_p(D)");
  for (const FitSpec& spec : m.fits) {
    FitRun run;
    run.spec = spec;
    run.tables = mapped(spec.tables);
    const TrialSet set = Read(run.tables);
    run.result = optimum::FitCp(optimum::CollectCpData(set, spec.data), spec.options);
    if (run.result.best.empty()) {
      throw InputError(InFile(m.path), "fit '" + spec.name + "': no model gave a usable fit");
    }
    run.output = (fs::path(m.fits_dir) / (spec.name + ".json")).generic_string();
    WriteFileAtomic(run.output, DumpJson(optimum::FitJson(run.result, spec.options, run.tables)) + "\n");
    r.written.push_back(run.output);
    r.fits.push_back(std::move(run));
  }

  // 6. Tune and export.
  stage(6, "tuning and exporting");
  if (m.tune) {
    tune::TuneOptions t;
    for (const auto& f : r.fits) {
      if (f.spec.name == m.tune->fit) t.fit_path = f.output;
    }
    t.optics_path = m.tune->optics;
    t.harvester_path = m.tune->harvester;
    t.cut_tables = mapped(m.tune->cut_tables);
    t.placement.objective = m.tune->objective;
    r.tune = tune::Tune(t);
    const std::string tuned = (fs::path(m.fits_dir) / "tuned.json").generic_string();
    WriteFileAtomic(tuned, DumpJson(tune::TuneJson(*r.tune)) + "\n");
    tune::WriteParamFiles(r.tune->params, m.fits_dir, "tuned.json");
    r.written.push_back(tuned);
    for (const char* f : {"params.bin", "params.json", "params.h"}) {
      r.written.push_back((fs::path(m.fits_dir) / f).generic_string());
    }
  }

  // 7. Report, and the effective configuration beside the outputs.
  stage(7, "writing the report");
  nlohmann::ordered_json run_json;
  run_json["schema"] = "stemcut.run/1";
  run_json["study"] = m.study;
  run_json["tool_version"] = kVersion;
  run_json["manifest"] = fs::path(m.path).filename().generic_string();
  nlohmann::ordered_json in = nlohmann::ordered_json::array();
  for (const auto& [path, digest] : r.inputs) in.push_back({{"path", path}, {"sha256", digest}});
  run_json["inputs"] = in;
  run_json["timing_settings"] = m.timing.ToJson();
  nlohmann::ordered_json fits = nlohmann::ordered_json::array();
  for (const auto& f : r.fits) {
    std::vector<std::string> experiments;
    for (Experiment e : f.spec.data.experiments) experiments.emplace_back(ToString(e));
    fits.push_back({{"name", f.spec.name}, {"tables", f.tables}, {"sessions", f.spec.data.sessions},
                    {"experiments", experiments}, {"model", f.spec.options.model},
                    {"joint", f.spec.options.joint}, {"loss", fit::ToString(f.spec.options.loss)},
                    {"bootstrap", f.spec.options.bootstrap}, {"seed", f.spec.options.seed}});
  }
  run_json["fits"] = fits;
  if (m.tune) {
    run_json["tune"] = {{"fit", m.tune->fit}, {"optics", m.tune->optics}, {"harvester", m.tune->harvester},
                        {"cut_tables", m.tune->cut_tables}, {"objective", tune::ToString(m.tune->objective)}};
  }
  const std::string run_path = (fs::path(m.fits_dir) / "run.json").generic_string();
  WriteFileAtomic(run_path, DumpJson(run_json) + "\n");
  r.written.push_back(run_path);
  for (const auto& f : WriteReport(r, m.reports_dir)) r.written.push_back(f);
  return r;
}

}  // namespace stemcut::study
