// stemcut push and stemcut status: the controller over its serial link.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "common.h"
#include "stemcut/cli/commands.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/sha256.h"
#include "stemcut/device/link_client.h"
#include "stemcut/device/serial_port.h"
#include "stemcut/tune/param_files.h"

namespace stemcut::cli {

namespace {

std::string Brief(const params::ParamSet& p) {
  return fmt::format("spot {:.4g} mm at lens distance {:.5g} mm, sweep {:.4g} mm/s over {:.3g} mm, on-time limit {:.3g} s, "
                     "provenance {}",
                     p.spot_diameter_mm, p.lens_distance_mm, p.lateral_speed_mm_s, p.lateral_stroke_mm,
                     p.laser_on_time_limit_s, ToHex(p.provenance, sizeof p.provenance));
}

void AddPortOptions(CLI::App& app, DeviceOptions* o) {
  app.add_option("--port", o->port, "Serial device of the controller (e.g. /dev/ttyACM0)")->required();
  app.add_option("--baud", o->baud, "Baud rate")->default_val(115200);
  app.add_option("--timeout-ms", o->link.timeout_ms, "Time to wait for each reply, ms")->default_val(1000);
  app.add_option("--attempts", o->link.attempts, "Times to send a request before giving up")->default_val(3);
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
        throw InputError(InFile(options.file), fmt::format("{} bytes; one frame carries at most {}", blob.size(),
                                                           controller::kMaxBody));
      }
    } else {
      blob = tune::ParamsToBlob(tune::ReadParamFile(options.file));
    }
    device::SerialPort port(options.device.port, options.device.baud);
    device::LinkClient link(port, options.device.link);
    link.Ping();
    const controller::Reply code = link.WriteParamsBlob(blob);
    if (code != controller::Reply::kOk) {
      throw device::DeviceError(fmt::format("{}: the controller refused {}: reply {} ({}); its parameters are unchanged",
                                            options.device.port, options.file, static_cast<int>(code),
                                            controller::ToString(code)));
    }
    // Read back what the controller now runs on: it must be the set sent.
    const std::vector<uint8_t> in_use = link.ReadParamsBlob();
    if (in_use != blob) {
      throw device::DeviceError(options.device.port +
                                ": the controller acknowledged the parameters but reads back a different set");
    }
    const params::ParamSet set = tune::ParamsFromBlob(in_use, options.device.port);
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
    const params::ParamSet set = tune::ParamsFromBlob(link.ReadParamsBlob(), options.device.port);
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
      j["params"] = nlohmann::json::parse(tune::ParamsToJson(set));
      ctx.out << j.dump(2) << "\n";
    } else {
      ctx.out << fmt::format("{}: state {}, alarm {} ({}), target {}/{}, harvested {}, last laser on-time {} ms\n",
                             options.device.port, controller::ToString(s.state), static_cast<int>(s.alarm),
                             controller::ToString(s.alarm), s.target, s.targets, s.harvested, s.last_on_time_ms);
      ctx.out << (s.params_fault ? "params (compiled-in defaults: no valid set in flash): " : "params: ") << Brief(set)
              << "\n";
    }
    return kExitOk;
  });
}

int PushMain(std::vector<std::string> args, Context& ctx) {
  PushCommandOptions options;
  CLI::App app(
      "Send a parameter set to the controller over its serial link: it is validated here, stored in the "
      "controller's power-loss-safe flash, put in use, and read back to confirm.",
      "push");
  app.add_option("FILE", options.file, "params.bin, params.json or params.h")->required()->check(CLI::ExistingFile);
  AddPortOptions(app, &options.device);
  app.add_flag("--unchecked", options.unchecked,
               "Send FILE's bytes as they are, without checking them here (to test the controller's own checks)");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunPush(options, ctx);
}

int StatusMain(std::vector<std::string> args, Context& ctx) {
  StatusCommandOptions options;
  CLI::App app("Ask the controller for its state, alarm, progress and the parameters in use.", "status");
  AddPortOptions(app, &options.device);
  AddFormatOption(app, &options.format, {OutputFormat::kText, OutputFormat::kJson});
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunStatus(options, ctx);
}

}  // namespace stemcut::cli
