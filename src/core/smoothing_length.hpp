// The iteration of one particle's smoothing length: h_i from n_i h_i^D = eta^D.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "methods/pair.hpp"

namespace spsph {

/// How the iteration of one particle's h ended.
enum class SmoothingLengthOutcome {
  converged,    // n h^D = eta^D within the tolerance: h, and the number sums at h
  needs_reach,  // an h tried has its support beyond the candidates' reach: support_needed
  left_range,   // h left [h_min, h_max], or 100 iterations did not converge: the last h
};

template <int Dim>
struct SmoothingLengthResult {
  SmoothingLengthOutcome outcome = SmoothingLengthOutcome::left_range;
  double h = 0.0;
  double support_needed = 0.0;
  DensityAcc<Dim> sums;  // number_density, dn_dh and neighbours at h (converged)
};

/// Newton-Raphson on n(h) h^D - eta^D (target = eta^D), steps clipped to [h/2, 2h], with a bisection
/// fallback within the bracket found so far (docs/method.md "The choices"), from `h`; converged when
/// |n h^D - eta^D| <= tolerance D eta^D. number_sums(h) gives n_i and dn_i/dh over the candidates within
/// `reach`, so the iteration stops (needs_reach) at the first h whose support lies beyond it.
template <int Dim, class Kernel, class NumberSums>
SmoothingLengthResult<Dim> iterate_smoothing_length(double h, double target, double tolerance, double h_min,
                                                    double h_max, double reach,
                                                    const NumberSums& number_sums) {
  using Outcome = SmoothingLengthOutcome;
  double h_low = 0.0;
  double h_high = std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration < 100; ++iteration) {
    if (!(h >= h_min && h <= h_max)) return {Outcome::left_range, h, 0.0, {}};
    const double support = Kernel::template support<Dim>(h);
    if (support > reach) return {Outcome::needs_reach, h, support, {}};
    const DensityAcc<Dim> s = number_sums(h);
    const double h_pow = std::pow(h, Dim);
    const double residual = s.number_density * h_pow - target;
    if (std::abs(residual) <= tolerance * Dim * target) return {Outcome::converged, h, 0.0, s};
    if (residual < 0.0) {
      h_low = h;
    } else {
      h_high = h;
    }
    const double slope = s.dn_dh * h_pow + Dim * s.number_density * h_pow / h;
    double h_next = slope > 0.0 ? h - residual / slope : -1.0;
    h_next = std::clamp(h_next, 0.5 * h, 2.0 * h);
    if (!(h_next > h_low && h_next < h_high)) {
      h_next = std::isfinite(h_high) ? 0.5 * (h_low + h_high) : 2.0 * h;
    }
    h = h_next;
  }
  return {Outcome::left_range, h, 0.0, {}};
}

}  // namespace spsph
