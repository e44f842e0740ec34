// The study report: reports/<study>/index.html (self-contained: inline SVG
// figures, PNG thumbnails as data URIs, no network) and report.md beside it
// (figures as figures/*.svg).
//
// Reproducible: the same run gives the same bytes. Nothing in it depends on
// the date, the machine or the place the run started from; numbers are
// formatted with fixed significant digits; the figures come from PLplot's
// deterministic SVG driver. The build's git commit is not written into the
// report: a committed report cannot name the commit that contains it. The
// tool version and the SHA-256 of every input identify the run instead.
#pragma once

#include <string>
#include <vector>

namespace stemcut::study {

struct StudyResult;

// Writes the report into `dir` (relative to the current directory); returns
// the files written.
std::vector<std::string> WriteReport(const StudyResult& result, const std::string& dir);

}  // namespace stemcut::study
