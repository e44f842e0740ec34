// The model library. To add a model, write its header and list it here.
#pragma once

#include <tuple>

#include "stemcut/models/blowoff.h"
#include "stemcut/models/constant.h"
#include "stemcut/models/gamma.h"
#include "stemcut/models/lognormal.h"
#include "stemcut/models/power_law.h"
#include "stemcut/models/rational.h"

namespace stemcut::models {

// The peaked models, each with an optimum D*. Order is the order of reports
// and of ties in ranking.
using AllModelTypes = std::tuple<Lognormal, Gamma, Rational, Blowoff>;
// The reference models without an optimum, ranked beside the peaked ones.
using ReferenceModelTypes = std::tuple<Constant, PowerLaw>;

// A model type's optimum flag: kHasOptimum where given, true otherwise.
template <typename Model>
constexpr bool HasOptimum() {
  if constexpr (requires { Model::kHasOptimum; }) {
    return Model::kHasOptimum;
  } else {
    return true;
  }
}

// Run-time view of every model in AllModelTypes.
std::span<const ModelInfo> AllModels();
// Run-time view of every model in ReferenceModelTypes.
std::span<const ModelInfo> ReferenceModels();
// The peaked model called `name`, or nullptr.
const ModelInfo* FindModel(std::string_view name);
// The reference model called `name`, or nullptr.
const ModelInfo* FindReferenceModel(std::string_view name);
// "lognormal, gamma, rational, blowoff", for messages.
std::string ModelNamesList();

}  // namespace stemcut::models
