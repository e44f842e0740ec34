// Uses the installed headers and libraries: derives C_p for one trial and
// evaluates a model, printing both.
#include <cstdio>

#include "stemcut/models/all_models.h"
#include "stemcut/trials/trial.h"
#include "stemcut/version.h"

int main() {
  stemcut::Trial t;
  t.spot_diameter_mm = 0.5;
  t.stem_diameter_mm = 2.2;
  t.pierce_time_s = 1.1;
  const auto d = stemcut::Derive(t);
  const double params[] = {1.5, 0.9, 0.6};
  const double c = stemcut::models::FindModel("lognormal")->evaluate(params, 0.9);
  std::printf("stemcut %s C_p=%.3f peak=%.3f\n", stemcut::kVersion, *d.pierce_constant_mm2_s, c);
  return (*d.pierce_constant_mm2_s == 1.0 && c == 1.5) ? 0 : 1;
}
