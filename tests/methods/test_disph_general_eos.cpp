// DISPH's general-EoS form (Y = m P / rho, integrated) against its pressure-energy form, the rate of Y, a
// liquid at rest, and its pressure clamp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/hydro.hpp"
#include "integrators/leapfrog.hpp"
#include "methods/registry.hpp"
#include "support/lattice.hpp"
#include "support/materials.hpp"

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
ParticleSet<2> run_disph(const Material& material, int steps, double viscosity_alpha) {
  auto p = disordered_box();
  const auto box = testing_support::periodic_unit_box<2>();
  RunConfig config;
  config.materials = {material};
  config.viscosity_alpha = viscosity_alpha;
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
  // With p_inf = 0 the stiffened gas is the ideal gas, but it goes through the integrated Y instead of
  // (gamma-1) m u. Without viscosity dY/dt is the energy equation's adiabatic rate times (gamma-1) m, term
  // for term: 20 steps agree to round-off (measured: positions identical, pressures within 1.1e-15), bound
  // 1e-12. A rate with the wrong factor, or without the grad-h factor f_ij (measured 1.7e-3), fails it.
  {
    const auto a = run_disph(ideal, 20, 0.0);
    const auto b = run_disph(stiffened, 20, 0.0);
    for (std::size_t k = 0; k < a.position.size(); ++k) {
      EXPECT_LT((a.position[k] - b.position[k]).norm(), 1e-12) << "particle " << k;
      EXPECT_NEAR(a.pressure[k], b.pressure[k], 1e-12 * a.pressure[k]) << "particle " << k;
    }
  }
  // With viscosity u is heated and Y, integrated adiabatically, is not: at Mach ~0.15 (the random velocities
  // of 0.2 against c = 1.29) 20 steps part the pressures by up to 5.3e-3 (measured), bound 1e-2; positions by
  // 4.0e-7, bound 1e-5 of the spacing 1/16 (6.3e-7).
  {
    const auto a = run_disph(ideal, 20, 1.0);
    const auto b = run_disph(stiffened, 20, 1.0);
    for (std::size_t k = 0; k < a.position.size(); ++k) {
      EXPECT_LT((a.position[k] - b.position[k]).norm(), 1e-5 / 16.0) << "particle " << k;
      EXPECT_NEAR(a.pressure[k], b.pressure[k], 1e-2 * a.pressure[k]) << "particle " << k;
    }
  }
}

/// Y(rho) = m P(rho) / rho of a Tait liquid with a background pressure (the in-air scenes' form).
Material tait_with_background(double background_pressure) {
  Material tait = testing_support::tait_material("water", 1000.0, 20.0);
  tait.parameters["background_pressure"] = background_pressure;
  return tait;
}

TEST(DisphGeneralEos, PressureWeightRateIsTheDerivativeOfMPOverRhoUnderCompression) {
  // Uniform compression, div v = -d: rho(t) = rho exp(d t). The rate must be d/dt [m P(rho(t)) / rho(t)],
  // here by a central difference of step 1e-6 / d (its error, O(step^2) relative, ~1e-12, far below 1e-8).
  const EosTable eos({tait_with_background(1e4)});
  const double mass = 0.4;
  const double d = 3.0;
  const double step = 1e-6 / d;
  for (const double rho : {990.0, 1000.0, 1020.0}) {
    const auto weight = [&](double t) {
      const double r = rho * std::exp(d * t);
      return mass * eos.pressure(0, r, 0.0) / r;
    };
    const double finite_difference = (weight(step) - weight(-step)) / (2.0 * step);
    const double rate =
        Disph::pressure_weight_rate(mass, rho, eos.pressure(0, rho, 0.0), eos.sound_speed(0, rho, 0.0), -d);
    EXPECT_NEAR(rate, finite_difference, 1e-8 * std::abs(finite_difference)) << "rho = " << rho;
  }
}

TEST(DisphGeneralEos, ForcePassGivesTheRateOfYUnderAUniformCompression) {
  // A 32^2 lattice of Tait liquid in an open box with v = -eps (r - r_c), div v = -2 eps: every interior
  // particle's dY/dt from the force pass must equal d/dt [m P(rho) / rho] at rho(t) = rho exp(2 eps t).
  // Tolerance 1e-2: the lattice sum's div v differs from -2 eps by the kernel's discrete normalisation
  // (sum_j r_ij . grad W_ij against -D n_i at eta = 1.2348; measured 4.3e-3 on every interior particle). The
  // P / rho term is 2.5 % of c^2 at P_b = 1e4 Pa and 25 % at 1e5 Pa, so a rate without it, or with a wrong
  // sign or factor, fails.
  for (const double background_pressure : {1e4, 1e5}) {
    auto p = testing_support::lattice<2>(32, 1000.0, 1.0);
    Box<2> box = testing_support::periodic_unit_box<2>();
    box.periodic.fill(false);
    const double eps = 0.5;
    const Vec<2> centre(0.5, 0.5);
    for (std::size_t k = 0; k < p.position.size(); ++k) p.velocity[k] = -eps * (p.position[k] - centre);
    RunConfig config;
    config.materials = {tait_with_background(background_pressure)};
    const EosTable eos(config.materials);
    Hydro<Disph, 2, CubicSpline> hydro(p, box, config);
    ASSERT_TRUE(hydro.integrated_fields().pseudo_mass);
    // Y from rho0 (P(rho0) = P_b), as a scene's run file starts it; the open box's edge rows sum to about
    // half the density and are clamped, the interior is a uniform liquid.
    for (auto& y : p.pseudo_mass) y = p.mass[0] * background_pressure / 1000.0;
    hydro.compute_density();
    hydro.compute_forces();
    int interior = 0;
    for (std::size_t k = 0; k < p.position.size(); ++k) {
      if ((p.position[k] - centre).lpNorm<Eigen::Infinity>() > 0.3) continue;
      ++interior;
      const double rho = p.density[k];
      const double step = 1e-7;
      const auto weight = [&](double t) {
        const double r = rho * std::exp(2.0 * eps * t);
        return p.mass[k] * eos.pressure(0, r, 0.0) / r;
      };
      const double finite_difference = (weight(step) - weight(-step)) / (2.0 * step);
      EXPECT_NEAR(p.pseudo_mass_rate[k], finite_difference, 1e-2 * std::abs(finite_difference))
          << "particle " << k << ", P_b = " << background_pressure;
    }
    EXPECT_GT(interior, 300);
  }
}

/// The largest |rho / rho0 - 1| after each of up to `steps` steps of Tait water (rho0 = 1000, c0 = 20) at
/// rest at P_b on a 16^2 periodic lattice jittered by 2 % of the spacing, Y from rho0 (as a run file starts
/// it); stops early once it passes 1 or a Y turns non-positive (infinity: the run has left rest; the next
/// passes would be on 1e20 velocities).
std::vector<double> liquid_at_rest(double background_pressure, int steps) {
  auto p = testing_support::lattice<2>(16, 1000.0, 1.0, 0.02, 5u);
  const auto box = testing_support::periodic_unit_box<2>();
  RunConfig config;
  config.materials = {tait_with_background(background_pressure)};
  for (auto& y : p.pseudo_mass) y = p.mass[0] * background_pressure / 1000.0;
  Hydro<Disph, 2, CubicSpline> hydro(p, box, config);
  Leapfrog<Disph, 2, CubicSpline> leapfrog(hydro);
  hydro.compute_density();
  hydro.compute_forces();
  const double dt = 0.2 * (1.2348 / 16.0) / 20.0;  // CFL 0.2 on c0
  std::vector<double> worst;
  for (int s = 0; s < steps; ++s) {
    try {
      leapfrog.step(p, box, dt);
    } catch (const InstabilityError&) {  // a non-positive Y: the run has left rest too
      worst.push_back(std::numeric_limits<double>::infinity());
      break;
    }
    double w = 0.0;
    for (const double rho : p.density)
      w = std::max(w, std::isfinite(rho) ? std::abs(rho / 1000.0 - 1.0) : 1e300);
    worst.push_back(w);
    if (w > 1.0) break;
  }
  return worst;
}

TEST(DisphGeneralEos, ALiquidStaysAtRestWhereRhoCSquaredIsAtMostTwiceP) {
  // rho c^2 / P = 1 (P_b = 4e5 Pa): a local expansion lowers rho = m y / Y, so the weight is restoring. The
  // jittered start's density error (2.8 %) must not grow over 400 steps (0.5 sound crossings of the box):
  // measured at most 4.0 %, bound 5 %.
  const auto worst = liquid_at_rest(4e5, 400);
  ASSERT_EQ(worst.size(), 400U);
  EXPECT_LT(*std::max_element(worst.begin(), worst.end()), 0.05);
}

TEST(DisphGeneralEos, ALiquidLeavesRestWhereRhoCSquaredIsFarAboveP) {
  // rho c^2 / P = 40 (P_b = 1e4 Pa; water at 1e5 Pa is ~2e4): d ln Y = (rho c^2 / P - 1) d ln rho, so a
  // particle's own expansion lowers its Y faster than its neighbours' sum y and raises rho = m y / Y: the
  // mode grows, integrated Y or not (docs/free_surfaces.md "DISPH with a liquid"). Measured: a Y turns
  // non-positive at step 4 (with the old closure Y = m P / rho of the last pass the density error passed
  // 100 % at step 1); bound 10 steps.
  const auto worst = liquid_at_rest(1e4, 10);
  EXPECT_GT(worst.back(), 1.0);
  EXPECT_LE(worst.size(), 10U);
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
