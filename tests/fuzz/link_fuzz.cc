// Fuzz target for the serial link's frame decoder and command handler: any
// byte stream, fed to a booted controller, must neither crash nor corrupt
// it, and the controller must keep its laser-safety state (it never leaves
// the alarm state with the laser on from link input alone).
//
// Built two ways: with clang's libFuzzer (bench/fuzz_link.sh, -fsanitize=
// fuzzer,address,undefined) for coverage-guided runs, and into the test
// suite with link_fuzz_replay.cc, which replays the seed corpus and a
// stream of random inputs through the same entry point.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "stemcut/controller/link.h"
#include "stemcut/controller/machine.h"
#include "stemcut/controller/param_store.h"
#include "stemcut/plant/plant.h"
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
  // The input arrives as the controller's UART receive stream, a few bytes
  // per tick, while the machine runs against the plant.
  size_t i = 0;
  while (i < size) {
    for (size_t k = 0; k < 7 && i < size; ++k, ++i) hal.to_controller().Push(data[i]);
    machine.Step();
    hal.AdvanceTick();
    while (hal.from_controller().Pop() >= 0) {
    }
    const controller::Status& s = machine.controller().status();
    if (machine.last_outputs().laser_on &&
        (s.state != controller::State::kCut || s.alarm != controller::Alarm::kNone)) {
      std::abort();  // a laser-safety invariant broken through the link
    }
  }
  // Whatever was stored must load as a valid set or not at all.
  const controller::LoadResult loaded = controller::LoadParams(flash);
  if (!loaded.fault && !params::Validate(loaded.set).ok()) std::abort();
  return 0;
}
