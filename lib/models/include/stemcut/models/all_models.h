// The model library. To add a model, write its header and list it here.
#pragma once

#include <tuple>

#include "stemcut/models/blowoff.h"
#include "stemcut/models/gamma.h"
#include "stemcut/models/lognormal.h"
#include "stemcut/models/rational.h"

namespace stemcut::models {

// Order is the order of reports and of ties in ranking.
using AllModelTypes = std::tuple<Lognormal, Gamma, Rational, Blowoff>;

// Run-time view of every model in AllModelTypes.
std::span<const ModelInfo> AllModels();
// The model called `name`, or nullptr.
const ModelInfo* FindModel(std::string_view name);
// "lognormal, gamma, rational, blowoff", for messages.
std::string ModelNamesList();

}  // namespace stemcut::models
