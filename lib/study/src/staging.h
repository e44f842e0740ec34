// Run-level atomicity of a study's outputs (internal to the study library).
//
// Every output directory of a run (the fits and the report) is written as a
// staging directory beside it, `<dir>.staging-<pid>`, seeded with hard links
// to the files already there (so files the run does not write are kept).
// Nothing in the final directories changes until Commit():
//   1. a journal `<first dir>.swap` names each final directory and the inode
//      of its complete staging directory (written atomically);
//   2. each staging directory is exchanged with its final one (Linux
//      renameat2 RENAME_EXCHANGE: one atomic step per directory);
//   3. the journal is removed, then the old contents (now at the staging
//      paths) are deleted.
// A run killed before 1 leaves the old outputs untouched (its staging
// directories are removed by the next run). A run killed after 1 leaves a
// journal, and the next run finishes the exchange before anything else, so
// the outputs are never left a mix of two runs once a run has started again;
// between the two exchanges of step 2 (microseconds) a kill leaves one
// directory new and the other old until then. Temporary files of writers
// that were killed (`*.tmp.<pid>.<n>`) are removed from the final
// directories too.
#pragma once

#include <string>
#include <vector>

namespace stemcut::study {

class StagedOutputs {
 public:
  // Finishes an interrupted commit, cleans up after killed runs, and creates
  // a staging directory for each of `final_dirs` (paths as the process sees them).
  explicit StagedOutputs(std::vector<std::string> final_dirs);
  ~StagedOutputs();  // not committed: the staging directories are removed
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;

  // Where final_dirs[i] is being written.
  const std::string& staging(size_t i) const { return staging_[i]; }
  // Puts every staging directory in place of its final one (see above).
  void Commit();

 private:
  std::vector<std::string> final_;
  std::vector<std::string> staging_;
  std::string journal_;
  bool committed_ = false;
};

}  // namespace stemcut::study
