// The time-dependent viscosity switch (viscosity_switch = cullen_dehnen): alpha_i rises in a converging
// flow, decays with tau = H / (l c) in a uniform flow and stays low in pure shear. div v comes from the
// real density pass on a 32^2 periodic lattice.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/hydro.hpp"
#include "methods/ssph/ssph.hpp"
#include "support/lattice.hpp"

namespace spsph {
namespace {

constexpr int kSide = 32;
constexpr double kAlphaMax = 1.0;
constexpr double kInternalEnergy = 1.5;  // gamma 5/3, rho 1: P = 1, c = sqrt(5/3)

RunConfig switch_config() {
  RunConfig config = RunConfig();
  config.viscosity_switch = "cullen_dehnen";
  config.viscosity_alpha = kAlphaMax;
  return config;
}

template <class Field>
void set_velocity(ParticleSet<2>& p, Field field) {
  for (std::size_t k = 0; k < p.position.size(); ++k) p.velocity[k] = field(p.position[k]);
}

double support_over_h() { return CubicSpline::gamma<2>(); }

TEST(ViscositySwitch, ParsesAsTimeDependentAlphaWithBalsara) {
  const MethodParameters m = method_parameters(switch_config());
  EXPECT_TRUE(m.time_dependent_alpha);
  EXPECT_TRUE(m.balsara_switch);
  EXPECT_FALSE(method_parameters(RunConfig()).time_dependent_alpha);
}

TEST(ViscositySwitch, RisesInAConvergingFlow) {
  // v_x = -A sin(2 pi x): div v = -2 pi A cos(2 pi x), converging near x = 0; A doubles over dt, so
  // d(div v)/dt = -2 pi (A2 - A1) / dt there and alpha_i jumps to alpha_loc at once (here ~0.64).
  auto p = testing_support::lattice<2>(kSide, 1.0, kInternalEnergy);
  const auto box = testing_support::periodic_unit_box<2>();
  Hydro<Ssph, 2, CubicSpline> hydro(p, box, switch_config());
  const double two_pi = 2.0 * std::numbers::pi;
  const double a1 = 0.05;
  const double a2 = 0.15;
  const double dt = 1e-3;
  const auto flow = [two_pi](double amplitude) {
    return [two_pi, amplitude](const Vec<2>& r) { return Vec<2>(-amplitude * std::sin(two_pi * r[0]), 0.0); };
  };
  set_velocity(p, flow(a1));
  hydro.compute_density();
  viscosity::start_alpha(p);
  set_velocity(p, flow(a2));
  hydro.compute_density();
  viscosity::update_alpha(p, dt, support_over_h(), kAlphaMax);

  const std::size_t centre = static_cast<std::size_t>(std::distance(
      p.viscosity_alpha.begin(), std::max_element(p.viscosity_alpha.begin(), p.viscosity_alpha.end())));
  const double support = support_over_h() * p.smoothing_length[centre];
  const double expected = viscosity::local_alpha(-two_pi * a2, -two_pi * (a2 - a1) / dt, support,
                                                 p.sound_speed[centre], kAlphaMax);
  // The peak sits at the lattice column nearest x = 0 (cos(2 pi x) = 0.995 there, dx/2 = 1/64 away),
  // and the SPH div v of a sine resolved by 32 particles is low by ~1% (kernel smoothing): 5% covers both.
  EXPECT_NEAR(p.viscosity_alpha[centre], expected, 0.05 * expected);
  EXPECT_GT(expected, 0.5 * kAlphaMax);  // the chosen flow is a strong compression: S > c^2
  // Where the flow diverges (x near 1/2) alpha stays 0.
  for (std::size_t k = 0; k < p.position.size(); ++k) {
    if (std::abs(p.position[k][0] - 0.5) < 0.1) {
      EXPECT_EQ(p.viscosity_alpha[k], 0.0) << k;
    }
  }
}

TEST(ViscositySwitch, DecaysWithItsTimeScaleInAUniformFlow) {
  // Uniform velocity: v_ij = 0, div v = 0 exactly, so alpha_loc = 0 and alpha = alpha_0 exp(-t / tau),
  // tau = H / (l c). The update integrates the decay exactly per step: only round-off (1e-12) separates
  // 100 steps from one exponential.
  auto p = testing_support::lattice<2>(kSide, 1.0, kInternalEnergy, 0.1, 7u);
  const auto box = testing_support::periodic_unit_box<2>();
  Hydro<Ssph, 2, CubicSpline> hydro(p, box, switch_config());
  set_velocity(p, [](const Vec<2>&) { return Vec<2>(1.0, 0.5); });
  hydro.compute_density();
  viscosity::start_alpha(p);
  std::fill(p.viscosity_alpha.begin(), p.viscosity_alpha.end(), kAlphaMax);
  const double dt = 5e-3;
  const int steps = 100;
  for (int s = 0; s < steps; ++s) viscosity::update_alpha(p, dt, support_over_h(), kAlphaMax);
  for (std::size_t k = 0; k < p.position.size(); ++k) {
    const double tau =
        support_over_h() * p.smoothing_length[k] / (viscosity::alpha_decay_length * p.sound_speed[k]);
    EXPECT_NEAR(p.viscosity_alpha[k], kAlphaMax * std::exp(-steps * dt / tau), 1e-12) << k;
  }
  // The decay is real over this time: steps * dt = 0.5 is about 2.3 tau (tau = H / (l c) = 0.069 / (0.25
  // * 1.29)).
  EXPECT_LT(p.viscosity_alpha[0], 0.2 * kAlphaMax);
}

TEST(ViscositySwitch, StaysLowInPureShear) {
  // v_x = A sin(2 pi y), A ramped over 20 steps like the converging case: div v = 0 analytically, so alpha
  // must stay far below the converging flow's ~0.9; with a jittered lattice (0.05 dx) the SPH div v is
  // not exactly zero. Measured max alpha: 1.9e-3; bound 0.05 alpha_max (25x margin, and 13x below the
  // converging flow's 0.64). The Balsara factor B of the pair term is small in shear as well (measured
  // 0.049 where |cos(2 pi y)| > 0.5; bound 0.2).
  auto p = testing_support::lattice<2>(kSide, 1.0, kInternalEnergy, 0.05, 3u);
  const auto box = testing_support::periodic_unit_box<2>();
  Hydro<Ssph, 2, CubicSpline> hydro(p, box, switch_config());
  const double two_pi = 2.0 * std::numbers::pi;
  const double dt = 1e-3;
  double max_alpha = 0.0;
  double max_balsara = 0.0;
  for (int s = 0; s <= 20; ++s) {
    const double amplitude = 0.05 * (1.0 + s / 20.0);
    set_velocity(p, [&](const Vec<2>& r) { return Vec<2>(amplitude * std::sin(two_pi * r[1]), 0.0); });
    hydro.compute_density();
    if (s == 0) {
      viscosity::start_alpha(p);
      continue;
    }
    viscosity::update_alpha(p, dt, support_over_h(), kAlphaMax);
    max_alpha = std::max(max_alpha, *std::max_element(p.viscosity_alpha.begin(), p.viscosity_alpha.end()));
    for (std::size_t k = 0; k < p.position.size(); ++k) {
      // B only where the shear is strong (|cos(2 pi y)| > 0.5); at its nodes curl v -> 0 as well.
      if (std::abs(std::cos(two_pi * p.position[k][1])) > 0.5)
        max_balsara = std::max(max_balsara, p.balsara[k]);
    }
  }
  std::printf("pure shear: max alpha %.3g, max Balsara B %.3g\n", max_alpha, max_balsara);
  EXPECT_LT(max_alpha, 0.05 * kAlphaMax);
  EXPECT_LT(max_balsara, 0.2);
}

}  // namespace
}  // namespace spsph
