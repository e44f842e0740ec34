#include "staging.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"

namespace stemcut::study {
namespace {

namespace fs = std::filesystem;

bool ProcessAlive(long pid) {
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

// The number after `marker` in `name`, up to the next '.' (or the end); -1 if none.
long PidAfter(const std::string& name, const std::string& marker) {
  const size_t at = name.rfind(marker);
  if (at == std::string::npos) return -1;
  const std::string rest = name.substr(at + marker.size());
  const size_t end = rest.find('.');
  const std::string digits = rest.substr(0, end);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stol(digits);
}

uint64_t InodeOf(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? static_cast<uint64_t>(st.st_ino) : 0;
}

// Exchanges two directories atomically (the second may not exist yet).
void Exchange(const std::string& staging, const std::string& final_dir) {
  std::error_code ec;
  if (!fs::exists(final_dir, ec)) {
    if (::rename(staging.c_str(), final_dir.c_str()) != 0) {
      throw InputError(InFile(final_dir),
                       std::string("cannot put the new outputs in place: ") + std::strerror(errno));
    }
    return;
  }
  if (::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, final_dir.c_str(), RENAME_EXCHANGE) != 0) {
    throw InputError(
        InFile(final_dir),
        std::string("cannot exchange the new outputs with the old: ") + std::strerror(errno));
  }
}

// A journal left by a run killed while committing: finish its exchanges.
void FinishInterruptedCommit(const std::string& journal) {
  std::error_code ec;
  if (!fs::exists(journal, ec)) return;
  std::istringstream in(ReadFile(journal));
  std::string final_dir, staging;
  uint64_t inode = 0;
  while (in >> inode >> std::quoted(final_dir) >> std::quoted(staging)) {
    // Done when the final directory is already the staged one.
    if (InodeOf(final_dir) != inode && InodeOf(staging) == inode) Exchange(staging, final_dir);
    fs::remove_all(staging, ec);
  }
  fs::remove(journal, ec);
}

// Staging directories and temporary files of processes that are gone: in
// the outputs, and beside them the commit journal's (a run killed while
// writing it).
void RemoveLeftovers(const std::string& final_dir) {
  std::error_code ec;
  const fs::path dir = fs::path(final_dir);
  const fs::path parent = dir.parent_path().empty() ? fs::path(".") : dir.parent_path();
  const std::string prefix = dir.filename().string() + ".staging-";
  const std::string journal_tmp = dir.filename().string() + ".swap.tmp.";
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && !ProcessAlive(PidAfter(name, ".staging-")))
      fs::remove_all(entry.path(), ec);
    if (name.rfind(journal_tmp, 0) == 0 && !ProcessAlive(PidAfter(name, ".tmp.")))
      fs::remove(entry.path(), ec);
  }
  if (!fs::is_directory(dir, ec)) return;
  for (const auto& entry : fs::recursive_directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp.") != std::string::npos && !ProcessAlive(PidAfter(name, ".tmp."))) {
      fs::remove(entry.path(), ec);
    }
  }
}

// `to` as a tree of hard links to `from`'s files (copies where links fail).
void Seed(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to, ec);
  if (ec)
    throw InputError(InFile(to.string()), "cannot create the staging directory: " + ec.message());
  if (!fs::is_directory(from, ec)) return;
  for (const auto& entry : fs::recursive_directory_iterator(from, ec)) {
    const fs::path target = to / fs::relative(entry.path(), from);
    if (entry.is_directory()) {
      fs::create_directories(target, ec);
    } else if (entry.is_regular_file()) {
      fs::create_hard_link(entry.path(), target, ec);
      if (ec) fs::copy_file(entry.path(), target, fs::copy_options::overwrite_existing, ec);
    }
  }
}

}  // namespace

StagedOutputs::StagedOutputs(std::vector<std::string> final_dirs) : final_(std::move(final_dirs)) {
  if (final_.empty()) return;
  journal_ = fs::path(final_.front()).lexically_normal().string() + ".swap";
  FinishInterruptedCommit(journal_);
  const std::string suffix = ".staging-" + std::to_string(::getpid());
  for (const std::string& dir : final_) {
    RemoveLeftovers(dir);
    const std::string staging = fs::path(dir).lexically_normal().string() + suffix;
    std::error_code ec;
    fs::remove_all(staging, ec);
    Seed(dir, staging);
    staging_.push_back(staging);
  }
}

StagedOutputs::~StagedOutputs() {
  if (committed_) return;
  std::error_code ec;
  for (const std::string& s : staging_) fs::remove_all(s, ec);
}

void StagedOutputs::Commit() {
  std::ostringstream journal;
  for (size_t i = 0; i < final_.size(); ++i) {
    journal << InodeOf(staging_[i]) << ' ' << std::quoted(final_[i]) << ' '
            << std::quoted(staging_[i]) << '\n';
  }
  WriteFileAtomic(journal_, journal.str());
  for (size_t i = 0; i < final_.size(); ++i) Exchange(staging_[i], final_[i]);
  std::error_code ec;
  fs::remove(journal_, ec);
  for (const std::string& s : staging_) fs::remove_all(s, ec);  // the old outputs
  committed_ = true;
}

}  // namespace stemcut::study
