// Fixed wall particles with the Adami, Hu & Adams (2012) pressure: a small water column settles without
// any fluid particle crossing a wall, and its pressure approaches rho0 g (H - y).
#include <gtest/gtest.h>

#include <cmath>

#include "core/hydro.hpp"
#include "integrators/leapfrog.hpp"
#include "methods/wcsph/wcsph.hpp"
#include "support/column.hpp"

namespace spsph {
namespace {

struct Settled {
  double worst_crossing = 0.0;  // deepest excursion of a fluid particle beyond a wall face [m], 0 if none
  double mean_pressure_error = 0.0;  // mean |P - rho0 g (H - y)| / (rho0 g H) below the top 3 layers
  double max_speed = 0.0;
  double surface_drift = 0.0;  // mean y of the top row minus its start [m]
};

Settled settle(const std::string& slip, double end_time) {
  const testing_support::Column column;
  auto p = column.particles();
  const auto box = column.box();
  RunConfig config = column.config(slip);
  config.cfl = 0.2;
  Hydro<Wcsph, 2, WendlandC2> hydro(p, box, config);
  Leapfrog<Wcsph, 2, WendlandC2> leapfrog(hydro);
  hydro.compute_density();
  hydro.compute_forces();
  const double top_row = column.height() - 0.5 * column.dx;
  auto top_mean = [&](const std::vector<std::int64_t>& ids) {
    double sum = 0.0;
    for (std::size_t k = 0; k < p.position.size(); ++k) {
      for (auto id : ids) sum += p.particle_id[k] == id ? p.position[k][1] : 0.0;
    }
    return sum / static_cast<double>(ids.size());
  };
  std::vector<std::int64_t> top_ids;
  for (std::size_t k = 0; k < p.position.size(); ++k) {
    if (!p.is_wall(k) && std::abs(p.position[k][1] - top_row) < 1e-9) top_ids.push_back(p.particle_id[k]);
  }
  const double top_start = top_mean(top_ids);
  Settled s;
  double t = 0.0;
  while (t < end_time) {
    const double dt = std::min(time_step<WendlandC2>(p, config), end_time - t);
    hydro.sort_particles();
    leapfrog.step(p, box, dt);
    t += dt;
    for (std::size_t k = 0; k < p.position.size(); ++k) {
      if (p.is_wall(k)) continue;
      const Vec<2>& r = p.position[k];
      s.worst_crossing = std::max({s.worst_crossing, -r[1], -r[0], r[0] - column.width()});
    }
  }
  double error = 0.0;
  int counted = 0;
  for (std::size_t k = 0; k < p.position.size(); ++k) {
    if (p.is_wall(k)) continue;
    s.max_speed = std::max(s.max_speed, p.velocity[k].norm());
    if (p.position[k][1] > column.height() - 3.0 * column.dx) continue;
    const double expected = column.rho0 * column.g * (column.height() - p.position[k][1]);
    error += std::abs(p.pressure[k] - expected);
    ++counted;
  }
  s.mean_pressure_error = error / counted / (column.rho0 * column.g * column.height());
  s.surface_drift = top_mean(top_ids) - top_start;
  return s;
}

class WallTest : public ::testing::TestWithParam<std::string> {};

TEST_P(WallTest, SettlingColumnStaysInsideAndBecomesHydrostatic) {
  const Settled s = settle(GetParam(), 0.4);
  std::printf(
      "[ measured ] %s: crossing %.3g m, mean |P - P_hydro| / (rho0 g H) %.4f, max |v| %.4f m/s, "
      "surface drift %.3g m\n",
      GetParam().c_str(), s.worst_crossing, s.mean_pressure_error, s.max_speed, s.surface_drift);
  // No fluid particle reaches a wall face (they start dx/2 = 5 mm inside it).
  EXPECT_EQ(s.worst_crossing, 0.0);
  // After 0.4 s (40 acoustic crossings H/c0, ~3 gravity times sqrt(H/g)) the pressure below the top three
  // layers matches rho0 g (H - y) to 3 % of the bottom pressure on average: WCSPH's acoustic noise decays
  // with viscosity alpha = 0.1 but remains at ~1 % of rho0 g H; a missing gravity term in the wall pressure
  // (Adami eq. 27) leaves them 5-7 % off (measured by removing it).
  EXPECT_LT(s.mean_pressure_error, 0.03);
  // The weakly-compressible column shortens by ~rho0 g H / (2 B) H ~ 0.25 % of H = 0.5 mm when it settles;
  // 2 mm (a fifth of dx) bounds that and any drift the particles add.
  EXPECT_LT(std::abs(s.surface_drift), 2e-3);
  // Settled: the residual speed is below 5 % of the gravity-wave speed sqrt(g H) = 1.4 m/s.
  const testing_support::Column column;
  EXPECT_LT(s.max_speed, 0.05 * std::sqrt(column.g * column.height()));
}

INSTANTIATE_TEST_SUITE_P(Slip, WallTest, ::testing::Values("no_slip", "free_slip"));

}  // namespace
}  // namespace spsph
