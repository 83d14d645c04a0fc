// The cell list finds exactly the brute-force neighbour sets: random and lattice sets, periodic and open.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "neighbours/cell_list.hpp"

namespace spsph {
namespace {

template <int Dim>
void expect_cell_list_equals_brute_force(const std::vector<Vec<Dim>>& positions, const Box<Dim>& box,
                                         double radius) {
  CellList<Dim> cells;
  cells.build(box, positions, radius);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    std::vector<Index> found;
    cells.for_each_candidate(positions[i], [&](Index j) {
      if (box.separation(positions[i], positions[static_cast<std::size_t>(j)]).norm() < radius)
        found.push_back(j);
    });
    std::sort(found.begin(), found.end());
    const auto expected = brute_force_neighbours(box, positions, static_cast<Index>(i), radius);
    ASSERT_EQ(found, expected) << "particle " << i;
  }
}

/// gather() finds the brute-force set, each j once, with r_ij the minimum-image separation and |r_ij|.
template <int Dim>
void expect_gather_equals_brute_force(const std::vector<Vec<Dim>>& positions, const Box<Dim>& box,
                                      double radius) {
  CellList<Dim> cells;
  cells.build(box, positions, radius);
  CandidateList<Dim> candidates;  // reused, as the density pass reuses it: stale entries must not leak
  for (std::size_t i = 0; i < positions.size(); ++i) {
    cells.gather(positions[i], positions, radius, candidates);
    std::vector<Index> found;
    for (std::size_t k = 0; k < candidates.size; ++k) {
      const Index j = candidates.index[k];
      found.push_back(j);
      const Vec<Dim> expected = box.separation(positions[i], positions[static_cast<std::size_t>(j)]);
      // The same arithmetic as Box::separation ((r_i - r_j) -+ L), so the same bits.
      for (int a = 0; a < Dim; ++a) ASSERT_EQ(candidates.separation[a][k], expected[a]) << i << " " << j;
      // |r_ij|^2 within 4 ulps: the compiler may contract the sum of squares into fused multiply-adds.
      ASSERT_DOUBLE_EQ(candidates.distance2[k], expected.squaredNorm());
      ASSERT_EQ(candidates.distance[k], std::sqrt(candidates.distance2[k]));
    }
    std::sort(found.begin(), found.end());
    ASSERT_EQ(found, brute_force_neighbours(box, positions, static_cast<Index>(i), radius))
        << "particle " << i;
  }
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

template <int Dim>
std::vector<Vec<Dim>> lattice_positions(const Box<Dim>& box, int per_side) {
  int total = 1;
  for (int a = 0; a < Dim; ++a) total *= per_side;
  std::vector<Vec<Dim>> positions(static_cast<std::size_t>(total));
  for (int k = 0; k < total; ++k) {
    int rest = k;
    for (int a = 0; a < Dim; ++a) {
      positions[static_cast<std::size_t>(k)][a] =
          box.lower[a] + (rest % per_side + 0.5) * box.size[a] / per_side;
      rest /= per_side;
    }
  }
  return positions;
}

template <int Dim>
Box<Dim> make_box(bool periodic) {
  Box<Dim> box;
  box.lower.setConstant(-0.5);
  for (int a = 0; a < Dim; ++a) box.size[a] = 1.0 + 0.25 * a;  // unequal sides
  box.periodic.fill(periodic);
  return box;
}

template <class T>
class CellListTest : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 1>, std::integral_constant<int, 2>,
                              std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(CellListTest, Dims);

TYPED_TEST(CellListTest, RandomSetsPeriodicAndOpen) {
  constexpr int D = TypeParam::value;
  const int n = D == 1 ? 300 : (D == 2 ? 600 : 800);
  for (bool periodic : {true, false}) {
    const auto box = make_box<D>(periodic);
    const auto positions = random_positions(box, n, 7u + D);
    // 0.45: fewer than five cells along a periodic axis, where gather() chooses the image per pair.
    for (double radius : {0.07, 0.21, 0.45}) {
      expect_cell_list_equals_brute_force(positions, box, radius);
      expect_gather_equals_brute_force(positions, box, radius);
    }
  }
}

TYPED_TEST(CellListTest, LatticeSetsPeriodicAndOpen) {
  constexpr int D = TypeParam::value;
  const int per_side = D == 1 ? 64 : (D == 2 ? 24 : 9);
  for (bool periodic : {true, false}) {
    const auto box = make_box<D>(periodic);
    const auto positions = lattice_positions(box, per_side);
    // A radius equal to a multiple of the spacing puts neighbours exactly on the boundary: the strict
    // inequality must agree between both searches.
    for (double radius : {2.0 / per_side, 3.3 / per_side})
      expect_cell_list_equals_brute_force(positions, box, radius);
  }
}

TEST(CellList, FewerThanThreeCellsAlongAPeriodicAxisVisitEachCellOnce) {
  Box<2> box;
  box.lower.setZero();
  box.size = Vec<2>(1.0, 1.0);
  box.periodic = {true, true};
  const auto positions = random_positions(box, 200, 3u);
  CellList<2> cells;
  cells.build(box, positions, 0.9);  // reach 0.9: two cells per axis, each visited once
  std::vector<int> visits(positions.size(), 0);
  cells.for_each_candidate(positions[0], [&](Index j) { ++visits[static_cast<std::size_t>(j)]; });
  for (int v : visits) EXPECT_EQ(v, 1);
}

}  // namespace
}  // namespace spsph
