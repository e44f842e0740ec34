#include "common.h"

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <ostream>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/text.h"
#include "stemcut/device/serial_port.h"

namespace stemcut::cli {

int ParseArgs(CLI::App& app, std::vector<std::string> args, Context& ctx) {
  std::reverse(args.begin(), args.end());  // CLI11 consumes from the back
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp&) {
    // Usage lines name the program as a user types it: "stemcut time ...".
    std::string help = app.help();
    const std::string usage = "Usage: " + app.get_name();
    if (const size_t at = help.find(usage); at != std::string::npos) {
      help.replace(at, usage.size(), "Usage: stemcut " + app.get_name());
    }
    ctx.out << help;
    // The command table's example, under a command's own help (not under a
    // subcommand's, which CLI11 names after the subcommand).
    for (const Subcommand& c : Commands()) {
      if (c.name == app.get_name() && app.get_subcommands().empty()) {
        ctx.out << "\nExample:\n  " << c.example << "\n";
      }
    }
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    ctx.err << "stemcut " << app.get_name() << ": error: " << Printable(e.what(), 1000)
            << " (see 'stemcut " << app.get_name() << " --help')\n";
    return kExitBadInput;
  }
  return -1;
}

CLI::Validator InputFile() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        std::error_code ec;
        const auto status = std::filesystem::status(path, ec);
        if (ec || !std::filesystem::exists(status)) return Printable(path) + ": no such file";
        if (std::filesystem::is_directory(status))
          return Printable(path) + " is a directory, expected a file";
        return {};
      },
      "FILE");
}

int Guarded(std::string_view command, Context& ctx, const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    ctx.err << "stemcut " << command << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const device::DeviceError& e) {
    ctx.err << "stemcut " << command << ": error: " << Printable(e.what(), 1000) << "\n";
    return kExitDevice;
  } catch (const std::exception& e) {
    ctx.err << "stemcut " << command << ": internal error: " << Printable(e.what(), 1000) << "\n";
    return kExitInternal;
  } catch (...) {
    ctx.err << "stemcut " << command << ": internal error: unknown exception\n";
    return kExitInternal;
  }
}

void Emit(const std::string& content, const std::string& path, Context& ctx) {
  if (path.empty()) {
    ctx.out << content;
    ctx.out.flush();
  } else {
    WriteFileAtomic(path, content);
  }
}

std::string ShippedFile(const std::string& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> candidates;
  if (!ec) candidates.push_back(self.parent_path() / STEMCUT_DATA_FROM_RUNNER / relative);
  candidates.push_back(fs::path(STEMCUT_BUILT_FROM_SOURCE_DIR) / relative);
  for (const fs::path& c : candidates) {
    if (!fs::is_regular_file(c, ec)) continue;
    if (fs::equivalent(c, relative, ec)) return relative;
    return c.lexically_normal().string();
  }
  return relative;
}

std::string DefaultCacheDir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
    return (std::filesystem::path(xdg) / "stemcut" / "time").string();
  }
  if (const char* home = std::getenv("HOME"); home && *home) {
    return (std::filesystem::path(home) / ".cache" / "stemcut" / "time").string();
  }
  return "";
}

CLI::Option* AddFormatOption(CLI::App& app, OutputFormat* format,
                             const std::vector<OutputFormat>& allowed) {
  std::vector<std::string> names;
  for (OutputFormat f : allowed) names.emplace_back(ToString(f));
  auto* opt = app.add_option_function<std::string>(
                     "--format", [format](const std::string& name) { FromString(name, format); },
                     "Output format (default " + std::string(ToString(*format)) + ")")
                  ->check(CLI::IsMember(names));
  return opt;
}

}  // namespace stemcut::cli
