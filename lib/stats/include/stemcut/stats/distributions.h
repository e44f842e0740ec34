// Quantiles and tail probabilities of the distributions the analyses need.
#pragma once

namespace stemcut::stats {

// Quantile of Student's t with `dof` degrees of freedom (dof > 0), p in (0, 1).
double StudentTQuantile(double p, double dof);
// Two-sided p-value of a t statistic: P(|T| ≥ |t|).
double StudentTTwoSidedP(double t, double dof);
// Upper tail of the F distribution: P(F ≥ f) with (d1, d2) degrees of freedom.
double FUpperTail(double f, double d1, double d2);

}  // namespace stemcut::stats
