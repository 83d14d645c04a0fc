// WCSPH's delta-SPH density diffusion acts within one material: across a contact of two materials at rest
// (water under a 1000x lighter gas) the density is discontinuous by construction and must not diffuse.
#include <gtest/gtest.h>

#include <cmath>

#include "core/hydro.hpp"
#include "methods/wcsph/wcsph.hpp"
#include "support/lattice.hpp"

namespace spsph {
namespace {

Material tait(const std::string& name, double rho0) {
  Material m;
  m.name = name;
  m.eos = "tait";
  m.parameters = {{"rho0", rho0}, {"c0", 10.0}, {"gamma", 7.0}};
  return m;
}

/// The largest |drho/dt| of a periodic lattice at rest, dense (1000) in y < 0.5 and light (1) above, as two
/// materials (or, two_materials false, one material at those densities).
double largest_density_rate(bool two_materials) {
  auto p = testing_support::lattice<2>(16, 1000.0, 0.0);
  for (std::size_t k = 0; k < p.position.size(); ++k) {
    const bool light = p.position[k][1] > 0.5;
    p.density[k] = light ? 1.0 : 1000.0;
    p.mass[k] = p.density[k] / 256.0;
    p.pseudo_density[k] = p.density[k];
    p.material_id[k] = light && two_materials ? 1 : 0;
  }
  RunConfig config;
  config.materials = {tait("water", 1000.0), tait("air", 1.0)};
  p.size_optional_fields(false, true, false);
  Hydro<Wcsph, 2, WendlandC2> hydro(p, testing_support::periodic_unit_box<2>(), config);
  hydro.compute_density();
  hydro.compute_forces();
  double largest = 0.0;
  for (double rate : p.pseudo_density_rate) largest = std::max(largest, std::abs(rate));
  return largest;
}

TEST(WcsphContact, DensityDiffusionStaysWithinAMaterial) {
  // At rest the continuity term is zero, so the rate is the diffusion alone: none across the contact of two
  // materials, and of order delta h c (rho_j - rho_i) / h^2 ~ 1e5 where one material holds both densities.
  EXPECT_EQ(largest_density_rate(true), 0.0);
  EXPECT_GT(largest_density_rate(false), 1e3);
}

}  // namespace
}  // namespace spsph
