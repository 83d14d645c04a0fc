// The time-step criteria of particle_time_step: CFL, the acceleration limit C_a sqrt(h / |a|) and the viscous
// limit C_v h^2 / nu.
#include <gtest/gtest.h>

#include <cmath>

#include "integrators/leapfrog.hpp"
#include "kernels/kernels.hpp"

namespace spsph {
namespace {

ParticleSet<2> one_particle(double h, double sound_speed, double acceleration) {
  ParticleSet<2> p;
  p.resize(1);
  p.smoothing_length[0] = h;
  p.sound_speed[0] = sound_speed;
  p.signal_velocity[0] = 2.0 * sound_speed;
  p.acceleration[0] = Vec<2>(0.6 * acceleration, -0.8 * acceleration);
  p.size_optional_fields(false, false, false);  // no per-particle alpha: viscosity_alpha applies, as in a run
  return p;
}

TEST(TimeStep, AccelerationLimitBindsWhereTheForceIsLargeForItsSoundSpeed) {
  // h = 0.01, c = 1 (CFL: 2 0.1 gamma_K h / 2c = 1.9e-3 for Wendland C2), |a| = 1e4: sqrt(h / |a|) = 1e-3.
  RunConfig config;
  config.viscosity_alpha = 0.0;
  const auto p = one_particle(0.01, 1.0, 1e4);
  EXPECT_DOUBLE_EQ(particle_time_step<WendlandC2>(p, config, 0), 0.25 * 1e-3);
  config.acceleration_cfl = 0.0;  // off: the CFL step, which the acceleration limit is 7.6x below
  EXPECT_DOUBLE_EQ(particle_time_step<WendlandC2>(p, config, 0),
                   2.0 * 0.1 * WendlandC2::gamma<2>() * 0.01 / 2.0);
}

TEST(TimeStep, ViscousLimitBindsForALargeAlpha) {
  // nu = alpha h v_sig / (2 (D + 2)) = 50 0.01 2 / 8 = 0.125: C_v h^2 / nu = 0.125 1e-4 / 0.125 = 1e-4, below
  // the CFL step 1.9e-3 (the viscous limit is 2 (D + 2) C_v / alpha = 1 / alpha of h / v_sig: it binds only
  // for alpha above ~3, beyond any scene's).
  RunConfig config;
  config.viscosity_alpha = 50.0;
  const auto p = one_particle(0.01, 1.0, 0.0);
  EXPECT_DOUBLE_EQ(particle_time_step<WendlandC2>(p, config, 0), 1e-4);
  config.viscosity_alpha = 1.0;  // the default alpha: the CFL step
  EXPECT_DOUBLE_EQ(particle_time_step<WendlandC2>(p, config, 0),
                   2.0 * 0.1 * WendlandC2::gamma<2>() * 0.01 / 2.0);
}

}  // namespace
}  // namespace spsph
