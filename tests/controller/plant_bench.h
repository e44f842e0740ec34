// The plant a controller test runs against: the parameter store's flash
// bytes in RAM (two 1 KiB sectors), the plant model and the HAL the
// controller drives it through. A test adds the controller it runs.
#pragma once

#include <cstdint>
#include <vector>

#include "stemcut/plant/plant.h"
#include "stemcut/plant/sim_hal.h"

namespace stemcut::controller {

struct PlantBench {
  uint8_t storage[2048];
  plant::RamFlash flash{storage, sizeof storage, 1024};
  plant::Plant plant;
  plant::SimHal hal{plant, flash};

  // The plant powered up with these fruit on the table and no fault.
  void PowerUp(const std::vector<plant::Fruit>& fruit) {
    plant.Reset(plant::Config{}, fruit.data(), static_cast<uint32_t>(fruit.size()),
                plant::FaultSpec{});
  }
};

}  // namespace stemcut::controller
