// ParticleSet::reorder permutes every field through the caller's scratch and leaves released fields empty.
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "core/particles.hpp"

namespace spsph {
namespace {

/// n particles whose every field holds a value derived from the particle's original index.
ParticleSet<3> labelled(Index n) {
  ParticleSet<3> p;
  p.resize(n);
  for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k) {
    const auto x = static_cast<double>(k);
    p.position[k] = Vec<3>(x, x + 0.25, x + 0.5);
    p.velocity[k] = Vec<3>(-x, -x - 0.25, -x - 0.5);
    p.mass[k] = 10.0 + x;
    p.particle_id[k] = 1000 + static_cast<std::int64_t>(k);
    p.material_id[k] = static_cast<std::int32_t>(k % 3);
    p.neighbour_count[k] = static_cast<std::int32_t>(2 * k);
  }
  p.size_optional_fields(false, false, false);  // releases wall_velocity, the rates and the alpha fields
  return p;
}

TEST(ParticleSet, ReorderPutsParticleOrderKAtIndexKInEveryField) {
  const Index n = 7;
  ParticleSet<3> p = labelled(n);
  const std::vector<Index> order = {3, 0, 6, 1, 5, 2, 4};
  std::vector<std::byte> scratch(ParticleSet<3>::reorder_scratch_bytes(n));
  p.reorder(order, scratch);
  const ParticleSet<3> original = labelled(n);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto from = static_cast<std::size_t>(order[k]);
    EXPECT_EQ(p.position[k], original.position[from]) << k;
    EXPECT_EQ(p.velocity[k], original.velocity[from]) << k;
    EXPECT_EQ(p.mass[k], original.mass[from]) << k;
    EXPECT_EQ(p.particle_id[k], original.particle_id[from]) << k;
    EXPECT_EQ(p.material_id[k], original.material_id[from]) << k;
    EXPECT_EQ(p.neighbour_count[k], original.neighbour_count[from]) << k;
  }
  EXPECT_TRUE(p.wall_velocity.empty());
  EXPECT_TRUE(p.pseudo_mass_rate.empty());
  EXPECT_TRUE(p.viscosity_alpha.empty());
}

TEST(ParticleSet, ReorderRefusesAScratchSmallerThanTheWidestField) {
  const Index n = 4;
  ParticleSet<3> p = labelled(n);
  std::vector<std::byte> scratch(ParticleSet<3>::reorder_scratch_bytes(n) - 1);
  EXPECT_THROW(p.reorder({1, 0, 2, 3}, scratch), std::logic_error);
  std::vector<std::byte> none;
  p.reorder({0, 1, 2, 3}, none);  // the identity needs no scratch: nothing moves
  EXPECT_EQ(p.particle_id[0], 1000);
}

}  // namespace
}  // namespace spsph
