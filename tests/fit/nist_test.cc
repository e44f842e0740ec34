// The fitting core against the NIST StRD nonlinear regression suite: 27
// problems, each from both NIST starting points (54 cases). A case passes when
// every parameter matches its certified value to LRE ≥ 4 significant digits and
// every standard deviation to LRE ≥ 3. At least 48 of 54 must pass; every
// failing case is printed by name with its LREs.
#include "nist.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "stemcut/core/number.h"
#include "stemcut/fit/solver.h"
#include "test_util.h"

namespace stemcut::testing {
namespace {

struct CaseResult {
  std::string name;
  double min_value_lre = 0.0;
  double min_sd_lre = 0.0;
  std::string note;
  bool pass() const { return min_value_lre >= 4.0 && min_sd_lre >= 3.0; }
};

TEST(NistStrd, CertifiedValuesFromBothStarts) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(SourcePath("tests/data/nist"))) {
    if (e.path().extension() == ".dat") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 27u);

  std::vector<CaseResult> results;
  for (const std::string& file : files) {
    const NistProblem nist = ReadNist(file);
    const fit::Problem problem = MakeNistFitProblem(nist);
    for (int s = 0; s < 2; ++s) {
      CaseResult c;
      c.name = fmt::format("{} start {}", nist.name, s + 1);
      const fit::FitResult r = fit::Fit(problem, nist.starts[s]);
      c.min_value_lre = 99;
      c.min_sd_lre = 99;
      for (size_t j = 0; j < nist.certified_values.size(); ++j) {
        c.min_value_lre =
            std::min(c.min_value_lre, LogRelativeError(r.params[j].value, nist.certified_values[j],
                                                       nist.certified_digits[j]));
        const double sd = r.params[j].standard_error.value_or(stemcut::kNaN);
        c.min_sd_lre =
            std::min(c.min_sd_lre, std::isnan(sd) ? 0.0
                                                  : LogRelativeError(sd, nist.certified_sd[j],
                                                                     nist.certified_sd_digits[j]));
      }
      if (!r.usable) c.note = r.problem;
      // The residual sum of squares is certified too; report it with the case.
      c.note += fmt::format(" rss LRE {:.1f}", LogRelativeError(r.chi2, nist.certified_rss, 10));
      results.push_back(c);
    }
  }

  int passed = 0;
  std::string table;
  for (const CaseResult& c : results) {
    passed += c.pass();
    table += fmt::format("{:<22} value LRE {:5.1f}  sd LRE {:5.1f}  {}  {}\n", c.name,
                         c.min_value_lre, c.min_sd_lre, c.pass() ? "pass" : "FAIL", c.note);
  }
  std::cout << table << fmt::format("NIST StRD: {} of {} cases pass\n", passed, results.size());
  for (const CaseResult& c : results) {
    if (!c.pass()) {
      std::cout << fmt::format("failing case: {} (value LRE {:.1f}, sd LRE {:.1f}){}\n", c.name,
                               c.min_value_lre, c.min_sd_lre, c.note);
    }
  }
  EXPECT_EQ(results.size(), 54u);
  EXPECT_GE(passed, 48);
}

}  // namespace
}  // namespace stemcut::testing
