// DISPH's general-EoS form (Y = m P / rho) against its pressure-energy form, and its pressure clamp.
#include <gtest/gtest.h>

#include <random>

#include "core/hydro.hpp"
#include "integrators/leapfrog.hpp"
#include "methods/registry.hpp"
#include "support/lattice.hpp"

namespace spsph {
namespace {

ParticleSet<2> disordered_box() {
  auto p = testing_support::lattice<2>(16, 1.0, 1.5, 0.2, 9u);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> gauss(0.0, 0.2);
  for (auto& v : p.velocity) v = Vec<2>(gauss(rng), gauss(rng));
  return p;
}

/// Runs `steps` steps of DISPH with the given material; Y starts from m P / rho at the summed density.
ParticleSet<2> run_disph(const Material& material, int steps) {
  auto p = disordered_box();
  const auto box = testing_support::periodic_unit_box<2>();
  RunConfig config;
  config.materials = {material};
  {
    Hydro<Ssph, 2, CubicSpline> estimate(p, box, config);
    estimate.compute_density();
    const EosTable eos(config.materials);
    for (std::size_t k = 0; k < p.position.size(); ++k) {
      p.pseudo_mass[k] = p.mass[k] * eos.pressure(0, p.density[k], p.internal_energy[k]) / p.density[k];
    }
  }
  Hydro<Disph, 2, CubicSpline> hydro(p, box, config);
  Leapfrog<Disph, 2, CubicSpline> leapfrog(hydro);
  hydro.compute_density();
  hydro.compute_forces();
  for (int s = 0; s < steps; ++s) leapfrog.step(p, box, 2e-4);
  return p;
}

TEST(DisphGeneralEos, EqualsThePressureEnergyFormForAnIdealGas) {
  Material ideal;
  ideal.parameters = {{"gamma", 5.0 / 3.0}};
  Material stiffened;
  stiffened.eos = "stiffened_gas";
  stiffened.parameters = {{"gamma", 5.0 / 3.0}, {"p_inf", 0.0}};
  const auto a = run_disph(ideal, 20);
  const auto b = run_disph(stiffened, 20);
  // With p_inf = 0 the stiffened gas is the ideal gas, but it goes through Y = m P / rho carried from the
  // previous step instead of (gamma-1) m u: Y lags u by one step, an O(dt du/dt / u) ~ 4e-4 relative
  // difference in the weights; over 20 steps that moves positions by ~1e-7 (measured 1.8e-7), so 1e-5 of
  // the spacing (6e-7) bounds it. An error in the general path (a wrong rho = m y / Y, a stale Y never
  // updated) changes the pressure by percent, which the 1e-3 pressure check catches.
  double worst = 0.0;
  for (std::size_t k = 0; k < a.position.size(); ++k) {
    worst = std::max(worst, (a.position[k] - b.position[k]).norm());
    EXPECT_NEAR(a.pressure[k], b.pressure[k], 1e-3 * a.pressure[k]);
  }
  EXPECT_LT(worst, 1e-5 / 16.0);
}

TEST(DisphGeneralEos, NonPositivePressureIsClampedAndCounted) {
  Material stiffened;
  stiffened.eos = "stiffened_gas";
  // (gamma - 1) rho u = 4 * 1.5 rho = 6 rho against gamma p_inf = 5 * 2 = 10: the EoS pressure is negative
  // wherever rho < 1.67 (here rho = 1 within the lattice's +-10 %), which DISPH cannot represent: every
  // particle is clamped.
  stiffened.parameters = {{"gamma", 5.0}, {"p_inf", 2.0}};
  auto p = disordered_box();
  const auto box = testing_support::periodic_unit_box<2>();
  RunConfig config;
  config.materials = {stiffened};
  for (auto& y : p.pseudo_mass) y = 1e-3;
  Hydro<Disph, 2, CubicSpline> hydro(p, box, config);
  hydro.compute_density();
  int clamped = 0;
  for (std::size_t k = 0; k < p.position.size(); ++k) {
    clamped += p.pressure_clamped[k];
    EXPECT_GT(p.pressure[k], 0.0);
  }
  EXPECT_EQ(clamped, static_cast<int>(p.position.size()));
}

}  // namespace
}  // namespace spsph
