// The driver's candidate lists (1D, 2D), kept over steps while they cover every pair: the passes give
// bit for bit what lists built afresh at the same state give; the force pass against a brute-force sum over
// all pairs, bit for bit for any number of threads; and the symmetric pair terms against each side's.
// Typed over every method and dimension.
#include <gtest/gtest.h>
#include <omp.h>

#include <numbers>
#include <optional>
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
/// the particles' reaches differ; n per axis.
template <int D>
ParticleSet<D> contact_box(int n) {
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

/// The default configuration with SPSPH's diffusion on, so that its terms are summed too.
RunConfig diffusion_config() {
  RunConfig config;
  config.diffusion_alpha = 0.1;
  return config;
}

/// Particles per axis of the contact box: small, or (1D, 2D) more than two of the force pass's chunks, so
/// that pairs within a chunk (symmetric) and across chunks (from each side) are both summed.
enum class BoxSize { small, several_chunks };
template <int D>
int per_axis(BoxSize size) {
  if (size == BoxSize::small) return D == 1 ? 64 : (D == 2 ? 24 : 8);
  return D == 1 ? 5000 : (D == 2 ? 72 : 8);
}

/// contact_box as `Method` starts from it: a continuity-density method's y is the summed density.
template <class Method, int D>
ParticleSet<D> start_of(const Box<D>& box, const RunConfig& config, BoxSize size) {
  auto p = contact_box<D>(per_axis<D>(size));
  if constexpr (Method::traits.density_by_continuity) {
    Hydro<Ssph, D, CubicSpline>(p, box, config).compute_density();
    p.pseudo_density = p.density;
  }
  return p;
}

TYPED_TEST(HydroTest, ListsKeptWhileParticlesMoveGiveTheResultsOfListsBuiltAfresh) {
  using Method = typename TypeParam::Type;
  constexpr int D = TypeParam::dim;
  const auto box = testing_support::periodic_unit_box<D>();
  const RunConfig config = diffusion_config();
  auto p = start_of<Method>(box, config, BoxSize::small);
  Hydro<Method, D, CubicSpline> kept(p, box, config);
  kept.compute_density();
  kept.compute_forces();
  // 1 % of h per move, well inside the 10 % skin: pairs enter and leave the support, the lists stay. A
  // move of 40 % of h leaves them incomplete, and they are rebuilt (again where h then grows past the new
  // reach). Either way the results must be those of a new driver (lists built at the moved positions), bit
  // for bit: the same pairs, summed in the same order. A missing pair or another order changes the last
  // bits of some field. Every dimension keeps lists.
  EXPECT_GT(kept.candidate_list_builds(), 0);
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
    EXPECT_EQ(kept.candidate_list_builds() > builds_before, rebuilds)
        << "after move " << seed - 31 << " of " << fraction << " h";
  }
}

/// The force pass's per-particle factors, as the driver computes them.
template <int D>
std::vector<ParticleFactors> force_factors(const ParticleSet<D>& p,
                                           const std::vector<double>& volume_weight) {
  std::vector<ParticleFactors> factors(p.position.size());
  for (std::size_t k = 0; k < factors.size(); ++k) {
    const double y = p.pseudo_density[k];
    factors[k] = {p.pressure[k] / (y * y), 1.0 / volume_weight[k], 1.0 / p.mass[k],
                  1.0 / CubicSpline::support<D>(p.smoothing_length[k])};
  }
  return factors;
}

/// The geometry of pair (i, j) seen from i, with both kernel gradients evaluated one at a time by the scalar
/// kernel (CubicSpline::evaluate); none if the pair does not interact (r >= H_i and r >= H_j, or r = 0).
template <int D>
std::optional<PairGeom<D>> pair_geometry(const ParticleSet<D>& p, const Box<D>& box,
                                         const std::vector<ParticleFactors>& factors, std::size_t i,
                                         std::size_t j) {
  const Vec<D> r_ij = box.separation(p.position[i], p.position[j]);
  const double r = std::sqrt(r_ij.squaredNorm());
  const KernelScale scale_i = CubicSpline::scale_from_inverse_support<D>(factors[i].inverse_support);
  const KernelScale scale_j = CubicSpline::scale_from_inverse_support<D>(factors[j].inverse_support);
  if (r == 0.0 || (r * scale_i.inverse_support >= 1.0 && r * scale_j.inverse_support >= 1.0)) return {};
  PairGeom<D> g;
  g.i = static_cast<Index>(i);
  g.j = static_cast<Index>(j);
  g.r_ij = r_ij;
  g.r = r;
  g.inverse_r = 1.0 / r;
  g.gradient_i = CubicSpline::evaluate<D>(r, scale_i).dw_dr * g.inverse_r;
  g.gradient_j = CubicSpline::evaluate<D>(r, scale_j).dw_dr * g.inverse_r;
  g.v_dot_r = (p.velocity[i] - p.velocity[j]).dot(r_ij);
  return g;
}

/// The force pass by brute force into p's force fields: for each i every j in ascending order, each pair
/// that interacts (r < H_i or r < H_j, r > 0) with both kernel gradients evaluated one at a time by the
/// scalar kernel (CubicSpline::evaluate), then the walls' and gravity's finish as in the driver.
template <class Method, int D>
void brute_force_forces(ParticleSet<D>& p, const Box<D>& box, const std::vector<double>& volume_weight,
                        const MethodParameters& parameters) {
  const std::size_t n = p.position.size();
  const std::vector<ParticleFactors> factors = force_factors(p, volume_weight);
  const ForceView<D> view{p, volume_weight, factors, parameters};
  std::vector<ForceAcc<D>> sums(n);
  for (std::size_t i = 0; i < n; ++i) {
    ForceAcc<D>& acc = sums[i];
    acc.signal_velocity = 2.0 * p.sound_speed[i];
    for (std::size_t j = 0; j < n; ++j) {
      if (const auto g = pair_geometry(p, box, factors, i, j)) Method::force_pair(view, *g, acc);
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    p.acceleration[k] = sums[k].acceleration;
    p.internal_energy_rate[k] = sums[k].du_dt;
    if (!p.pseudo_mass_rate.empty()) p.pseudo_mass_rate[k] = sums[k].pseudo_mass_rate;
    if (!p.pseudo_density_rate.empty()) p.pseudo_density_rate[k] = sums[k].pseudo_density_rate;
    p.signal_velocity[k] = sums[k].signal_velocity;
    p.diffusion_coefficient[k] = sums[k].diffusion_coefficient;
  }
  walls::finish_forces(p, parameters);
}

TYPED_TEST(HydroTest, ForcePassEqualsABruteForceSumOverAllPairs) {
  using Method = typename TypeParam::Type;
  constexpr int D = TypeParam::dim;
  const auto box = testing_support::periodic_unit_box<D>();
  const RunConfig config = diffusion_config();
  auto p = start_of<Method>(box, config, BoxSize::several_chunks);
  using Driver = Hydro<Method, D, CubicSpline>;
  if constexpr (D < 3) {
    ASSERT_GT(p.size(), 2 * Driver::force_chunk);
  }
  Driver hydro(p, box, config);
  hydro.compute_density();
  move_particles(p, 0.02, 41u);  // lists kept from before the move: a pair's place in its list varies
  hydro.compute_density();
  ParticleSet<D> brute = p;
  hydro.compute_forces();
  brute_force_forces<Method, D>(brute, box, hydro.volume_weight(), hydro.parameters());
  // The driver sums each particle's terms in another order (1D, 2D: those of the symmetric pairs with lower
  // particles of its chunk first; 3D: in the order the cells are walked), so the sums agree to round-off.
  // The bound is 1e-12 of the field's largest magnitude; a missing pair changes a sum by about 1/30 of a
  // typical term, and a side of a symmetric pair left out by about as much.
  const auto expect_close = [](const auto& driver, const auto& reference, const char* name) {
    double scale = 0.0;
    for (std::size_t k = 0; k < reference.size(); ++k) {
      scale = std::max(scale, std::abs(static_cast<double>(reference[k])));
    }
    for (std::size_t k = 0; k < reference.size(); ++k) {
      ASSERT_NEAR(driver[k], reference[k], 1e-12 * scale) << name << " of particle " << k;
    }
  };
  for (int a = 0; a < D; ++a) {
    std::vector<double> driver(p.size());
    std::vector<double> reference(p.size());
    for (std::size_t k = 0; k < driver.size(); ++k) {
      driver[k] = p.acceleration[k][a];
      reference[k] = brute.acceleration[k][a];
    }
    expect_close(driver, reference, "acceleration");
  }
  expect_close(p.internal_energy_rate, brute.internal_energy_rate, "internal_energy_rate");
  expect_close(p.pseudo_mass_rate, brute.pseudo_mass_rate, "pseudo_mass_rate");
  expect_close(p.pseudo_density_rate, brute.pseudo_density_rate, "pseudo_density_rate");
  // Maxima do not depend on the order: exact.
  EXPECT_EQ(p.signal_velocity, brute.signal_velocity);
  EXPECT_EQ(p.diffusion_coefficient, brute.diffusion_coefficient);
}

TYPED_TEST(HydroTest, PassesGiveTheSameBitsForAnyNumberOfThreads) {
  using Method = typename TypeParam::Type;
  constexpr int D = TypeParam::dim;
  const auto box = testing_support::periodic_unit_box<D>();
  const RunConfig config = diffusion_config();
  const ParticleSet<D> start = start_of<Method>(box, config, BoxSize::several_chunks);
  const int threads_before = omp_get_max_threads();
  // The chunks of the force pass are fixed, not one per thread, so any thread count sums alike.
  std::vector<ParticleSet<D>> results;
  for (const int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    ParticleSet<D> p = start;
    Hydro<Method, D, CubicSpline> hydro(p, box, config);
    hydro.compute_density();
    hydro.compute_forces();
    results.push_back(std::move(p));
  }
  omp_set_num_threads(threads_before);
  EXPECT_EQ(testing_support::differing_fields(results[0], results[1]), std::vector<std::string>{});
  EXPECT_EQ(testing_support::differing_fields(results[0], results[2]), std::vector<std::string>{});
}

/// Every field of an accumulator, for bitwise comparison.
template <int D>
std::vector<double> fields_of(const ForceAcc<D>& acc) {
  std::vector<double> values(acc.acceleration.data(), acc.acceleration.data() + D);
  values.insert(values.end(), {acc.du_dt, acc.pseudo_mass_rate, acc.pseudo_density_rate, acc.signal_velocity,
                               acc.diffusion_coefficient});
  return values;
}

TYPED_TEST(HydroTest, SymmetricPairTermsAreEachSidesTermsBitForBit) {
  using Method = typename TypeParam::Type;
  constexpr int D = TypeParam::dim;
  const auto box = testing_support::periodic_unit_box<D>();
  const RunConfig config = diffusion_config();
  auto p = start_of<Method>(box, config, BoxSize::several_chunks);
  Hydro<Method, D, CubicSpline> hydro(p, box, config);
  hydro.compute_density();
  const std::vector<ParticleFactors> factors = force_factors(p, hydro.volume_weight());
  const ForceView<D> view{p, hydro.volume_weight(), factors, hydro.parameters()};
  // Pairs of the first particles with every other. force_pair_symmetric must give each side bit for bit what
  // force_pair gives for that side's geometry, the mirrored pair for j (the driver then differs from a
  // gathering pass only in the order of its sums). Accumulators start non-zero, as in the driver.
  // The mirrored geometry must be j's own: separation, distance and v_ij . r_ij exactly; the gradients to
  // 1e-15 relative, because this test's scalar kernel evaluations themselves were seen to round one bit apart
  // from one build of it to the next (a gradient of the wrong particle's h would differ by the h ratio).
  std::size_t checked = 0;
  for (std::size_t i = 0; i < 50; ++i) {
    for (std::size_t j = i + 1; j < p.position.size(); ++j) {
      const auto g = pair_geometry(p, box, factors, i, j);
      if (!g) continue;
      const auto g_from_j = pair_geometry(p, box, factors, j, i);
      ASSERT_TRUE(g_from_j.has_value());
      const PairGeom<D> m = mirrored(*g);
      ASSERT_EQ(std::tie(m.i, m.j, m.r, m.inverse_r, m.v_dot_r),
                std::tie(g_from_j->i, g_from_j->j, g_from_j->r, g_from_j->inverse_r, g_from_j->v_dot_r));
      ASSERT_TRUE(m.r_ij == g_from_j->r_ij) << "pair " << i << ", " << j;
      ASSERT_NEAR(m.gradient_i, g_from_j->gradient_i, 1e-15 * std::abs(g_from_j->gradient_i));
      ASSERT_NEAR(m.gradient_j, g_from_j->gradient_j, 1e-15 * std::abs(g_from_j->gradient_j));
      ForceAcc<D> both_i;
      both_i.acceleration.setConstant(0.25);
      both_i.du_dt = -0.5;
      both_i.signal_velocity = 0.1;
      ForceAcc<D> both_j = both_i;
      ForceAcc<D> each_i = both_i;
      ForceAcc<D> each_j = both_i;
      Method::force_pair_symmetric(view, *g, both_i, both_j);
      Method::force_pair(view, *g, each_i);
      Method::force_pair(view, m, each_j);
      ASSERT_EQ(fields_of(both_i), fields_of(each_i)) << "i's side of pair " << i << ", " << j;
      ASSERT_EQ(fields_of(both_j), fields_of(each_j)) << "j's side of pair " << i << ", " << j;
      ++checked;
    }
  }
  EXPECT_GE(checked, 50u);  // at least one neighbour per particle (1D: two)
}

}  // namespace
}  // namespace spsph
