// Fuzz target of the input readers: the first byte chooses the reader, the
// rest is the file's content. Every input must be read or refused with an
// InputError (the one-line, exit-2 error); anything else escaping a reader
// (another exception, a crash, a sanitizer report) is a failure.
//   0 trial table (CSV) → TrialSet → Tabulate
//   1 parameter set, JSON      2 parameter set, C header      3 parameter blob
//   4 study manifest (YAML; written to a scratch file, as it names other files)
//   5 timing config (YAML)      6 optics config (YAML)      7 harvester config (YAML)
//   8 harvest scene (YAML)      9 camera rig (YAML)        10 localization config (YAML)
//  11 point cloud, PLY         12 point cloud, PCD         13 targets CSV
//  14 synthetic scene truth (JSON)     15 image-sequence timestamps file
//  (kReaders in parsers_fuzz.h)
#include "parsers_fuzz.h"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "stemcut/analysis/tabulate.h"
#include "stemcut/core/csv.h"
#include "stemcut/core/error.h"
#include "stemcut/localize/accuracy.h"
#include "stemcut/localize/cloud_io.h"
#include "stemcut/localize/localize.h"
#include "stemcut/localize/rig.h"
#include "stemcut/localize/targets.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/params/schema.h"
#include "stemcut/sim/scene.h"
#include "stemcut/study/manifest.h"
#include "stemcut/trials/table_reader.h"
#include "stemcut/tune/config.h"
#include "stemcut/video/sequence.h"
#include "stemcut/video/timing_config.h"

namespace {

std::string ScratchFile(const char* name, const std::string& text) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("stemcut_parsers_fuzz_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % stemcut::fuzz::kReaders) {
      case 0: {
        stemcut::TrialSet set;
        stemcut::ReadReport report;
        stemcut::AppendTable(stemcut::ParseCsv(text, "fuzz.csv"), &set, &report);
        (void)stemcut::Tabulate(set);
        break;
      }
      case 1:
        (void)stemcut::paramio::ParamsFromJson(text, "fuzz.json");
        break;
      case 2:
        (void)stemcut::paramio::ParamsFromHeader(text, "fuzz.h");
        break;
      case 3:
        (void)stemcut::paramio::ParamsFromBlob(std::vector<uint8_t>(text.begin(), text.end()),
                                               "fuzz.bin");
        break;
      case 4:
        (void)stemcut::study::ReadManifest(ScratchFile("study.yaml", text));
        break;
      case 5:
        (void)stemcut::video::ReadTimingConfig(ScratchFile("timing.yaml", text));
        break;
      case 6:
        (void)stemcut::tune::ReadOpticsConfig(ScratchFile("optics.yaml", text));
        break;
      case 7:
        (void)stemcut::tune::ReadHarvesterConfig(ScratchFile("harvester.yaml", text));
        break;
      case 8:
        (void)stemcut::sim::LoadScene(ScratchFile("scene.yaml", text));
        break;
      case 9:
        (void)stemcut::localize::ReadRig(ScratchFile("rig.yaml", text));
        break;
      case 10:
        (void)stemcut::localize::ReadLocalizeConfig(ScratchFile("localize.yaml", text));
        break;
      case 11:
        (void)stemcut::localize::ReadPly(ScratchFile("cloud.ply", text));
        break;
      case 12:
        (void)stemcut::localize::ReadPcd(ScratchFile("cloud.pcd", text));
        break;
      case 13: {
        const stemcut::params::ParamSet defaults = stemcut::params::Defaults();
        (void)stemcut::localize::ReadTargetsCsv(ScratchFile("targets.csv", text), &defaults);
        break;
      }
      case 14:
        (void)stemcut::localize::ReadTruth(ScratchFile("truth.json", text));
        break;
      case 15:
        (void)stemcut::video::ReadFrameTimestamps(ScratchFile("timestamps.csv", text));
        break;
    }
  } catch (const stemcut::InputError&) {
    // refused with a message: the expected outcome for bad input
  }
  return 0;
}
