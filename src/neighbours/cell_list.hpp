// Cell-linked list over the box, periodic or open per axis, with particles bucketed by cell.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/box.hpp"
#include "core/errors.hpp"

namespace spsph {

template <int Dim>
class CellList {
 public:
  /// Buckets `positions` into cells no smaller than `min_cell_size`. Candidates of a particle are
  /// the particles of its own and the adjacent cells: every neighbour within min_cell_size.
  void build(const Box<Dim>& box, const std::vector<Vec<Dim>>& positions, double min_cell_size) {
    box_ = box;
    cell_size_ = min_cell_size;
    std::size_t total = 1;
    for (int a = 0; a < Dim; ++a) {
      const double cells = std::floor(box.size[a] / min_cell_size);
      cells_per_axis_[a] = static_cast<Index>(std::clamp(cells, 1.0, 1024.0));
      inverse_width_[a] = static_cast<double>(cells_per_axis_[a]) / box.size[a];
      total *= static_cast<std::size_t>(cells_per_axis_[a]);
    }
    build_offsets();

    const std::size_t n = positions.size();
    std::vector<Index> cell_of(n);
    cell_start_.assign(total + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      cell_of[i] = linear_cell(cell_coordinates(positions[i]));
      ++cell_start_[static_cast<std::size_t>(cell_of[i]) + 1];
    }
    for (std::size_t c = 0; c < total; ++c) cell_start_[c + 1] += cell_start_[c];
    particle_index_.resize(n);
    std::vector<Index> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      particle_index_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[i])]++)] =
          static_cast<Index>(i);
    }
  }

  /// Particle indices sorted by cell (stable within a cell).
  [[nodiscard]] const std::vector<Index>& sorted_order() const { return particle_index_; }

  /// Declares that the particle arrays were reordered by sorted_order(): index k is now particle k.
  void adopt_sorted_order() {
    for (std::size_t k = 0; k < particle_index_.size(); ++k) particle_index_[k] = static_cast<Index>(k);
  }

  [[nodiscard]] double cell_size() const { return cell_size_; }

  /// Calls f(j) for every candidate neighbour j of a particle at r (including the particle itself).
  template <class F>
  void for_each_candidate(const Vec<Dim>& r, F&& f) const {
    const std::array<Index, Dim> home = cell_coordinates(r);
    std::array<Index, Dim> c{};
    visit_axis<0>(home, c, f);
  }

 private:
  template <int Axis, class F>
  void visit_axis(const std::array<Index, Dim>& home, std::array<Index, Dim>& c, F& f) const {
    const auto& offsets = axis_offsets_[Axis];
    for (std::size_t k = 0; k < offsets.size(); ++k) {
      Index x = home[Axis] + offsets[k];
      const Index n = cells_per_axis_[Axis];
      if (box_.periodic[Axis]) {
        x = (x % n + n) % n;
      } else if (x < 0 || x >= n) {
        continue;
      }
      c[Axis] = x;
      if constexpr (Axis + 1 < Dim) {
        visit_axis<Axis + 1>(home, c, f);
      } else {
        const auto cell = static_cast<std::size_t>(linear_cell(c));
        for (Index k2 = cell_start_[cell]; k2 < cell_start_[cell + 1]; ++k2)
          f(particle_index_[static_cast<std::size_t>(k2)]);
      }
    }
  }

  /// Offsets -1, 0, +1 per axis; along a periodic axis with fewer than 3 cells the duplicates are removed.
  void build_offsets() {
    for (int a = 0; a < Dim; ++a) {
      auto& offsets = axis_offsets_[a];
      offsets.clear();
      const Index n = cells_per_axis_[a];
      if (box_.periodic[a] && n < 3) {
        for (Index o = 0; o < n; ++o) offsets.push_back(o);  // every cell once
      } else {
        offsets = {-1, 0, 1};
      }
    }
  }

  [[nodiscard]] std::array<Index, Dim> cell_coordinates(const Vec<Dim>& r) const {
    std::array<Index, Dim> c{};
    for (int a = 0; a < Dim; ++a) {
      const auto x = static_cast<Index>(std::floor((r[a] - box_.lower[a]) * inverse_width_[a]));
      c[a] = std::clamp<Index>(x, 0, cells_per_axis_[a] - 1);
    }
    return c;
  }

  [[nodiscard]] Index linear_cell(const std::array<Index, Dim>& c) const {
    Index id = 0;
    for (int a = Dim - 1; a >= 0; --a) id = id * cells_per_axis_[a] + c[a];
    return id;
  }

  Box<Dim> box_;
  double cell_size_ = 0.0;
  std::array<Index, Dim> cells_per_axis_{};
  std::array<double, Dim> inverse_width_{};
  std::array<std::vector<Index>, Dim> axis_offsets_;
  std::vector<Index> cell_start_;
  std::vector<Index> particle_index_;
};

/// Reference for tests: every j with |r_ij| < radius (minimum image), by brute force.
template <int Dim>
std::vector<Index> brute_force_neighbours(const Box<Dim>& box, const std::vector<Vec<Dim>>& positions,
                                          Index i, double radius) {
  std::vector<Index> result;
  for (std::size_t j = 0; j < positions.size(); ++j) {
    if (box.separation(positions[static_cast<std::size_t>(i)], positions[j]).norm() < radius) {
      result.push_back(static_cast<Index>(j));
    }
  }
  return result;
}

}  // namespace spsph
