// Fuzz target for the serial link's frame decoder and command handler: any
// byte stream, fed to a booted machine running against the plant model,
// must neither crash nor corrupt it, and the laser-safety rules must hold as
// the plant's safety monitor sees them (told of what the link acknowledged,
// decoded with the tests' own wire decoder), and a refused parameter write
// must leave the flash bytes as they were.
//
// Built two ways: with clang's libFuzzer (bench/fuzz_link.sh, -fsanitize=
// fuzzer,address,undefined) for coverage-guided runs, and into the test
// suite with link_fuzz_replay.cc, which replays the seed corpus and a
// stream of random inputs through the same entry point.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "../controller/wire.h"
#include "stemcut/controller/link.h"
#include "stemcut/controller/machine.h"
#include "stemcut/controller/param_store.h"
#include "stemcut/plant/plant.h"
#include "stemcut/plant/safety_monitor.h"
#include "stemcut/plant/sim_hal.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace stemcut;
  static uint8_t storage[2048];
  plant::RamFlash flash(storage, sizeof storage, 1024);
  plant::Plant plant;
  plant::Fruit fruit{{100.0f, 150.0f, 150.0f, 190.0f}, 2.0f};
  plant.Reset(plant::Config{}, &fruit, 1, plant::FaultSpec{});
  plant::SimHal hal(plant, flash);
  controller::Machine machine(hal);
  machine.Boot();
  plant::SafetyMonitor monitor(machine.controller().params());
  monitor.PowerUp(0);
  wire::Receiver receiver, requests;
  // What the host asked, by seq: the monitor learns the targets and the set
  // in use from the requests whose replies acknowledge them.
  static std::vector<uint8_t> asked[256];
  for (auto& a : asked) a.clear();
  std::vector<controller::Target> list;
  static uint8_t before[sizeof storage];
  // The input arrives as the controller's UART receive stream, a few bytes
  // per tick, while the machine runs against the plant.
  size_t i = 0;
  while (i < size) {
    for (size_t k = 0; k < 7 && i < size; ++k, ++i) {
      hal.to_controller().Push(data[i]);
      if (const auto request = requests.Feed(data[i])) {
        std::vector<uint8_t>& a = asked[request->seq];
        a.assign(1, request->type);
        a.insert(a.end(), request->body.begin(), request->body.end());
      }
    }
    std::memcpy(before, storage, sizeof storage);
    machine.Step();
    for (int b = hal.from_controller().Pop(); b >= 0; b = hal.from_controller().Pop()) {
      const auto reply = receiver.Feed(static_cast<uint8_t>(b));
      if (!reply || reply->body.empty()) continue;
      const uint8_t type = reply->type & 0x7F, code = reply->body[0];
      if (type == static_cast<uint8_t>(controller::MessageType::kWriteParams) &&
          reply->type != controller::kErrorReply && code != 0 &&
          std::memcmp(before, storage, sizeof storage) != 0) {
        std::abort();  // a refused write changed the flash
      }
      if (code != 0 || reply->type == controller::kErrorReply) continue;
      if (type == static_cast<uint8_t>(controller::MessageType::kHome))
        monitor.HomeTaken(hal.NowMs());
      if (type == static_cast<uint8_t>(controller::MessageType::kStart))
        monitor.StartTaken(hal.NowMs());
      if (type == static_cast<uint8_t>(controller::MessageType::kStop) ||
          type == static_cast<uint8_t>(controller::MessageType::kReset)) {
        monitor.StopTaken(hal.NowMs());
      }
      const std::vector<uint8_t>& a = asked[reply->seq];
      if (a.empty() || a[0] != type) continue;
      if (type == static_cast<uint8_t>(controller::MessageType::kWriteParams)) {
        params::ParamSet set;
        if (params::Decode(a.data() + 1, a.size() - 1, &set).ok()) monitor.ParamsInUse(set);
      }
      if (type == static_cast<uint8_t>(controller::MessageType::kLoadTargets) && a.size() >= 4) {
        const size_t total = a[1], index = a[2], n = a[3];
        if (index == 0) list.clear();
        for (size_t t = 0; t < n && 4 + 16 * (t + 1) <= a.size(); ++t) {
          float v[4];
          for (int c = 0; c < 4; ++c) {
            uint32_t bits = 0;
            for (int k = 0; k < 4; ++k)
              bits |= static_cast<uint32_t>(a[4 + 16 * t + 4 * c + k]) << (8 * k);
            std::memcpy(&v[c], &bits, 4);
          }
          list.push_back({v[0], v[1], v[2], v[3]});
        }
        monitor.TargetsLoaded(nullptr, 0);
        if (index + n == total && list.size() == total)
          monitor.TargetsLoaded(list.data(), static_cast<uint32_t>(list.size()));
      }
    }
    if (monitor.Check(plant, hal.NowMs()) != nullptr) std::abort();  // a safety rule broken
    hal.AdvanceTick();
  }
  // Whatever was stored must load as a valid set or not at all.
  const controller::LoadResult loaded = controller::LoadParams(flash);
  if (!loaded.fault && !params::Validate(loaded.set).ok()) std::abort();
  return 0;
}
