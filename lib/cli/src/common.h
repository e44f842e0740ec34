// Shared plumbing of the subcommands (internal to the cli library).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "stemcut/cli/cli.h"
#include "stemcut/core/output_table.h"

namespace stemcut::cli {

// Parses args into `app`. Returns -1 to continue, else the exit code to return
// (0 after --help, 2 after a usage error, with the message on ctx.err).
int ParseArgs(CLI::App& app, std::vector<std::string> args, Context& ctx);

// A file argument that must exist and not be a directory; the message says
// which ("no such file" / "is a directory").
CLI::Validator InputFile();

// Runs `body`, turning exceptions into one-line messages and exit codes:
// InputError → 2, anything else → 1.
int Guarded(std::string_view command, Context& ctx, const std::function<int()>& body);

// Writes `content` to `path` atomically, or to ctx.out when path is empty.
void Emit(const std::string& content, const std::string& path, Context& ctx);

// The per-video timing cache: $XDG_CACHE_HOME/stemcut/time, else
// ~/.cache/stemcut/time ("" when neither is set).
std::string DefaultCacheDir();

// A file stemcut ships, named from the top of its source tree (e.g.
// "data/sim/scene.yaml"), for a default that was not given: the installed
// copy (share/stemcut/, found from the running binary), else the copy in the
// source tree this binary was built from, else `relative` itself (so a
// missing file is named as the help names it). Spelled `relative` whenever
// that is the same file from the current directory.
std::string ShippedFile(const std::string& relative);

// Adds --format with the given choices, bound to *format.
CLI::Option* AddFormatOption(CLI::App& app, OutputFormat* format,
                             const std::vector<OutputFormat>& allowed);

}  // namespace stemcut::cli
