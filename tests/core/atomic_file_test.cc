#include "stemcut/core/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "stemcut/core/error.h"

namespace stemcut {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(WriteFileAtomic, WritesCreatesDirectoriesAndReplaces) {
  const fs::path dir = fs::path(STEMCUT_TEST_TMP) / "atomic";
  fs::remove_all(dir);
  const fs::path file = dir / "sub" / "out.txt";
  WriteFileAtomic(file, "first\n");
  EXPECT_EQ(Slurp(file), "first\n");
  WriteFileAtomic(file, "second\n");
  EXPECT_EQ(Slurp(file), "second\n");
  // No temporary files are left behind.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "sub")) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(WriteFileAtomic, FailureLeavesTheOldFileIntact) {
  const fs::path dir = fs::path(STEMCUT_TEST_TMP) / "atomic_fail";
  fs::remove_all(dir);
  fs::create_directories(dir / "target_is_dir");
  // Renaming a file over a non-empty directory fails; the directory stays.
  std::ofstream(dir / "target_is_dir" / "keep") << "x";
  EXPECT_THROW(WriteFileAtomic(dir / "target_is_dir", "new"), InputError);
  EXPECT_TRUE(fs::is_directory(dir / "target_is_dir"));
  EXPECT_EQ(Slurp(dir / "target_is_dir" / "keep"), "x");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1) << "temporary file left behind";
}

}  // namespace
}  // namespace stemcut
