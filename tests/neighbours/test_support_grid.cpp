// The support grid finds exactly the brute-force sets of both queries (within r_i; within max(r_i, r_j)),
// each j once with the minimum-image separation, for radii spread over several levels, periodic and open.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "neighbours/support_grid.hpp"

namespace spsph {
namespace {

template <int Dim>
Box<Dim> make_box(bool periodic) {
  Box<Dim> box;
  box.lower.setConstant(-0.5);
  for (int a = 0; a < Dim; ++a) box.size[a] = 1.0 + 0.25 * a;  // unequal sides
  box.periodic.fill(periodic);
  return box;
}

template <int Dim>
std::vector<Vec<Dim>> random_positions(const Box<Dim>& box, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec<Dim>> positions(static_cast<std::size_t>(n));
  for (auto& r : positions) {
    for (int a = 0; a < Dim; ++a) r[a] = box.lower[a] + u(rng) * box.size[a];
  }
  return positions;
}

/// Radii from `smallest` to `spread` times it, log-uniform, so that they fall into several levels; a few
/// particles get the largest.
std::vector<double> random_radii(std::size_t n, double smallest, double spread, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> radii(n);
  for (auto& r : radii) r = smallest * std::pow(spread, u(rng) * u(rng));
  radii[0] = smallest * spread;
  return radii;
}

template <int Dim>
void expect_queries_equal_brute_force(const Box<Dim>& box, const std::vector<Vec<Dim>>& positions,
                                      const std::vector<double>& radii) {
  SupportGrid<Dim> grid;
  grid.build(box, positions, [&](std::size_t k) { return radii[k]; });
  CandidateList<Dim> gathered;  // reused: stale entries must not leak
  for (std::size_t i = 0; i < positions.size(); ++i) {
    // within r_i
    grid.gather(positions[i], positions, radii[i], gathered);
    std::vector<std::int32_t> found(gathered.index.begin(), gathered.index.begin() + gathered.size);
    for (std::size_t m = 0; m < gathered.size; ++m) {
      const Vec<Dim> expected =
          box.separation(positions[i], positions[static_cast<std::size_t>(gathered.index[m])]);
      for (int a = 0; a < Dim; ++a) ASSERT_EQ(gathered.separation[a][m], expected[a]) << i;
      ASSERT_DOUBLE_EQ(gathered.distance2[m], expected.squaredNorm());
    }
    std::sort(found.begin(), found.end());
    ASSERT_TRUE(std::adjacent_find(found.begin(), found.end()) == found.end()) << "a j twice, particle " << i;
    std::vector<std::int32_t> expected;
    std::vector<std::int32_t> expected_either;
    for (std::size_t j = 0; j < positions.size(); ++j) {
      const double r = box.separation(positions[i], positions[j]).norm();
      if (r < radii[i]) expected.push_back(static_cast<std::int32_t>(j));
      if (r < std::max(radii[i], radii[j])) expected_either.push_back(static_cast<std::int32_t>(j));
    }
    ASSERT_EQ(found, expected) << "within r_i, particle " << i;
    // within max(r_i, r_j): the grid may offer more; the exact test keeps those that belong
    std::vector<std::int32_t> either;
    grid.for_each_within_either(positions[i], positions, radii[i],
                                [&](std::int32_t j, const Vec<Dim>& r_ij, double r2) {
                                  ASSERT_EQ(r2, r_ij.squaredNorm());
                                  const double r = std::sqrt(r2);
                                  if (r < std::max(radii[i], radii[static_cast<std::size_t>(j)]))
                                    either.push_back(j);
                                });
    std::sort(either.begin(), either.end());
    ASSERT_TRUE(std::adjacent_find(either.begin(), either.end()) == either.end())
        << "a j twice, particle " << i;
    ASSERT_EQ(either, expected_either) << "within max(r_i, r_j), particle " << i;
  }
}

template <class T>
class SupportGridTest : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 1>, std::integral_constant<int, 2>,
                              std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(SupportGridTest, Dims);

TYPED_TEST(SupportGridTest, BothQueriesFindTheBruteForceSetsOverSeveralLevels) {
  constexpr int D = TypeParam::value;
  const int n = D == 1 ? 300 : (D == 2 ? 600 : 800);
  for (bool periodic : {true, false}) {
    const auto box = make_box<D>(periodic);
    const auto positions = random_positions(box, n, 7u + D);
    // Radii over a factor 12 (four levels), small and (0.04 .. 0.48) large enough that a periodic axis is
    // walked whole.
    for (double smallest : {0.004 * (4 - D) * (4 - D), 0.04}) {
      expect_queries_equal_brute_force(box, positions, random_radii(positions.size(), smallest, 12.0, 3u));
    }
  }
}

TYPED_TEST(SupportGridTest, EqualRadiiAndALatticeWithNeighboursOnTheBoundary) {
  constexpr int D = TypeParam::value;
  const int per_side = D == 1 ? 64 : (D == 2 ? 24 : 9);
  for (bool periodic : {true, false}) {
    const auto box = make_box<D>(periodic);
    std::vector<Vec<D>> positions;
    int total = 1;
    for (int a = 0; a < D; ++a) total *= per_side;
    for (int k = 0; k < total; ++k) {
      Vec<D> r;
      int rest = k;
      for (int a = 0; a < D; ++a) {
        r[a] = box.lower[a] + (rest % per_side + 0.5) * box.size[a] / per_side;
        rest /= per_side;
      }
      positions.push_back(r);
    }
    // A radius equal to a multiple of the spacing puts neighbours exactly on the boundary.
    expect_queries_equal_brute_force(box, positions, std::vector<double>(positions.size(), 2.0 / per_side));
  }
}

TEST(SupportGrid, ARaisedRadiusIsFoundByTheQueryOfEither) {
  Box<2> box;
  box.size = Vec<2>(1.0, 1.0);
  box.periodic = {true, true};
  auto positions = random_positions(box, 400, 5u);
  std::vector<double> radii(positions.size(), 0.02);
  SupportGrid<2> grid;
  grid.build(box, positions, [&](std::size_t k) { return radii[k]; });
  radii[17] = 0.3;  // its h grew after the build
  grid.raise_radius(17, radii[17]);
  std::size_t found = 0;
  std::size_t expected = 0;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (box.separation(positions[i], positions[17]).norm() < 0.3) ++expected;
    grid.for_each_within_either(positions[i], positions, radii[i],
                                [&](std::int32_t j, const Vec<2>&, double r2) {
                                  if (j == 17 && r2 < 0.09) ++found;
                                });
  }
  EXPECT_GT(expected, 10u);
  EXPECT_EQ(found, expected);
}

}  // namespace
}  // namespace spsph
