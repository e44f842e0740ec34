// The localization stage's figures and tables for the study report (internal
// to the study library): the clouds, the palette references and the clusters.
#pragma once

#include <string>

#include "stemcut/core/output_table.h"
#include "stemcut/localize/localize.h"
#include "stemcut/plot/figure.h"

namespace stemcut::study {

struct LocalizeFigures {
  plot::Figure
      views;  // top and front views: workspace points, red points, cluster boxes and centres
  std::string
      colour_png;  // front view of the workspace crop in the points' own colours, boxes drawn
  std::string palette_png;  // per camera: its reference colour beside its palette points' colours
  OutputTable cameras;      // per camera: points, palette points and reference, red points
};

// `result` must have been computed with keep_points.
LocalizeFigures MakeLocalizeFigures(const localize::LocalizeResult& result);

}  // namespace stemcut::study
