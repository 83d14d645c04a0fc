// The driver's candidate lists (1D, 2D), kept over steps while they cover every pair: the passes give
// bit for bit what lists built afresh at the same state give, typed over every method and dimension.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "core/hydro.hpp"
#include "support/field_bytes.hpp"
#include "support/lattice.hpp"
#include "support/typed.hpp"

namespace spsph {
namespace {

template <class P>
class HydroTest : public ::testing::Test {};
TYPED_TEST_SUITE(HydroTest, testing_support::MethodsAcrossDims);

/// A jittered periodic box with a 4:1 mass contact, random velocities, and the lattice compressed and
/// stretched by up to 30 % along x (x -> x - 0.3 sin(2 pi x) / (2 pi)), so that h varies by as much and
/// the particles' reaches differ.
template <int D>
ParticleSet<D> contact_box() {
  const int n = D == 1 ? 64 : (D == 2 ? 24 : 8);
  auto p = testing_support::lattice<D>(n, 1.0, 1.5, 0.2, 17u);
  std::mt19937_64 rng(23);
  std::normal_distribution<double> gauss(0.0, 0.3);
  const double two_pi = 2.0 * std::numbers::pi;
  for (std::size_t k = 0; k < p.position.size(); ++k) {
    double& x = p.position[k][0];
    x -= 0.3 * std::sin(two_pi * x) / two_pi;
    x -= std::floor(x);
    if (p.position[k][0] < 0.5) {
      p.mass[k] *= 4.0;
      p.internal_energy[k] /= 4.0;
    }
    for (int a = 0; a < D; ++a) p.velocity[k][a] = gauss(rng);
  }
  return p;
}

/// Moves every particle by up to `fraction` of the largest h in a random direction (wrapped into the box).
template <int D>
void move_particles(ParticleSet<D>& p, double fraction, unsigned seed) {
  double h_max = 0.0;
  for (const double h : p.smoothing_length) h_max = std::max(h_max, h);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (auto& r : p.position) {
    for (int a = 0; a < D; ++a) {
      r[a] += fraction * h_max * uniform(rng) / std::sqrt(static_cast<double>(D));
      r[a] -= std::floor(r[a]);
    }
  }
}

TYPED_TEST(HydroTest, ListsKeptWhileParticlesMoveGiveTheResultsOfListsBuiltAfresh) {
  using Method = typename TypeParam::Type;
  constexpr int D = TypeParam::dim;
  const auto box = testing_support::periodic_unit_box<D>();
  RunConfig config;
  config.diffusion_alpha = 0.1;
  auto p = contact_box<D>();
  if constexpr (requires { Method::density_by_continuity; }) {
    Hydro<Ssph, D, CubicSpline>(p, box, config).compute_density();
    p.pseudo_density = p.density;
  }
  Hydro<Method, D, CubicSpline> kept(p, box, config);
  kept.compute_density();
  kept.compute_forces();
  // 1 % of h per move, well inside the 10 % skin: pairs enter and leave the support, the lists stay. A
  // move of 40 % of h leaves them incomplete, and they are rebuilt (again where h then grows past the new
  // reach). Either way the results must be those of a new driver (lists built at the moved positions), bit
  // for bit: the same pairs, summed in the same order. A missing pair or another order changes the last
  // bits of some field. 3D walks the cells in both passes: it builds no lists.
  EXPECT_EQ(kept.candidate_list_builds() > 0, D < 3);
  unsigned seed = 31;
  for (const auto& [fraction, rebuilds] :
       {std::pair{0.01, false}, std::pair{0.01, false}, std::pair{0.4, true}}) {
    move_particles(p, fraction, seed++);
    ParticleSet<D> fresh_particles = p;
    const std::int64_t builds_before = kept.candidate_list_builds();
    kept.compute_density();
    kept.compute_forces();
    Hydro<Method, D, CubicSpline> fresh(fresh_particles, box, config);
    fresh.compute_density();
    fresh.compute_forces();
    EXPECT_EQ(testing_support::differing_fields(p, fresh_particles), std::vector<std::string>{})
        << "after move " << seed - 31 << " of " << fraction << " h";
    EXPECT_EQ(kept.candidate_list_builds() > builds_before, D < 3 && rebuilds)
        << "after move " << seed - 31 << " of " << fraction << " h";
  }
}

}  // namespace
}  // namespace spsph
