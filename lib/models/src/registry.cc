#include <utility>

#include "stemcut/models/all_models.h"

namespace stemcut::models {
namespace {

template <typename Model>
double EvaluateDouble(const double* params, double d_mm) {
  return Model::Evaluate(params, d_mm);
}

template <typename Model>
ModelInfo InfoOf() {
  return ModelInfo{Model::kName, Model::kFormula, std::span<const ParameterInfo>(Model::kParams),
                   &EvaluateDouble<Model>, HasOptimum<Model>()};
}

template <typename Types, size_t... I>
auto MakeTable(std::index_sequence<I...>) {
  return std::array<ModelInfo, sizeof...(I)>{InfoOf<std::tuple_element_t<I, Types>>()...};
}

template <typename Types>
const auto& TableOf() {
  static const auto table = MakeTable<Types>(std::make_index_sequence<std::tuple_size_v<Types>>{});
  return table;
}

const auto& Table() {
  return TableOf<AllModelTypes>();
}

}  // namespace

int ModelInfo::ParamIndex(std::string_view param_name) const {
  for (size_t i = 0; i < params.size(); ++i) {
    if (params[i].name == param_name) return static_cast<int>(i);
  }
  return -1;
}

std::span<const ModelInfo> AllModels() {
  return Table();
}

std::span<const ModelInfo> ReferenceModels() {
  return TableOf<ReferenceModelTypes>();
}

const ModelInfo* FindReferenceModel(std::string_view name) {
  for (const auto& m : ReferenceModels()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

const ModelInfo* FindModel(std::string_view name) {
  for (const auto& m : Table()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

std::string ModelNamesList() {
  std::string out;
  for (const auto& m : Table()) {
    if (!out.empty()) out += ", ";
    out += m.name;
  }
  return out;
}

}  // namespace stemcut::models
