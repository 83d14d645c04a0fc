// SPSPH's pseudo-density diffusion carried by Z, on a static disordered particle set (diffusion only).
#include <gtest/gtest.h>

#include <numeric>

#include "core/hydro.hpp"
#include "methods/spsph/spsph.hpp"
#include "support/lattice.hpp"

namespace spsph {
namespace {

struct DiffusionRun {
  ParticleSet<2> particles;
  std::vector<double> y_variance;  // after each step
  double z_total_start = 0.0;
  double z_total_end = 0.0;
};

double variance(const std::vector<double>& v) {
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double s = 0.0;
  for (double x : v) s += (x - mean) * (x - mean);
  return s / static_cast<double>(v.size());
}

/// Positions and velocities frozen; Z advanced by forward Euler with dZ/dt from the force pass.
DiffusionRun run_diffusion(const std::string& variant, double dt, int steps) {
  DiffusionRun run;
  run.particles = testing_support::lattice<2>(24, 1.0, 1.5, 0.35, 3u);
  auto& p = run.particles;
  const auto box = testing_support::periodic_unit_box<2>();
  RunConfig config;
  config.diffusion_alpha = 1.0;
  config.spsph_variant = variant;
  if (variant == "integrated") {
    RunConfig summed = config;
    summed.spsph_variant = "summed";
    Hydro<Spsph, 2, CubicSpline>(p, box, summed).compute_density();  // start y from its summed value
  }
  Hydro<Spsph, 2, CubicSpline> hydro(p, box, config);
  run.z_total_start = std::accumulate(p.pseudo_mass.begin(), p.pseudo_mass.end(), 0.0);
  for (int s = 0; s < steps; ++s) {
    hydro.compute_density();
    hydro.compute_forces();
    for (std::size_t k = 0; k < p.position.size(); ++k) {
      p.pseudo_mass[k] += dt * p.pseudo_mass_rate[k];
      // Only the diffusion part of dy/dt acts: v = 0 makes the continuity term vanish.
      if (variant == "integrated") p.pseudo_density[k] += dt * p.pseudo_density_rate[k];
    }
    hydro.compute_density();
    run.y_variance.push_back(variance(p.pseudo_density));
  }
  run.z_total_end = std::accumulate(p.pseudo_mass.begin(), p.pseudo_mass.end(), 0.0);
  return run;
}

/// max_i |(Z/y)_i after - (Z/y)_i before| / (Z/y)_i before, for one step of size dt.
double volume_change(const std::string& variant, double dt) {
  DiffusionRun before = run_diffusion(variant, dt, 0);
  auto& p0 = before.particles;
  const auto box = testing_support::periodic_unit_box<2>();
  RunConfig config;
  config.spsph_variant = variant == "integrated" ? "summed" : variant;
  Hydro<Spsph, 2, CubicSpline>(p0, box, config).compute_density();
  DiffusionRun after = run_diffusion(variant, dt, 1);
  double worst = 0.0;
  for (std::size_t k = 0; k < p0.position.size(); ++k) {
    const double v0 = p0.pseudo_mass[k] / p0.pseudo_density[k];
    const double v1 = after.particles.pseudo_mass[k] / after.particles.pseudo_density[k];
    worst = std::max(worst, std::abs(v1 - v0) / v0);
  }
  return worst;
}

// dt below the explicit limit 0.1 h^2 / D (docs/method.md "The choices") for D = h c: dt ~ 0.1 h / c.
constexpr double stable_dt = 0.1 * 1.2348 / 24 / 1.29;

TEST(SpsphDiffusion, SumOfPseudoMassIsConservedAndVarianceOfYDecreases) {
  const DiffusionRun run = run_diffusion("summed", stable_dt, 20);
  // D_ij and the mean gradient are pair-symmetric, so the Z-rates cancel pairwise: round-off only.
  EXPECT_NEAR(run.z_total_end, run.z_total_start, 1e-13 * run.z_total_start);
  for (std::size_t s = 1; s < run.y_variance.size(); ++s) {
    EXPECT_LT(run.y_variance[s], run.y_variance[s - 1]) << "step " << s;
  }
}

TEST(SpsphDiffusion, PrintedSignAntiDiffuses) {
  const DiffusionRun run = run_diffusion("printed_sign", stable_dt, 20);
  // The seed's printed "-D lap y" (docs/method.md "Errata") makes local maxima of y grow.
  EXPECT_GT(run.y_variance.back(), run.y_variance.front());
}

TEST(SpsphDiffusion, IntegratedVariantKeepsTheVolumeElementExactly) {
  // dZ = (Z/y) D lap y and dy = D lap y with the same pair terms: Z/y is unchanged up to round-off,
  // at any dt (the compensation of seed eq. 7 holds exactly for the integrated pseudo-density).
  EXPECT_LT(volume_change("integrated", stable_dt), 1e-13);
  const DiffusionRun run = run_diffusion("integrated", stable_dt, 20);
  EXPECT_NEAR(run.z_total_end, run.z_total_start, 1e-13 * run.z_total_start);
}

TEST(SpsphDiffusion, SummedVariantChangesTheVolumeElementAtFirstOrder) {
  // With y re-summed, dy_i = sum_j W_ij dZ_j is the kernel-smoothed D lap y, not D lap y_i itself, so
  // Z/y changes at first order in dt: halving dt halves the change (ratio 2, not 4). This is the measured
  // reason why the summed variant moves noise from y into Z (README, "SPSPH diffusion").
  const double full = volume_change("summed", stable_dt);
  const double half = volume_change("summed", 0.5 * stable_dt);
  EXPECT_GT(full, 1e-6);
  EXPECT_NEAR(full / half, 2.0, 0.1);
}

}  // namespace
}  // namespace spsph
