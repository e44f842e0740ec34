// stemcut push and stemcut status: the controller over its serial link.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "common.h"
#include "stemcut/cli/commands.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"
#include "stemcut/core/sha256.h"
#include "stemcut/device/link_client.h"
#include "stemcut/device/serial_port.h"
#include "stemcut/localize/targets.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/sim/scene.h"

namespace stemcut::cli {

namespace {

std::string Brief(const params::ParamSet& p) {
  return fmt::format(
      "spot {:.4g} mm at lens distance {:.5g} mm, sweep {:.4g} mm/s over {:.3g} mm, on-time limit "
      "{:.3g} s, provenance {}",
      p.spot_diameter_mm, p.lens_distance_mm, p.lateral_speed_mm_s, p.lateral_stroke_mm,
      p.laser_on_time_limit_s, ToHex(p.provenance, sizeof p.provenance));
}

void AddPortOptions(CLI::App& app, DeviceOptions* o) {
  app.add_option("--port", o->port, "Serial device of the controller (e.g. /dev/ttyACM0)")
      ->required();
  app.add_option("--baud", o->baud, "Baud rate")->default_val(115200);
  app.add_option("--timeout-ms", o->link.timeout_ms, "Time to wait for each reply, ms")
      ->default_val(1000);
  app.add_option("--attempts", o->link.attempts, "Times to send a request before giving up")
      ->default_val(3);
}

// The targets file of `targets` and `harvest`, and the port.
void AddTargetsFileAndPortOptions(CLI::App& app, std::string* file, DeviceOptions* o) {
  app.add_option("FILE", *file,
                 "Targets CSV (header x_mm,y_mm,z_bottom_mm,z_top_mm, gantry frame) or a harvest "
                 "scene YAML")
      ->required()
      ->check(InputFile());
  AddPortOptions(app, o);
}

void ValidateDevice(const DeviceOptions& o) {
  std::string error;
  if (!o.link.Validate(&error)) throw InputError("--" + error);
}

}  // namespace

int RunPush(const PushCommandOptions& options, Context& ctx) {
  return Guarded("push", ctx, [&] {
    ValidateDevice(options.device);
    std::vector<uint8_t> blob;
    if (options.unchecked) {
      // As the file is, so the controller's own checks are what stands.
      const std::string raw = ReadFile(options.file);
      blob.assign(raw.begin(), raw.end());
      if (blob.size() > controller::kMaxBody) {
        throw InputError(InFile(options.file), fmt::format("{} bytes; one frame carries at most {}",
                                                           blob.size(), controller::kMaxBody));
      }
    } else {
      const params::ParamSet set = paramio::ReadParamFile(options.file);
      if (set.values_confirmed == 0 && !options.allow_unconfirmed) {
        throw InputError(
            InFile(options.file),
            "values_confirmed is 0: this set was tuned from placeholder inputs (e.g. the laser's "
            "M^2 and beam diameter), so its spot diameter and lens distance are guesses; confirm "
            "the optics and tune again, or send it anyway with --allow-unconfirmed");
      }
      blob = paramio::ParamsToBlob(set);
    }
    device::SerialPort port(options.device.port, options.device.baud);
    device::LinkClient link(port, options.device.link);
    link.Ping();
    const device::Reply reply = link.WriteParamsBlob(blob);
    if (reply.code != controller::Reply::kOk) {
      throw device::DeviceError(
          fmt::format("{}: the controller refused {}: {}; its parameters are unchanged",
                      options.device.port, options.file, device::DescribeRefusal(reply)));
    }
    // Read back what the controller now runs on: it must be the set sent.
    const std::vector<uint8_t> in_use = link.ReadParamsBlob();
    if (in_use != blob) {
      throw device::DeviceError(
          options.device.port +
          ": the controller acknowledged the parameters but reads back a different set");
    }
    const params::ParamSet set = paramio::ParamsFromBlob(in_use, options.device.port);
    ctx.out << options.device.port << ": stored in flash and in use: " << Brief(set) << "\n";
    return kExitOk;
  });
}

int RunStatus(const StatusCommandOptions& options, Context& ctx) {
  return Guarded("status", ctx, [&] {
    ValidateDevice(options.device);
    device::SerialPort port(options.device.port, options.device.baud);
    device::LinkClient link(port, options.device.link);
    const device::DeviceStatus s = link.Status();
    const params::ParamSet set =
        paramio::ParamsFromBlob(link.ReadParamsBlob(), options.device.port);
    if (options.format == OutputFormat::kJson) {
      nlohmann::json j;
      j["port"] = options.device.port;
      j["state"] = controller::ToString(s.state);
      j["alarm"] = {{"code", static_cast<int>(s.alarm)}, {"text", controller::ToString(s.alarm)}};
      j["target"] = s.target;
      j["targets"] = s.targets;
      j["harvested"] = s.harvested;
      j["last_laser_on_ms"] = s.last_on_time_ms;
      j["params_fault"] = s.params_fault;
      j["uptime_ms"] = s.uptime_ms;
      j["params"] = nlohmann::json::parse(paramio::ParamsToJson(set));
      ctx.out << DumpJson(j) << "\n";
    } else {
      ctx.out << fmt::format(
          "{}: state {}, alarm {} ({}), target {}/{}, harvested {}, last laser on-time {} ms, up "
          "{:.1f} s\n",
          options.device.port, controller::ToString(s.state), static_cast<int>(s.alarm),
          controller::ToString(s.alarm), s.target, s.targets, s.harvested, s.last_on_time_ms,
          s.uptime_ms / 1000.0);
      ctx.out << (s.params_fault ? "params (compiled-in defaults: no valid set in flash): "
                                 : "params: ")
              << Brief(set) << "\n";
    }
    return kExitOk;
  });
}

namespace {

// A target list from a targets CSV (localize/targets.h) or a harvest scene's
// fruit, each target checked against the gantry's travel with `in_use`.
std::vector<controller::Target> ReadTargets(const std::string& path,
                                            const params::ParamSet& in_use) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".yaml" && ext != ".yml") return localize::ReadTargetsCsv(path, &in_use);
  std::vector<controller::Target> targets;
  for (const sim::SceneFruit& f : sim::LoadScene(path).fruit) {
    if (!controller::TargetInTravel(f.target, in_use)) {
      throw InputError(
          InFile(path),
          fmt::format("fruit {} (x {}, y {}, z {}..{} mm) would leave the gantry's travel with the "
                      "controller's approach offsets ({} mm below, {} mm above)",
                      targets.size() + 1, f.target.x_mm, f.target.y_mm, f.target.z_bottom_mm,
                      f.target.z_top_mm, in_use.approach_below_mm, in_use.approach_above_mm));
    }
    targets.push_back(f.target);
  }
  return targets;
}

// The file's targets as written (the format checked, not yet the travel).
std::vector<controller::Target> ReadTargetsAsWritten(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".yaml" && ext != ".yml") return localize::ReadTargetsCsv(path);
  std::vector<controller::Target> targets;
  for (const sim::SceneFruit& f : sim::LoadScene(path).fruit) targets.push_back(f.target);
  return targets;
}

// The file's targets, checked against the set the controller runs on.
std::vector<controller::Target> TargetsFor(device::LinkClient& link, const std::string& file,
                                           const DeviceOptions& device) {
  link.Ping();
  const params::ParamSet in_use = paramio::ParamsFromBlob(link.ReadParamsBlob(), device.port);
  return ReadTargets(file, in_use);
}

void SendTargets(device::LinkClient& link, const std::vector<controller::Target>& targets,
                 const DeviceOptions& device, const std::string& file) {
  const device::Reply r = link.LoadTargets(targets);
  if (r.code != controller::Reply::kOk) {
    throw device::DeviceError(fmt::format("{}: the controller refused the targets of {}: {}",
                                          device.port, file, device::DescribeRefusal(r)));
  }
}

std::optional<controller::MessageType> CommandType(const std::string& name) {
  using controller::MessageType;
  for (MessageType t :
       {MessageType::kHome, MessageType::kStart, MessageType::kStop, MessageType::kReset}) {
    if (name == controller::ToString(t)) return t;
  }
  return std::nullopt;
}

std::string StatusLine(const device::DeviceStatus& s) {
  return fmt::format("state {}, alarm {} ({}), target {}/{}, harvested {}",
                     controller::ToString(s.state), static_cast<int>(s.alarm),
                     controller::ToString(s.alarm), s.target, s.targets, s.harvested);
}

}  // namespace

int RunTargets(const TargetsCommandOptions& options, Context& ctx) {
  return Guarded("targets", ctx, [&] {
    ValidateDevice(options.device);
    // The file's format first, before any port is opened.
    ReadTargetsAsWritten(options.file);
    device::SerialPort port(options.device.port, options.device.baud);
    device::LinkClient link(port, options.device.link);
    const std::vector<controller::Target> targets = TargetsFor(link, options.file, options.device);
    SendTargets(link, targets, options.device, options.file);
    const device::DeviceStatus s = link.Status();
    if (s.targets != targets.size()) {
      throw device::DeviceError(
          fmt::format("{}: the controller acknowledged {} targets but holds {}",
                      options.device.port, targets.size(), s.targets));
    }
    ctx.out << fmt::format("{}: {} targets loaded from {}\n", options.device.port, targets.size(),
                           options.file);
    return kExitOk;
  });
}

int RunControl(const ControlCommandOptions& options, Context& ctx) {
  return Guarded("control", ctx, [&] {
    ValidateDevice(options.device);
    const std::optional<controller::MessageType> type = CommandType(options.command);
    if (!type)
      throw InputError("expected home, start, stop or reset, got '" + options.command + "'");
    device::SerialPort port(options.device.port, options.device.baud);
    device::LinkClient link(port, options.device.link);
    const controller::Reply code = link.Command(*type);
    if (code != controller::Reply::kOk) {
      throw device::DeviceError(fmt::format("{}: the controller refused {}: reply {} ({})",
                                            options.device.port, options.command,
                                            static_cast<int>(code), controller::ToString(code)));
    }
    ctx.out << options.device.port << ": " << options.command << " taken; "
            << StatusLine(link.Status()) << "\n";
    return kExitOk;
  });
}

bool HarvestCommandOptions::Validate(std::string* error) const {
  if (!(timeout_s > 0.0 && timeout_s <= 86400.0)) {
    *error = "--timeout-s: expected (0, 86400] s";
    return false;
  }
  if (poll_ms < 10 || poll_ms > 10000) {
    *error = "--poll-ms: expected 10 to 10000 ms";
    return false;
  }
  return device.link.Validate(error);
}

int RunHarvest(const HarvestCommandOptions& options, Context& ctx) {
  return Guarded("harvest", ctx, [&] {
    std::string error;
    if (!options.Validate(&error)) throw InputError(error);
    using controller::Alarm;
    using controller::MessageType;
    using controller::State;
    if (ReadTargetsAsWritten(options.file).empty()) {
      throw InputError(InFile(options.file), "no targets to harvest");
    }
    device::SerialPort port(options.device.port, options.device.baud);
    device::LinkClient link(port, options.device.link);
    const std::vector<controller::Target> targets = TargetsFor(link, options.file, options.device);
    const auto started = std::chrono::steady_clock::now();
    const auto deadline =
        started + std::chrono::milliseconds(static_cast<int64_t>(options.timeout_s * 1000.0));
    auto expect = [&](MessageType t) {
      const controller::Reply code = link.Command(t);
      if (code != controller::Reply::kOk) {
        throw device::DeviceError(fmt::format("{}: the controller refused {}: reply {} ({})",
                                              options.device.port, controller::ToString(t),
                                              static_cast<int>(code), controller::ToString(code)));
      }
    };
    auto wait = [&](auto done, const char* what) {
      for (;;) {
        const device::DeviceStatus s = link.Status();
        if (done(s)) return s;
        if (std::chrono::steady_clock::now() > deadline) {
          throw device::DeviceError(fmt::format("{}: timed out waiting for {} ({})",
                                                options.device.port, what, StatusLine(s)));
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(options.poll_ms));
      }
    };
    // To idle: out of an alarm with a reset, then home.
    device::DeviceStatus s = link.Status();
    if (s.state == State::kAlarm && s.alarm != Alarm::kNotHomed) expect(MessageType::kReset);
    if (s.state != State::kIdle) {
      expect(MessageType::kHome);
      s = wait(
          [](const device::DeviceStatus& x) {
            return x.state == State::kIdle || x.state == State::kAlarm;
          },
          "homing");
      if (s.state == State::kAlarm) {
        ctx.err << "stemcut harvest: " << options.device.port << ": homing ended in "
                << StatusLine(s) << "\n";
        return kExitDevice;
      }
    }
    SendTargets(link, targets, options.device, options.file);
    expect(MessageType::kStart);
    ctx.out << fmt::format("{}: {} targets from {}, started\n", options.device.port, targets.size(),
                           options.file);
    uint32_t reported = 0;
    s = wait(
        [&](const device::DeviceStatus& x) {
          // The status carries the last cut's on-time only: it belongs to a
          // fruit when that fruit is the only one harvested since the last poll.
          if (x.harvested == reported + 1) {
            ctx.out << fmt::format("fruit {}: harvested, laser on {} ms\n", x.harvested,
                                   x.last_on_time_ms);
          } else if (x.harvested > reported) {
            ctx.out << fmt::format("fruit {}-{}: harvested\n", reported + 1, x.harvested);
          }
          reported = std::max(reported, x.harvested);
          return x.state == State::kIdle || x.state == State::kAlarm;
        },
        "the harvest");
    const double elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    ctx.out << fmt::format("{}: {}/{} harvested in {:.1f} s; {}\n", options.device.port,
                           s.harvested, targets.size(), elapsed_s, StatusLine(s));
    return s.state == State::kIdle && s.harvested == targets.size() ? kExitOk : kExitDevice;
  });
}

int PushMain(std::vector<std::string> args, Context& ctx) {
  PushCommandOptions options;
  CLI::App app(
      "Send a parameter set to the controller over its serial link: it is validated here, stored "
      "in the controller's power-loss-safe flash, put in use, and read back to confirm.",
      "push");
  app.add_option("FILE", options.file, "params.bin, params.json or params.h")
      ->required()
      ->check(InputFile());
  AddPortOptions(app, &options.device);
  app.add_flag("--unchecked", options.unchecked,
               "Send FILE's bytes as they are, without checking them here (to test the "
               "controller's own checks)");
  app.add_flag("--allow-unconfirmed", options.allow_unconfirmed,
               "Send a set whose values_confirmed is 0 (tuned from placeholder inputs); refused "
               "without this");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunPush(options, ctx);
}

int TargetsMain(std::vector<std::string> args, Context& ctx) {
  TargetsCommandOptions options;
  CLI::App app(
      "Send a list of harvest targets to the controller over its serial link: checked here against "
      "the gantry's travel with the parameters the controller runs on, sent in chunks, and "
      "confirmed.",
      "targets");
  AddTargetsFileAndPortOptions(app, &options.file, &options.device);
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunTargets(options, ctx);
}

int ControlMain(std::vector<std::string> args, Context& ctx) {
  ControlCommandOptions options;
  CLI::App app(
      "Send one cycle command to the controller: home, start, stop or reset. A refusal says why "
      "(exit 3).",
      "control");
  app.add_option("COMMAND", options.command, "home, start, stop or reset")
      ->required()
      ->check(CLI::IsMember({"home", "start", "stop", "reset"}));
  AddPortOptions(app, &options.device);
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunControl(options, ctx);
}

int HarvestMain(std::vector<std::string> args, Context& ctx) {
  HarvestCommandOptions options;
  CLI::App app(
      "Harvest a list of targets: load them, bring the controller to idle (reset an alarm, home), "
      "start, and follow it until every fruit is harvested (exit 0) or it stops in an alarm (exit "
      "3).",
      "harvest");
  AddTargetsFileAndPortOptions(app, &options.file, &options.device);
  app.add_option("--timeout-s", options.timeout_s, "Give up after this long, s")
      ->default_val(900.0);
  app.add_option("--poll-ms", options.poll_ms, "Status poll interval, ms")->default_val(100);
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunHarvest(options, ctx);
}

int StatusMain(std::vector<std::string> args, Context& ctx) {
  StatusCommandOptions options;
  CLI::App app("Ask the controller for its state, alarm, progress and the parameters in use.",
               "status");
  AddPortOptions(app, &options.device);
  AddFormatOption(app, &options.format, {OutputFormat::kText, OutputFormat::kJson});
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunStatus(options, ctx);
}

}  // namespace stemcut::cli
