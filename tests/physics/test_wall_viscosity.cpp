// Walls in the viscous term of every method (src/physics/viscosity.hpp): against a wall particle the
// artificial viscosity sees the wall's no-slip velocity 2 v_w - <v_f> (Adami, Hu & Adams 2012, eq. 23), and
// nothing for a free-slip wall. Walls of a gas take u from their extrapolated pressure
// (src/physics/walls.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/hydro.hpp"
#include "methods/disph/disph.hpp"
#include "methods/spsph/spsph.hpp"
#include "methods/ssph/ssph.hpp"
#include "support/materials.hpp"

namespace spsph {
namespace {

/// A gas layer (rows 0..5) sliding at v_x = 1 over three wall rows at rest, periodic in x; P = 1 everywhere.
struct Slide {
  int n = 16;
  double dx = 1.0 / 16.0;
  ParticleSet<2> p;
  Box<2> box;
  Slide() {
    std::vector<std::pair<Vec<2>, bool>> points;
    for (int i = 0; i < n; ++i) {
      for (int j = -3; j < 6; ++j) points.push_back({Vec<2>((i + 0.5) * dx, (j + 0.5) * dx), j < 0});
    }
    p.resize(static_cast<Index>(points.size()));
    for (std::size_t k = 0; k < points.size(); ++k) {
      p.position[k] = points[k].first;
      p.velocity[k] = points[k].second ? Vec<2>::Zero() : Vec<2>(1.0, 0.0);
      p.mass[k] = dx * dx;
      p.density[k] = 1.0;
      // P = (gamma - 1) rho u = 1 in the gas; the walls start at twice that, which the extrapolation corrects
      p.internal_energy[k] = (points[k].second ? 2.0 : 1.0) / 0.4;
      p.smoothing_length[k] = 1.2348 * dx;
      p.pseudo_mass[k] = dx * dx;
      p.particle_id[k] = static_cast<std::int64_t>(k);
      p.particle_kind[k] = points[k].second ? wall_particle : fluid_particle;
    }
    box.lower = Vec<2>(0.0, -4.0 * dx);
    box.size = Vec<2>(1.0, 1.0);
    box.periodic = {true, false};
  }
};

template <class Method>
double bottom_row_drag(const std::string& slip, Slide& s) {
  RunConfig config;
  config.materials = {testing_support::ideal_gas_material("gas", 1.4)};
  config.wall_slip = slip;
  config.viscosity_switch = "none";
  s.p.size_optional_fields(Method::integrated_fields(method_parameters(config)).pseudo_mass, false, false);
  Hydro<Method, 2, CubicSpline> hydro(s.p, s.box, config);
  hydro.compute_density();
  hydro.compute_forces();
  double drag = 0.0;
  int count = 0;
  for (std::size_t k = 0; k < s.p.position.size(); ++k) {
    if (!s.p.is_wall(k) && s.p.position[k][1] < s.dx) {
      drag += s.p.acceleration[k][0];
      ++count;
    }
  }
  return drag / count;
}

template <class Method>
void check_slip() {
  Slide no_slip;
  Slide free_slip;
  const double with_no_slip = bottom_row_drag<Method>("no_slip", no_slip);
  const double with_free_slip = bottom_row_drag<Method>("free_slip", free_slip);
  // Free slip: the walls add no viscous term, and by the symmetry of the lattice along x the pressure adds no
  // x force, so the row slides freely (to round-off). Before walls entered the viscous term of the gas
  // methods, both slips gave the same drag, from the walls seen at rest.
  EXPECT_NEAR(with_free_slip, 0.0, 1e-12) << Method::name;
  // No slip: the wall's mirrored velocity -1 opposes the slide with alpha = 1 (a drag of order alpha c / h).
  EXPECT_LT(with_no_slip, -1.0) << Method::name;
  // The gas walls took their energy from the extrapolated pressure, P(rho_w, u_w) = P_w, near the gas's 1 (no
  // gravity): within 0.5 % for SSPH and SPSPH (the M4 kernel sum is 1.0019 of the lattice density), within
  // 0.5 for DISPH, whose first pass still weighs the walls' starting energy (pressure 2) into the gas's P.
  const EosTable eos({testing_support::ideal_gas_material("gas", 1.4)});
  for (std::size_t k = 0; k < no_slip.p.position.size(); ++k) {
    if (!no_slip.p.is_wall(k) || no_slip.p.position[k][1] < -2.0 * no_slip.dx) continue;  // the rows in reach
    EXPECT_NEAR(eos.pressure(0, no_slip.p.density[k], no_slip.p.internal_energy[k]), no_slip.p.pressure[k],
                1e-12);
    EXPECT_NEAR(no_slip.p.pressure[k], 1.0, std::string(Method::name) == "disph" ? 0.5 : 5e-3)
        << Method::name;
  }
}

TEST(WallViscosity, SsphSeesTheNoSlipVelocity) { check_slip<Ssph>(); }
TEST(WallViscosity, DisphSeesTheNoSlipVelocity) { check_slip<Disph>(); }
TEST(WallViscosity, SpsphSeesTheNoSlipVelocity) { check_slip<Spsph>(); }

}  // namespace
}  // namespace spsph
