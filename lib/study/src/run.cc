#include "stemcut/study/run.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>

#include "staging.h"
#include "stemcut/analysis/render.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/csv.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"
#include "stemcut/core/number.h"
#include "stemcut/core/sha256.h"
#include "stemcut/core/vocabulary.h"
#include "stemcut/localize/sim_scene.h"
#include "stemcut/localize/targets.h"
#include "stemcut/optimum/cp_data.h"
#include "stemcut/optimum/cp_report.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/study/report.h"
#include "stemcut/trials/table_reader.h"
#include "stemcut/version.h"
#include "stemcut/video/checks.h"
#include "stemcut/video/sequence.h"

namespace stemcut::study {
namespace {

namespace fs = std::filesystem;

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
class StudyPaths;
std::vector<std::string> VideosInTables(const std::map<std::string, CsvTable>& tables,
                                        const StudyPaths& paths);

std::vector<std::string> VideosInTablesImpl(
    const std::map<std::string, CsvTable>& tables,
    const std::function<std::string(const std::string&)>& io) {
  std::vector<std::string> refs;
  for (const auto& [table, csv] : tables) {
    const auto column = csv.Find(col::kVideo);
    if (!column) continue;
    for (const CsvRow& row : csv.rows) {
      const std::string& v = row.fields[*column];
      if (v.empty()) continue;
      std::string p = VideoPath(table, v);
      std::error_code ec;
      if (!fs::exists(io(p), ec)) {
        // Trial k of a recording split into trials (docs/timing.md):
        // recording.mp4#k.
        std::string file;
        int k = 0;
        if (!video::ParseTrialName(v, &file, &k) || k < 1)
          throw InputError(csv.Where(row, *column), "no such video: " + v);
        if (!fs::exists(io(VideoPath(table, file)), ec)) {
          throw InputError(csv.Where(row, *column),
                           fmt::format("no such recording: {} (for its trial {})", file, v));
        }
        p = VideoPath(table, file) + "#" + std::to_string(k);
      }
      refs.push_back(p);
    }
  }
  return refs;
}

// `csv` (the table `table`) with the times measured in its videos filled in
// where a row has a video and no time of its own. Rows keep their lines, so
// a problem found later is reported at the user's file and line. Returns
// whether anything was filled in.
bool JoinTimes(const std::string& table, CsvTable* csv,
               const std::map<std::string, const video::VideoTiming*>& timings,
               const std::set<std::string>& excluded_videos,
               const std::map<std::string, int>& recording_trials) {
  const auto video_col = csv->Find(col::kVideo);
  if (!video_col) return false;
  const int experiment_col =
      csv->Require(col::kExperiment, "rows with a video need their experiment");
  auto column_of = [&](std::string_view name) {
    if (auto c = csv->Find(name)) return *c;
    csv->header.emplace_back(name);
    for (auto& row : csv->rows) row.fields.emplace_back();
    return static_cast<int>(csv->header.size()) - 1;
  };
  const int pierce_col = column_of(col::kPierceTime);
  const int cut_col = column_of(col::kCutTime);
  bool changed = false;
  for (CsvRow& row : csv->rows) {
    const std::string& v = row.fields[*video_col];
    if (v.empty()) continue;
    Experiment e;
    if (!FromString(row.fields[experiment_col], &e)) continue;  // the table reader reports it
    const bool pierce = MeasuresPierce(e);
    std::string& field = row.fields[pierce ? pierce_col : cut_col];
    if (!field.empty()) continue;  // a time typed in wins
    const std::string name = VideoPath(table, v);
    const auto timed = timings.find(name);
    if (timed == timings.end() && !excluded_videos.count(name)) {
      // Only a trial of a recording can be missing: the recording was split
      // into fewer trials than the table names.
      std::string file;
      int k = 0;
      video::ParseTrialName(name, &file, &k);
      const auto found = recording_trials.find(file);
      const int trials = found == recording_trials.end() ? 0 : found->second;
      throw InputError(csv->Where(row, *video_col),
                       fmt::format("no trial {} in the recording {}: it was split into {} trial{}",
                                   k, file, trials, trials == 1 ? "" : "s"));
    }
    if (timed == timings.end()) continue;  // an excluded video: its trials are left out
    const video::VideoTiming& t = *timed->second;
    const std::optional<double> time = pierce ? t.pierce_time_s : t.cut_time_s;
    if (!time) {
      const video::EventKind k = pierce ? video::EventKind::kPierce : video::EventKind::kDetach;
      throw InputError(csv->Where(row, *video_col),
                       fmt::format("video {} gives no {} time: {}", v, pierce ? "pierce" : "cut",
                                   t.at(k).reason.empty() ? "no laser_on" : t.at(k).reason));
    }
    field = fmt::format("{:.6g}", *time);
    changed = true;
  }
  return changed;
}

// `path` (named relative to the manifest directory `base`, as the manifest
// names it) as seen from the folder of `output` (named the same way): every
// path an output records is valid from where that output is, so it can be
// opened from there whichever folder the run was started in.
std::string FromFolderOf(const std::string& base, const std::string& output,
                         const std::string& path) {
  const fs::path from = fs::absolute(fs::path(base) / output).lexically_normal().parent_path();
  const fs::path to = fs::absolute(fs::path(base) / path).lexically_normal();
  const fs::path rel = to.lexically_relative(from);
  return (rel.empty() ? to : rel).generic_string();
}

// The joined table as written for the record: a plain CSV (run.json says
// where it came from), whose video column names each video as seen from the
// joined table's own folder, so the table can be read, or run, from there.
// `table` and `out` are named relative to the manifest directory `base`.
std::string JoinedTableText(const std::string& base, const std::string& table,
                            const std::string& out, const CsvTable& csv) {
  const auto video_col = csv.Find(col::kVideo);
  std::string text;
  for (size_t i = 0; i < csv.header.size(); ++i) text += (i ? "," : "") + CsvEscape(csv.header[i]);
  text += "\n";
  for (const CsvRow& row : csv.rows) {
    for (size_t i = 0; i < row.fields.size(); ++i) {
      std::string field = row.fields[i];
      if (video_col && static_cast<int>(i) == *video_col && !field.empty()) {
        field = FromFolderOf(base, out, VideoPath(table, field));
      }
      text += (i ? "," : "") + CsvEscape(field);
    }
    text += "\n";
  }
  return text;
}

// Where a study's files are: the names its outputs record (relative to the
// manifest, as in the manifest) and the paths the process reads and writes
// (the manifest's directory joined on, the output directories swapped for
// their staging directories). The working directory is never changed.
class StudyPaths {
 public:
  StudyPaths(const Manifest& m, const std::string& fits_io, const std::string& reports_io)
      : base_(m.dir),
        fits_(Normal(m.fits_dir)),
        reports_(Normal(m.reports_dir)),
        fits_io_(fits_io),
        reports_io_(reports_io) {}

  // The path to open for a file the outputs name `recorded`.
  std::string Io(const std::string& recorded) const {
    const std::string n = Normal(recorded);
    if (const auto rest = Under(n, fits_)) return Join(fits_io_, *rest);
    if (const auto rest = Under(n, reports_)) return Join(reports_io_, *rest);
    if (fs::path(n).is_absolute() || base_.empty()) return n;
    return (fs::path(base_) / n).lexically_normal().generic_string();
  }

 private:
  static std::string Normal(const std::string& p) {
    return fs::path(p).lexically_normal().generic_string();
  }
  static std::optional<std::string> Under(const std::string& path, const std::string& dir) {
    if (path == dir) return std::string();
    if (path.size() > dir.size() && path.compare(0, dir.size(), dir) == 0 &&
        path[dir.size()] == '/') {
      return path.substr(dir.size() + 1);
    }
    return std::nullopt;
  }
  static std::string Join(const std::string& dir, const std::string& rest) {
    return rest.empty() ? dir : (fs::path(dir) / rest).generic_string();
  }

  std::string base_, fits_, reports_, fits_io_, reports_io_;
};

std::vector<std::string> VideosInTables(const std::map<std::string, CsvTable>& tables,
                                        const StudyPaths& paths) {
  return VideosInTablesImpl(tables, [&](const std::string& p) { return paths.Io(p); });
}

}  // namespace

namespace {
StudyResult RunStudyIn(const Manifest& manifest, const RunOptions& options);
}  // namespace

StudyResult RunStudy(const Manifest& manifest, const RunOptions& options) {
  try {
    return RunStudyIn(manifest, options);
  } catch (const InputError& e) {
    // Files are named relative to the manifest inside the run; a message
    // names them as the user can open them from where the run was started.
    const SourceLocation& w = e.where();
    if (w.file.empty() || fs::path(w.file).is_absolute() || manifest.dir.empty()) throw;
    const std::string opened =
        (fs::path(manifest.dir) / w.file).lexically_normal().generic_string();
    std::error_code ec;
    if (!fs::exists(opened, ec) || (fs::exists(w.file, ec) && fs::equivalent(w.file, opened, ec)))
      throw;
    throw InputError({opened, w.line, w.column, w.column_name}, e.message());
  }
}

namespace {

StudyResult RunStudyIn(const Manifest& manifest, const RunOptions& options) {
  StudyResult r;
  r.manifest = manifest;
  // Output overrides are given relative to where the run was started.
  const fs::path manifest_dir =
      manifest.dir.empty() ? fs::current_path() : fs::absolute(manifest.dir);
  if (!options.fits_dir.empty()) r.manifest.fits_dir = RelativeTo(options.fits_dir, manifest_dir);
  if (!options.reports_dir.empty())
    r.manifest.reports_dir = RelativeTo(options.reports_dir, manifest_dir);
  const Manifest& m = r.manifest;
  const StudyPaths unstaged(m, "", "");
  auto final_dir = [&](const std::string& recorded) {
    return (manifest.dir.empty() ? fs::path(recorded) : fs::path(manifest.dir) / recorded)
        .lexically_normal()
        .string();
  };
  const std::string fits_final = final_dir(m.fits_dir), reports_final = final_dir(m.reports_dir);
  {
    const std::string a = fs::weakly_canonical(fits_final).string() + "/";
    const std::string b = fs::weakly_canonical(reports_final).string() + "/";
    if (a.rfind(b, 0) == 0 || b.rfind(a, 0) == 0) {
      throw InputError(InFile(m.path),
                       "outputs.fits and outputs.reports must be two separate directories, neither "
                       "inside the other (" +
                           m.fits_dir + ", " + m.reports_dir + ")");
    }
  }
  // Everything is written into staging directories and put in place at the
  // end, so a run stopped at any point leaves the previous outputs whole.
  StagedOutputs staged({fits_final, reports_final});
  const StudyPaths paths(m, staged.staging(0), staged.staging(1));
  auto io = [&](const std::string& recorded) { return paths.Io(recorded); };
  const std::string cache_dir =
      options.cache_dir.empty() ? "" : fs::absolute(options.cache_dir).string();
  const int stages = m.localize ? 8 : 7;
  auto stage = [&](int k, const std::string& what) {
    if (options.progress) options.progress(k, stages, what);
  };

  // 1. Videos.
  stage(1, "timing videos");
  std::vector<std::string> all_tables = m.tables;
  for (const auto& f : m.fits)
    all_tables.insert(all_tables.end(), f.tables.begin(), f.tables.end());
  all_tables.insert(all_tables.end(), m.lateral_tables.begin(), m.lateral_tables.end());
  if (m.tune)
    all_tables.insert(all_tables.end(), m.tune->cut_tables.begin(), m.tune->cut_tables.end());
  std::sort(all_tables.begin(), all_tables.end());
  all_tables.erase(std::unique(all_tables.begin(), all_tables.end()), all_tables.end());
  std::map<std::string, CsvTable> csvs;  // each table read once, for its videos and the join
  for (const auto& t : all_tables) {
    CsvTable csv = ReadCsvFile(io(t));
    csv.path = t;  // outputs name it as the manifest does (and messages are mapped back, below)
    csvs.emplace(t, std::move(csv));
  }
  std::vector<std::string> videos = m.video_files;
  for (const auto& path : VideosInTables(csvs, unstaged)) videos.push_back(path);
  std::sort(videos.begin(), videos.end());
  videos.erase(std::unique(videos.begin(), videos.end()), videos.end());
  // A table's video may be trial k of a recording, recording.mp4#k (a name
  // that is not a file): the recording is split into trials, and the trials
  // the study names are kept. A recording is named by its trials only.
  std::map<std::string, std::string> recording_of;  // each trial's recording
  std::set<std::string> recordings;
  for (const auto& v : videos) {
    std::string file;
    int k = 0;
    std::error_code ec;
    if (video::ParseTrialName(v, &file, &k) && !fs::exists(io(v), ec)) {
      recording_of.emplace(v, file);
      recordings.insert(file);
    }
  }
  const auto trial_of = [&](const std::string& name, std::string* file) {
    const auto it = recording_of.find(name);
    if (it == recording_of.end()) return false;
    *file = it->second;
    return true;
  };
  for (const auto& file : recordings) {
    if (std::binary_search(videos.begin(), videos.end(), file)) {
      throw InputError(InFile(m.path),
                       fmt::format("{} is named both as a video and by its trials ({}#k): a "
                                   "recording is split into trials, so name each trial",
                                   file, file));
    }
  }
  // Exclusions: each must name something of the study, so a typo is not a
  // silent no-op. Excluding a recording excludes each of its trials.
  std::set<std::string> excluded_videos, excluded_trials, matched_trials;
  for (const Exclusion& x : m.exclusions) {
    if (!x.video.empty()) {
      if (recordings.count(x.video)) {
        for (const auto& v : videos) {
          if (std::string file; trial_of(v, &file) && file == x.video) excluded_videos.insert(v);
        }
        continue;
      }
      if (!std::binary_search(videos.begin(), videos.end(), x.video)) {
        throw InputError(x.where, "checks.exclude: no video '" + x.video + "' in the study");
      }
      excluded_videos.insert(x.video);
    } else {
      excluded_trials.insert(x.trial);
    }
  }
  std::erase_if(videos, [&](const std::string& v) { return excluded_videos.count(v) > 0; });
  // What is timed: the videos, and each recording once for all its trials.
  std::vector<std::string> timed_files;
  for (const auto& v : videos) {
    std::string file;
    timed_files.push_back(trial_of(v, &file) ? file : v);
  }
  std::sort(timed_files.begin(), timed_files.end());
  timed_files.erase(std::unique(timed_files.begin(), timed_files.end()), timed_files.end());
  auto strict_stop = [&](const char* after) {
    if (!(options.strict || m.strict) || r.flags.empty()) return;
    throw InputError(
        InFile(m.path),
        fmt::format("strict: {} data flag{} after {}, the first: {}; exclude the item with a "
                    "reason under checks.exclude, or run without strict",
                    r.flags.size(), r.flags.size() == 1 ? "" : "s", after, r.flags.front().Text()));
  };
  std::map<std::string, const video::VideoTiming*> timings;
  std::map<std::string, int> recording_trials;  // trials each recording was split into
  if (!videos.empty()) {
    video::BatchOptions batch;
    batch.timing = m.timing;
    batch.features.sequence_fps = m.sequence_fps;
    batch.jobs = options.jobs;
    batch.cache_dir = cache_dir;
    // Regions of single videos and corrections by hand name videos of the
    // study, as the manifest and the tables do: a correction names a trial
    // of a recording, regions the whole recording.
    auto study_video = [&](const std::string& name, const SourceLocation& where, const char* what,
                           bool trial_or_video) {
      const std::string v = fs::path(name).lexically_normal().generic_string();
      std::string file;
      const bool trial = trial_of(v, &file);
      const bool recording = !trial && recordings.count(v) > 0;
      if (trial && !trial_or_video) {
        throw InputError(
            where, fmt::format("{}: '{}' is a trial; name its recording, {}", what, name, file));
      }
      if (recording && trial_or_video) {
        throw InputError(where, fmt::format("{}: '{}' is split into trials; name the trial, {}#k",
                                            what, name, name));
      }
      if (!std::binary_search(videos.begin(), videos.end(), v) &&
          !(recording && std::binary_search(timed_files.begin(), timed_files.end(), v))) {
        throw InputError(
            where, fmt::format("{}: no video '{}' in the study (or it is excluded)", what, name));
      }
      return trial ? io(file) + v.substr(file.size()) : io(v);
    };
    for (const auto& [video, rois] : m.video_regions) {
      batch.regions[study_video(video, InFile(m.path), "videos.regions", false)] = rois;
    }
    if (!m.corrections.empty()) {
      batch.corrections = video::ReadCorrections(io(m.corrections));
      for (auto& c : batch.corrections) {
        c.where.file = m.corrections;
        c.video = study_video(c.video, c.where, "correction", true);
      }
    }
    std::vector<std::string> video_io;
    for (const auto& f : timed_files) {
      video_io.push_back(io(f));
      if (recordings.count(f)) batch.split_recordings.insert(video_io.back());
    }
    r.videos = video::TimeVideos(video_io, batch);
    for (video::VideoOutcome& o : r.videos) {
      if (!o.timing) throw InputError(o.error);
      const std::string& file = timed_files[static_cast<size_t>(o.input_index)];
      o.timing->path = file;  // named in the outputs as in the study
      o.path = video::TimingName(*o.timing);
      r.video_files[o.path] = video_io[static_cast<size_t>(o.input_index)];
      if (o.timing->trial) ++recording_trials[file];
    }
    // A recording's trials that no table names are left out, and said so.
    std::map<std::string, std::vector<int>> unnamed;
    std::erase_if(r.videos, [&](const video::VideoOutcome& o) {
      if (!o.timing->trial || std::binary_search(videos.begin(), videos.end(), o.path))
        return false;
      if (!excluded_videos.count(o.path)) unnamed[o.timing->path].push_back(o.timing->trial->index);
      return true;
    });
    for (const auto& [file, trials] : unnamed) {
      r.warnings.push_back(fmt::format("{}: trial{} {} named by no table, left out", file,
                                       trials.size() == 1 ? "" : "s", fmt::join(trials, ", ")));
    }
    for (video::VideoOutcome& o : r.videos) {
      if (!o.warning.empty()) r.warnings.push_back(o.path + ": " + o.warning);
      timings[o.path] = &*o.timing;
    }
    const std::string out = (fs::path(m.fits_dir) / "timing.json").generic_string();
    WriteFileAtomic(io(out), DumpJson(video::BatchJson(r.videos, batch)) + "\n");
    r.written.push_back(out);
    std::vector<const video::VideoTiming*> timed;
    for (const auto& o : r.videos) timed.push_back(&*o.timing);
    r.flags = video::CheckTimings(timed);
    strict_stop("timing the videos");
  }

  // 2. Join measured times to the tables: in memory, so later errors name the
  // user's file; the joined table is written beside the fits for the record.
  stage(2, "joining video times to the tables");
  std::map<std::string, std::string> read_as;  // table → the name the outputs give the table read
  for (const auto& t : all_tables) {
    read_as[t] = t;
    if (!JoinTimes(t, &csvs.at(t), timings, excluded_videos, recording_trials)) continue;
    const std::string out =
        (fs::path(m.fits_dir) / "tables" / fs::path(t).filename()).generic_string();
    WriteFileAtomic(io(out), JoinedTableText(m.dir, t, out, csvs.at(t)));
    r.written.push_back(out);
    read_as[t] = out;
  }
  // Exclusions, once for every stage: the rows of excluded trials, and of
  // excluded videos (which were not timed), leave the tables read below.
  // Rows keep their line numbers.
  if (!m.exclusions.empty()) {
    for (auto& [t, csv] : csvs) {
      const auto id_col = csv.Find(col::kTrialId), video_col = csv.Find(col::kVideo);
      std::erase_if(csv.rows, [&, &table = t](const CsvRow& row) {
        if (id_col && excluded_trials.count(row.fields[*id_col])) {
          matched_trials.insert(row.fields[*id_col]);
          return true;
        }
        return video_col && !row.fields[*video_col].empty() &&
               excluded_videos.count(VideoPath(table, row.fields[*video_col])) > 0;
      });
    }
  }
  auto mapped = [&](const std::vector<std::string>& tables) {
    std::vector<std::string> out;
    for (const auto& t : tables) out.push_back(read_as.at(t));
    return out;
  };
  auto read = [&](const std::vector<std::string>& tables) {
    TrialSet set;
    ReadReport report;
    for (const auto& t : tables) AppendTable(csvs.at(t), &set, &report);
    for (const auto& w : report.warnings) r.warnings.push_back(w);
    return set;
  };
  auto add_flags = [&](const std::vector<DataFlag>& flags) {
    for (const DataFlag& f : flags) {
      const bool known = std::any_of(r.flags.begin(), r.flags.end(), [&](const DataFlag& g) {
        return g.check == f.check && g.item == f.item;
      });
      if (!known) r.flags.push_back(f);
    }
  };
  std::set<std::string> inputs(all_tables.begin(), all_tables.end());
  inputs.insert(timed_files.begin(), timed_files.end());
  if (!m.corrections.empty()) inputs.insert(m.corrections);
  if (m.tune) {
    inputs.insert(m.tune->optics);
    inputs.insert(m.tune->harvester);
  }
  if (m.localize) {
    for (const auto& camera : m.localize->cameras) {
      for (const auto& f : localize::CameraFiles(camera, io(camera))) inputs.insert(f);
    }
    for (const std::string* f : {&m.localize->rig, &m.localize->config, &m.localize->params,
                                 &m.localize->scene_template}) {
      if (!f->empty()) inputs.insert(*f);
    }
  }
  for (const auto& path : inputs) {
    const bool sequence =
        std::find(timed_files.begin(), timed_files.end(), path) != timed_files.end() &&
        video::IsImageSequencePath(io(path));
    r.inputs.emplace_back(path,
                          sequence ? video::InputDigest(io(path)) : ToHex(Sha256File(io(path))));
  }

  // 3. Tabulate.
  stage(3, "tabulating");
  r.tables = mapped(m.tables);
  r.trials = read(m.tables);
  r.tabulate = Tabulate(r.trials);

  // 4. Lateral speed.
  stage(4, "lateral-speed analysis");
  if (!m.lateral_tables.empty()) {
    LateralOptions lateral;
    lateral.alpha = m.lateral_alpha;
    r.lateral = AnalyzeLateral(read(m.lateral_tables), lateral);
  }

  // 5. Fits.
  stage(5, "fitting C_p(D)");
  for (const FitSpec& spec : m.fits) {
    FitRun run;
    run.spec = spec;
    run.tables = mapped(spec.tables);
    const TrialSet set = read(spec.tables);
    run.result = optimum::FitCp(optimum::CollectCpData(set, spec.data), spec.options);
    if (!run.result.TopRanked()) {
      throw InputError(InFile(m.path), "fit '" + spec.name + "': no model gave a usable fit");
    }
    if (run.result.best.empty()) {
      r.warnings.push_back("fit '" + spec.name + "': " + run.result.no_optimum_reason);
    }
    add_flags(run.result.flags);
    run.output = (fs::path(m.fits_dir) / (spec.name + ".json")).generic_string();
    std::vector<std::string> fit_inputs;  // as seen from the fit's file
    for (const auto& t : run.tables) fit_inputs.push_back(FromFolderOf(m.dir, run.output, t));
    WriteFileAtomic(io(run.output),
                    DumpJson(optimum::FitJson(run.result, spec.options, fit_inputs)) + "\n");
    r.written.push_back(run.output);
    r.fits.push_back(std::move(run));
  }

  strict_stop("fitting");

  // 6. Tune and export.
  stage(6, "tuning and exporting");
  if (m.tune) {
    tune::TuneOptions t;
    const std::string tuned = (fs::path(m.fits_dir) / "tuned.json").generic_string();
    auto recorded = [&](const std::string& path) { return FromFolderOf(m.dir, tuned, path); };
    for (const auto& f : r.fits) {
      if (f.spec.name != m.tune->fit) continue;
      if (f.result.best.empty()) {
        throw InputError(InFile(m.path), "tune: fit '" + f.spec.name +
                                             "' gives no optimum to place the lens from (" +
                                             f.result.no_optimum_reason + ")");
      }
      t.fit_path = io(f.output);
      t.recorded_names[io(f.output)] = recorded(f.output);
    }
    t.optics_path = io(m.tune->optics);
    t.harvester_path = io(m.tune->harvester);
    t.recorded_names[t.optics_path] = recorded(m.tune->optics);
    t.recorded_names[t.harvester_path] = recorded(m.tune->harvester);
    for (const auto& c : mapped(m.tune->cut_tables)) {
      t.cut_tables.push_back(io(c));
      t.recorded_names[io(c)] = recorded(c);
    }
    t.cut_trials = read(m.tune->cut_tables);
    t.placement.objective = m.tune->objective;
    r.tune = tune::Tune(t);
    if (!r.flags.empty()) {
      r.warnings.push_back(fmt::format(
          "tune: the parameter set is tuned from data with {} data flag{} (listed first in the "
          "report); resolve or exclude the flagged items before pushing it",
          r.flags.size(), r.flags.size() == 1 ? "" : "s"));
    }
    WriteFileAtomic(io(tuned), DumpJson(tune::TuneJson(*r.tune)) + "\n");
    paramio::WriteParamFiles(r.tune->params, io(m.fits_dir), "tuned.json");
    r.written.push_back(tuned);
    for (const char* f : {"params.bin", "params.json", "params.h"}) {
      r.written.push_back((fs::path(m.fits_dir) / f).generic_string());
    }
  }

  // 7. Localize the fruit: targets for the controller, and a sim scene.
  if (m.localize) {
    stage(7, "localizing fruit");
    LocalizeRun run;
    run.spec = *m.localize;
    const localize::Rig rig = localize::ReadRig(io(run.spec.rig));
    const localize::LocalizeConfig config = run.spec.config.empty()
                                                ? localize::LocalizeConfig{}
                                                : localize::ReadLocalizeConfig(io(run.spec.config));
    localize::LocalizeOptions lo;
    lo.keep_points = true;
    lo.jobs = std::max(1, options.jobs);
    if (!run.spec.params.empty()) {
      lo.params = paramio::ReadParamFile(io(run.spec.params));
      run.params_label = run.spec.params;
    } else if (r.tune) {
      lo.params = r.tune->params;
      run.params_label =
          (fs::path(m.fits_dir) / "params.json").generic_string() + " (this study's tuned set)";
    } else {
      run.params_label = "the schema's defaults";
    }
    std::vector<localize::CameraData> cameras;
    for (const auto& c : run.spec.cameras) cameras.push_back(localize::ReadCamera(io(c)));
    run.result = localize::Localize(cameras, rig, config, lo);
    const fs::path out = fs::path(m.fits_dir) / "localize";
    const std::string targets = (out / "targets.csv").generic_string(),
                      json = (out / "localize.json").generic_string();
    std::string scene_text;
    const std::string scene = (out / "scene.yaml").generic_string();
    if (!run.spec.scene_template.empty()) {
      if (run.result.targets.empty())
        throw InputError(InFile(m.path), "localize: no targets, so no sim scene");
      localize::SimSceneOptions so;
      so.template_scene = io(run.spec.scene_template);
      so.template_name = run.spec.scene_template;
      scene_text = localize::SimSceneYaml(run.result.targets, io(scene), so);
    }
    localize::WriteTargetsCsv(io(targets), run.result.targets);
    WriteFileAtomic(io(json), localize::LocalizeJson(run.result));
    run.outputs = {targets, json};
    if (!scene_text.empty()) {
      WriteFileAtomic(io(scene), scene_text);
      run.outputs.push_back(scene);
    }
    r.written.insert(r.written.end(), run.outputs.begin(), run.outputs.end());
    r.localize = std::move(run);
  }

  for (const Exclusion& x : m.exclusions) {
    if (!x.trial.empty() && !matched_trials.count(x.trial)) {
      throw InputError(x.where, "checks.exclude: no trial '" + x.trial + "' in the study's tables");
    }
  }

  // 8. Report, and the effective configuration beside the outputs.
  stage(stages, "writing the report");
  nlohmann::ordered_json run_json;
  run_json["schema"] = "stemcut.run/1";
  run_json["study"] = m.study;
  run_json["tool_version"] = kVersion;
  // The manifest as seen from run.json's folder; every other path here as
  // the manifest names it (relative to the manifest's folder), so that this
  // effective configuration reads as the manifest does.
  const std::string run_path = (fs::path(m.fits_dir) / "run.json").generic_string();
  run_json["manifest"] =
      FromFolderOf(m.dir, run_path, fs::path(m.path).filename().generic_string());
  nlohmann::ordered_json in = nlohmann::ordered_json::array();
  for (const auto& [path, digest] : r.inputs) in.push_back({{"path", path}, {"sha256", digest}});
  run_json["inputs"] = in;
  run_json["title"] = m.title;
  run_json["tables"] = m.tables;
  run_json["video_files"] = m.video_files;
  run_json["timing_settings"] = m.timing.ToJson();
  if (m.sequence_fps > 0.0) run_json["timing_settings"]["sequence_fps"] = m.sequence_fps;
  run_json["strict"] = options.strict || m.strict;
  nlohmann::ordered_json excluded = nlohmann::ordered_json::array();
  for (const Exclusion& x : m.exclusions) {
    excluded.push_back({{x.trial.empty() ? "video" : "trial", x.trial.empty() ? x.video : x.trial},
                        {"reason", x.reason}});
  }
  run_json["exclude"] = excluded;
  nlohmann::ordered_json regions = nlohmann::ordered_json::object();
  for (const auto& [video, rois] : m.video_regions) {
    for (video::RoiKind k : video::kRoiKinds) {
      if (const auto& roi = rois[static_cast<int>(k)])
        regions[video][video::ToString(k)] = roi->ToString();
    }
  }
  run_json["video_regions"] = regions;
  nlohmann::ordered_json corrected = nlohmann::ordered_json::array();
  for (const auto& o : r.videos) {
    for (video::EventKind k : video::kEventKinds) {
      const auto& e = o.timing->at(k);
      if (!e.correction) continue;
      corrected.push_back({{"video", o.path},
                           {"event", video::ToString(k)},
                           {"detected_time_s", OptionalJson(e.correction->detected_time_s)},
                           {"time_s", e.event ? nlohmann::ordered_json(e.event->time_s) : nullptr},
                           {"who", e.correction->who},
                           {"why", e.correction->why}});
    }
  }
  run_json["corrections"] = corrected;
  nlohmann::ordered_json flags = nlohmann::ordered_json::array();
  for (const DataFlag& f : r.flags)
    flags.push_back({{"check", f.key()}, {"item", f.item}, {"detail", f.detail}});
  run_json["flags"] = flags;
  nlohmann::ordered_json fits = nlohmann::ordered_json::array();
  for (const auto& f : r.fits) {
    std::vector<std::string> experiments;
    for (Experiment e : f.spec.data.experiments) experiments.emplace_back(ToString(e));
    fits.push_back({{"name", f.spec.name},
                    {"tables", f.tables},
                    {"sessions", f.spec.data.sessions},
                    {"experiments", experiments},
                    {"model", f.spec.options.model},
                    {"noise", optimum::ToString(f.spec.options.noise)},
                    {"sandwich", f.spec.options.sandwich},
                    {"profile", f.spec.options.profile},
                    {"joint", f.spec.options.joint},
                    {"loss", fit::ToString(f.spec.options.loss)},
                    {"bootstrap", f.spec.options.bootstrap},
                    {"seed", f.spec.options.seed}});
  }
  run_json["fits"] = fits;
  if (!m.lateral_tables.empty())
    run_json["lateral"] = {{"tables", m.lateral_tables}, {"alpha", m.lateral_alpha}};
  if (m.tune) {
    run_json["tune"] = {{"fit", m.tune->fit},
                        {"optics", m.tune->optics},
                        {"harvester", m.tune->harvester},
                        {"cut_tables", m.tune->cut_tables},
                        {"objective", tune::ToString(m.tune->objective)}};
  }
  if (m.localize) {
    run_json["localize"] = {
        {"cameras", m.localize->cameras},
        {"rig", m.localize->rig},
        {"config", m.localize->config},
        {"params", r.localize->params_label},
        {"scene_template", m.localize->scene_template},
        {"settings",
         nlohmann::ordered_json::parse(localize::LocalizeJson(r.localize->result))["config"]}};
  }
  run_json["outputs"] = {{"fits", m.fits_dir}, {"reports", m.reports_dir}};
  WriteFileAtomic(io(run_path), DumpJson(run_json) + "\n");
  r.written.push_back(run_path);
  const std::string reports_io = io(m.reports_dir);
  for (const auto& f : WriteReport(r, reports_io)) {
    r.written.push_back((fs::path(m.reports_dir) / fs::relative(f, reports_io)).generic_string());
  }
  staged.Commit();
  return r;
}

}  // namespace

}  // namespace stemcut::study
