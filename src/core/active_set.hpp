// The particles a pass updates: all of them (a global time step), or those whose individual time step ends
// now (integrators/individual_steps.hpp), in ascending index order.
#pragma once

#include <cstdint>
#include <span>

#include "core/particles.hpp"

namespace spsph {

struct ActiveSet {
  bool all = true;
  std::span<const std::int32_t> indices{};  // ascending; used when !all

  static ActiveSet everyone() { return {}; }
  static ActiveSet only(std::span<const std::int32_t> indices) { return {false, indices}; }
  /// `indices` (ascending, distinct) of n particles: everyone where they are all n, so that a pass over every
  /// particle takes the path of a pass over every particle.
  static ActiveSet of(std::span<const std::int32_t> indices, Index n) {
    return static_cast<Index>(indices.size()) == n ? everyone() : only(indices);
  }

  /// How many particles of n are active.
  [[nodiscard]] Index count(Index n) const { return all ? n : static_cast<Index>(indices.size()); }
  /// The index of the active particle at `position` (0 <= position < count).
  [[nodiscard]] Index operator[](Index position) const {
    return all ? position : Index{indices[static_cast<std::size_t>(position)]};
  }
};

}  // namespace spsph
