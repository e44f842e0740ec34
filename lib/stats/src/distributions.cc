#include "stemcut/stats/distributions.h"

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>

namespace stemcut::stats {

double StudentTQuantile(double p, double dof) {
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), p);
}

double StudentTTwoSidedP(double t, double dof) {
  if (!std::isfinite(t)) return 0.0;
  return 2.0 * boost::math::cdf(boost::math::complement(
                   boost::math::students_t_distribution<double>(dof), std::abs(t)));
}

double FUpperTail(double f, double d1, double d2) {
  if (!std::isfinite(f)) return 0.0;
  if (f <= 0.0) return 1.0;
  return boost::math::cdf(
      boost::math::complement(boost::math::fisher_f_distribution<double>(d1, d2), f));
}

}  // namespace stemcut::stats
