// Uniform gravity through the KDK integrator: free fall of a lone particle and of a periodic lattice.
#include <gtest/gtest.h>

#include <cmath>

#include "core/hydro.hpp"
#include "integrators/leapfrog.hpp"
#include "support/lattice.hpp"
#include "support/materials.hpp"
#include "support/typed.hpp"

namespace spsph {
namespace {

TEST(Gravity, LoneParticleFallsByHalfGTSquared) {
  // One WCSPH particle (constant h, so it needs no neighbours) at rest density: P = 0 and no pair, so
  // its acceleration is g exactly, and KDK integrates a constant acceleration exactly.
  ParticleSet<2> p;
  p.resize(1);
  p.position[0] = Vec<2>(5.0, 9.0);
  p.mass[0] = 1.0;
  p.density[0] = 1000.0;
  p.pseudo_density[0] = 1000.0;
  p.smoothing_length[0] = 0.1;
  Box<2> box;
  box.size = Vec<2>(10.0, 10.0);
  RunConfig config;
  config.materials = {testing_support::tait_material("water", 1000.0, 10.0)};
  config.gravity_x = 0.5;
  config.gravity_y = -9.81;
  Hydro<Wcsph, 2, WendlandC2> hydro(p, box, config);
  Leapfrog<Wcsph, 2, WendlandC2> leapfrog(hydro);
  hydro.compute_density();
  hydro.compute_forces();
  const double dt = 1e-3;
  const int steps = 800;
  for (int s = 0; s < steps; ++s) leapfrog.step(p, box, dt);
  const double t = dt * steps;
  // Exact in exact arithmetic; each of the 800 drifts rounds x to 1 ulp (~2e-15 of |x| ~ 10), so the
  // accumulated error is below 800 * 2e-15 ~ 2e-12: 1e-11 bounds it, while an O(dt) integrator error
  // (first-order kick) would be g t dt / 2 ~ 4e-3.
  EXPECT_NEAR(p.position[0][0], 5.0 + 0.5 * 0.5 * t * t, 1e-11);
  EXPECT_NEAR(p.position[0][1], 9.0 - 0.5 * 9.81 * t * t, 1e-11);
  EXPECT_NEAR(p.velocity[0][1], -9.81 * t, 1e-11);
}

template <class M>
class LatticeFallTest : public ::testing::Test {};
TYPED_TEST_SUITE(LatticeFallTest, testing_support::MethodTypes);

TYPED_TEST(LatticeFallTest, PeriodicLatticeFallsRigidly) {
  using Method = TypeParam;
  // A uniform periodic gas lattice under gravity: the internal forces cancel pair by pair by symmetry, so
  // every particle moves by g t^2 / 2 (mod the box) and the lattice keeps its shape.
  auto p = testing_support::lattice<2>(12, 1.0, 1.5);
  const auto box = testing_support::periodic_unit_box<2>();
  RunConfig config;
  config.gravity_y = -2.0;
  if constexpr (Method::traits.density_by_continuity) {
    Hydro<Ssph, 2, CubicSpline>(p, box, config).compute_density();
    p.pseudo_density = p.density;
  }
  const auto start = p.position;
  Hydro<Method, 2, CubicSpline> hydro(p, box, config);
  Leapfrog<Method, 2, CubicSpline> leapfrog(hydro);
  hydro.compute_density();
  hydro.compute_forces();
  const double dt = 2e-3;
  const int steps = 100;
  for (int s = 0; s < steps; ++s) leapfrog.step(p, box, dt);
  const double t = dt * steps;
  const Vec<2> drop(0.0, -0.5 * 2.0 * t * t);
  double worst = 0.0;
  for (std::size_t k = 0; k < p.position.size(); ++k) {
    worst = std::max(worst, box.separation(p.position[k], start[k] + drop).norm());
  }
  // Pair-force round-off on the exact lattice is ~1e-16 of P / (rho h) ~ 1e-14 per step; over 100 steps of
  // dt^2 that moves particles by < 1e-15, and the drifts round x by ~1e-16 each: 1e-12 of the unit box
  // bounds both, while a missing gravity term is off by the whole drop, 0.04.
  EXPECT_LT(worst, 1e-12);
}

}  // namespace
}  // namespace spsph
