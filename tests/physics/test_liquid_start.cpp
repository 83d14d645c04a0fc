// The start of a liquid run with a summed density (src/physics/liquid_start.hpp): the masses of each
// barotropic material are scaled so that the kernel sum gives back the run file's density in the bulk.
#include <gtest/gtest.h>

#include <cmath>

#include "core/hydro.hpp"
#include "methods/spsph/spsph.hpp"
#include "methods/ssph/ssph.hpp"
#include "physics/liquid_start.hpp"
#include "support/lattice.hpp"
#include "support/materials.hpp"

namespace spsph {
namespace {

TEST(LiquidStart, FactorsAreTheMedianRatioOfTheFluidParticlesOfEachCalibratedMaterial) {
  ParticleSet<2> p;
  p.resize(6);
  // Water: ratios 0.5, 0.8 (fluid) and 0.1 (a wall particle, left out of the median); air: 2 and 4.
  const std::vector<int> material = {0, 0, 0, 0, 1, 1};
  const std::vector<double> target = {1.0, 0.8, 0.9, 0.1, 2.0, 4.0};
  const std::vector<double> summed = {2.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  for (std::size_t k = 0; k < 6; ++k) {
    p.material_id[k] = material[k];
    p.mass[k] = 1.0;
  }
  p.particle_kind[3] = wall_particle;
  const EosTable eos({testing_support::tait_material("water", 1000.0, 15.0),
                      testing_support::ideal_gas_material("air", 1.4)});
  // The upper median of {0.5, 0.8, 0.9}: 0.8; the gas is left as it is unless every material is calibrated.
  const auto barotropic = liquid_start::mass_factors(p, target, summed, eos, false);
  EXPECT_EQ(barotropic, (std::vector<double>{0.8, 1.0}));
  const auto every = liquid_start::mass_factors(p, target, summed, eos, true);
  EXPECT_EQ(every, (std::vector<double>{0.8, 4.0}));
  liquid_start::scale_masses(p, every);
  // Walls share their liquid's factor.
  EXPECT_EQ(p.mass[3], 0.8);
  EXPECT_EQ(p.mass[5], 4.0);
}

template <class Method>
double summed_over_file_density(bool calibrate) {
  // A periodic water lattice at rho0 = 1000 with the Wendland C2 kernel at eta = 1.2348: its kernel sum is
  // not the lattice density (sum_j V W_ij = 1.0206 on the square lattice at h = eta dx; the h iteration moves
  // it).
  auto p = testing_support::lattice<2>(24, 1000.0, 0.0);
  const std::vector<double> file_density(p.mass.size(), 1000.0);
  RunConfig config;
  config.materials = {testing_support::tait_material("water", 1000.0, 15.0)};
  const auto box = testing_support::periodic_unit_box<2>();
  Hydro<Method, 2, WendlandC2> hydro(p, box, config);
  hydro.compute_density();
  if (calibrate) {
    liquid_start::scale_masses(p, liquid_start::mass_factors(p, file_density, p.density, hydro.eos(), false));
    hydro.compute_density();
  }
  return p.density[100] / 1000.0;
}

TEST(LiquidStart, CalibratedMassesGiveTheRunFilesDensityBack) {
  // Uncalibrated, the summed density of a lattice at rest is 2 % above the file's, which Tait's stiffness
  // (P = B [(rho/rho0)^7 - 1]) turns into 0.14 B of pressure; calibrated, the two agree to round-off.
  for (const bool spsph : {true, false}) {
    const double before =
        spsph ? summed_over_file_density<Spsph>(false) : summed_over_file_density<Ssph>(false);
    const double after = spsph ? summed_over_file_density<Spsph>(true) : summed_over_file_density<Ssph>(true);
    EXPECT_GT(before - 1.0, 0.015) << (spsph ? "spsph" : "ssph");
    EXPECT_NEAR(after, 1.0, 1e-12) << (spsph ? "spsph" : "ssph");
  }
}

}  // namespace
}  // namespace spsph
