// The smoothing-length prediction that starts each density pass's h iteration: it must move h towards
// the value the iteration converges to after the particles moved.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/hydro.hpp"
#include "integrators/leapfrog.hpp"
#include "methods/ssph/ssph.hpp"
#include "support/lattice.hpp"

namespace spsph {
namespace {

TEST(SmoothingLengthPrediction, MovesHTowardsTheValueTheIterationConvergesTo) {
  // A periodic 2D lattice with v_x = 0.1 sin(2 pi x): compressed where cos(2 pi x) < 0, expanded where it is
  // positive (div v = 0.2 pi cos(2 pi x), so h changes by up to 1.6 % over dt = 0.05).
  constexpr int n = 32;
  auto p = testing_support::lattice<2>(n, 1.0, 1.0, 0.0, 1u);
  const double two_pi = 2.0 * std::numbers::pi;
  for (auto k = std::size_t{0}; k < p.position.size(); ++k) {
    p.velocity[k] = Vec<2>(0.1 * std::sin(two_pi * p.position[k][0]), 0.0);
  }
  const auto box = testing_support::periodic_unit_box<2>();
  RunConfig config;
  config.h_tolerance = 1e-8;  // so that the converged h is the exact solution to far below the change
  Hydro<Ssph, 2, CubicSpline> hydro(p, box, config);
  hydro.compute_density();
  const std::vector<double> h_before = p.smoothing_length;
  const std::vector<double> divergence = p.velocity_divergence;
  const double dt = 0.05;
  for (auto k = std::size_t{0}; k < p.position.size(); ++k) {
    p.position[k] += dt * p.velocity[k];
    box.wrap(p.position[k]);
  }
  hydro.compute_density();
  double error_kept = 0.0;       // sum |h_before - h_converged|: no prediction
  double error_predicted = 0.0;  // sum |h_predicted - h_converged|
  for (auto k = std::size_t{0}; k < p.position.size(); ++k) {
    const double predicted = predicted_smoothing_length<2>(h_before[k], divergence[k], dt);
    error_kept += std::abs(h_before[k] - p.smoothing_length[k]);
    error_predicted += std::abs(predicted - p.smoothing_length[k]);
  }
  // First order in dt, so what remains is the second-order term and div v's SPH estimate: measured 0.012 of
  // the change. A prediction of the wrong sign doubles the error (ratio about 2); 0.2 leaves room for
  // another kernel or eta, and fails any prediction that is not first-order right.
  EXPECT_LT(error_predicted, 0.2 * error_kept) << "kept " << error_kept << ", predicted " << error_predicted;
}

}  // namespace
}  // namespace spsph
