// Cells per level of radius, for neighbour queries whose radius varies from particle to particle: every j
// within r of a point (the density pass gathers so), and every j within the larger of r and j's own radius
// (pairs that interact through either support: the force pass and the candidate lists' build). Level l holds
// the particles whose radius lies in (r_0 2^(l-1), r_0 2^l], r_0 the smallest radius, each level with cells
// of half its largest radius, so that a query visits cells sized to what it asks for however widely h varies
// (a Sedov blast's hot centre has 12 times the h of its shell); within a level the cells are walked in rows
// along axis 0, and a row is cut to the chord of the query's sphere.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/box.hpp"
#include "core/particles.hpp"
#include "neighbours/cell_list.hpp"

namespace spsph {

template <int Dim>
class SupportGrid {
 public:
  /// At most this many levels: radii beyond r_0 2^(max_levels - 1) share the top level.
  static constexpr int max_levels = 16;

  /// Buckets the particles by level of radius(k) (> 0) and, within a level, by cell; each level's cells are
  /// at least half its largest radius wide (and there are at most about 8 per particle of the level).
  template <class Radius>
  void build(const Box<Dim>& box, const std::vector<Vec<Dim>>& positions, const Radius& radius) {
    box_ = box;
    const std::size_t n = positions.size();
    level_of_.resize(n);
    double smallest = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < n; ++k) smallest = std::min(smallest, radius(k));
    smallest_ = smallest;
    std::array<std::size_t, max_levels> members{};
    bound_.fill(0.0);
    for (std::size_t k = 0; k < n; ++k) {
      const double r = radius(k);
      const int l = level_for(r);
      level_of_[k] = static_cast<std::int8_t>(l);
      ++members[static_cast<std::size_t>(l)];
      bound_[static_cast<std::size_t>(l)] = std::max(bound_[static_cast<std::size_t>(l)], r);
    }
    levels_.clear();
    std::array<int, max_levels> slot{};
    std::size_t cells = 0;
    for (int l = 0; l < max_levels; ++l) {
      slot[static_cast<std::size_t>(l)] = -1;
      const std::size_t count = members[static_cast<std::size_t>(l)];
      if (count == 0) continue;
      slot[static_cast<std::size_t>(l)] = static_cast<int>(levels_.size());
      Level level;
      level.level = l;
      level.first_cell = cells;
      double width =
          bound_[static_cast<std::size_t>(l)] / static_cast<double>(CellList<Dim>::cells_per_reach);
      const double max_cells = 8.0 * static_cast<double>(count) + 64.0;
      double cells_at_width = 1.0;
      for (int a = 0; a < Dim; ++a) cells_at_width *= std::max(1.0, std::floor(box.size[a] / width));
      if (cells_at_width > max_cells) width *= std::pow(cells_at_width / max_cells, 1.0 / Dim);
      std::size_t total = 1;
      for (int a = 0; a < Dim; ++a) {
        level.cells_per_axis[a] = static_cast<Index>(std::max(1.0, std::floor(box.size[a] / width)));
        level.inverse_width[a] = static_cast<double>(level.cells_per_axis[a]) / box.size[a];
        level.width[a] = box.size[a] / static_cast<double>(level.cells_per_axis[a]);
        total *= static_cast<std::size_t>(level.cells_per_axis[a]);
      }
      cells += total;
      levels_.push_back(level);
    }
    // Counting sort by (level, cell), stable: within a cell the members ascend in index.
    cell_start_.assign(cells + 1, 0);
    cell_of_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const Level& level = levels_[static_cast<std::size_t>(slot[static_cast<std::size_t>(level_of_[k])])];
      const std::size_t c = level.first_cell + level.linear(level.cell_coordinates(box_, positions[k]));
      cell_of_[k] = static_cast<std::uint32_t>(c);
      ++cell_start_[c + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
    members_.resize(n);
    for (std::size_t k = 0; k < n; ++k) members_[cell_start_[cell_of_[k]]++] = static_cast<std::int32_t>(k);
    for (std::size_t c = cells; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
    cell_start_[0] = 0;
    for (Level& level : levels_) level.bound = bound_[static_cast<std::size_t>(level.level)];
  }

  /// Raises the radius recorded for particle k (its h grew after the build), so that queries of either
  /// radius still find it. Not thread-safe: call serially.
  void raise_radius(std::size_t k, double radius) {
    const auto l = static_cast<std::size_t>(level_of_[k]);
    if (radius <= bound_[l]) return;
    bound_[l] = radius;
    for (Level& level : levels_) {
      if (static_cast<std::size_t>(level.level) == l) level.bound = radius;
    }
  }

  /// The largest radius recorded (at the build or raised since).
  [[nodiscard]] double largest_radius() const {
    double largest = 0.0;
    for (const Level& level : levels_) largest = std::max(largest, level.bound);
    return largest;
  }

  /// Calls f(j, r_ij, r2) for every particle j with r2 = |r_ij|^2 < radius^2, r_ij = r_i - r_j the minimum
  /// image (as Box::separation computes it), r_i's own particle included; levels in order, then rows.
  template <class F>
  void for_each_within(const Vec<Dim>& r_i, const std::vector<Vec<Dim>>& positions, double radius,
                       F&& f) const {
    for (const Level& level : levels_) visit_level(level, r_i, positions, radius, f);
  }

  /// As for_each_within, for every j within the larger of `radius` and j's own radius, and possibly some
  /// beyond (every j of a level within the level's largest radius): the caller tests each pair exactly.
  template <class F>
  void for_each_within_either(const Vec<Dim>& r_i, const std::vector<Vec<Dim>>& positions, double radius,
                              F&& f) const {
    for (const Level& level : levels_) visit_level(level, r_i, positions, std::max(radius, level.bound), f);
  }

  /// Fills `candidates` with every j within `radius` (for_each_within), r_i's own particle included.
  void gather(const Vec<Dim>& r_i, const std::vector<Vec<Dim>>& positions, double radius,
              CandidateList<Dim>& candidates) const {
    candidates.size = 0;
    for_each_within(r_i, positions, radius, [&](std::int32_t j, const Vec<Dim>& r_ij, double r2) {
      if (candidates.size == candidates.index.size()) candidates.reserve_more(16);
      const std::size_t m = candidates.size++;
      candidates.index[m] = j;
      for (int a = 0; a < Dim; ++a) candidates.separation[a][m] = r_ij[a];
      candidates.distance2[m] = r2;
    });
    candidates.take_square_roots();
  }

 private:
  struct Level {
    int level = 0;
    std::size_t first_cell = 0;  // of cell_start_
    double bound = 0.0;          // the largest radius of its particles
    std::array<Index, Dim> cells_per_axis{};
    std::array<double, Dim> inverse_width{};
    std::array<double, Dim> width{};

    [[nodiscard]] std::array<Index, Dim> cell_coordinates(const Box<Dim>& box, const Vec<Dim>& r) const {
      std::array<Index, Dim> c{};
      for (int a = 0; a < Dim; ++a) {
        const auto x = static_cast<Index>(std::floor((r[a] - box.lower[a]) * inverse_width[a]));
        c[a] = std::clamp<Index>(x, 0, cells_per_axis[a] - 1);
      }
      return c;
    }
    [[nodiscard]] std::size_t linear(const std::array<Index, Dim>& c) const {
      Index id = 0;
      for (int a = Dim - 1; a >= 0; --a) id = id * cells_per_axis[a] + c[a];
      return static_cast<std::size_t>(id);
    }
  };

  /// Level l holds radii in (r_0 2^(l-1), r_0 2^l]; level 0 up to r_0.
  [[nodiscard]] int level_for(double radius) const {
    if (!(radius > smallest_)) return 0;
    int exponent = 0;
    const double mantissa = std::frexp(radius / smallest_, &exponent);  // ratio = mantissa 2^exponent
    const int level = mantissa == 0.5 ? exponent - 1 : exponent;
    return std::clamp(level, 0, max_levels - 1);
  }

  /// The unwrapped cell index of coordinate x along axis a (floor, not clamped).
  [[nodiscard]] static Index unwrapped_cell(const Level& level, const Box<Dim>& box, int a, double x) {
    return static_cast<Index>(std::floor((x - box.lower[a]) * level.inverse_width[a]));
  }

  /// Visits the cells of `level` within `radius` of r_i: along each axis above 0 the rows whose band lies
  /// within the radius (with the distance still left for the axes below), along axis 0 the cells of the
  /// chord. A periodic axis whose range would cover all its cells is walked once, each pair then taking its
  /// nearest image (Box::separation).
  template <class F>
  void visit_level(const Level& level, const Vec<Dim>& r_i, const std::vector<Vec<Dim>>& positions,
                   double radius, F& f) const {
    // The cell walk is conservative by a relative 1e-9 (a cell's band and its particles' assignment round
    // apart by about 1e-16); the pairs are then tested against the radius itself.
    const double reach = radius * (1.0 + 1e-9);
    std::array<Index, Dim> low{};
    std::array<Index, Dim> high{};
    bool whole_axes = false;  // some periodic axis is walked whole: nearest images per pair
    for (int a = 0; a < Dim; ++a) {
      low[a] = unwrapped_cell(level, box_, a, r_i[a] - reach);
      high[a] = unwrapped_cell(level, box_, a, r_i[a] + reach);
      const Index n = level.cells_per_axis[a];
      if (box_.periodic[a]) {
        if (high[a] - low[a] + 1 >= n) whole_axes = true;
      } else {
        low[a] = std::max<Index>(low[a], 0);
        high[a] = std::min<Index>(high[a], n - 1);
        if (low[a] > high[a]) return;
      }
    }
    if (whole_axes) {
      for (int a = 0; a < Dim; ++a) {
        if (box_.periodic[a] && high[a] - low[a] + 1 >= level.cells_per_axis[a]) {
          low[a] = 0;
          high[a] = level.cells_per_axis[a] - 1;
        }
      }
      const double radius2 = radius * radius;
      visit_box(level, low, high, [&](std::size_t begin, std::size_t end) {
        for (std::size_t m = begin; m < end; ++m) {
          const std::int32_t j = members_[m];
          const Vec<Dim> r_ij = box_.separation(r_i, positions[static_cast<std::size_t>(j)]);
          const double r2 = r_ij.squaredNorm();
          if (r2 < radius2) f(j, r_ij, r2);
        }
      });
      return;
    }
    std::array<Index, Dim> c{};
    Vec<Dim> shift = Vec<Dim>::Zero();
    visit_rows<Dim - 1>(level, r_i, positions, radius, reach * reach, low, high, c, shift, f);
  }

  /// Every cell of the box [low, high] (wrapped into the grid; no cell twice), as runs along axis 0.
  template <class G>
  void visit_box(const Level& level, const std::array<Index, Dim>& low, const std::array<Index, Dim>& high,
                 const G& g) const {
    std::array<Index, Dim> c{};
    const auto wrap = [&](int a, Index u) {
      const Index n = level.cells_per_axis[a];
      return ((u % n) + n) % n;
    };
    const auto run = [&](Index first, Index last) {
      c[0] = first;
      const std::size_t begin = cell_start_[level.first_cell + level.linear(c)];
      c[0] = last;
      const std::size_t end = cell_start_[level.first_cell + level.linear(c) + 1];
      g(begin, end);
    };
    const auto row = [&]() {
      const Index n = level.cells_per_axis[0];
      if (high[0] - low[0] + 1 >= n) {
        run(0, n - 1);
        return;
      }
      const Index first = wrap(0, low[0]);
      const Index last = wrap(0, high[0]);
      if (first <= last) {
        run(first, last);
      } else {
        run(first, n - 1);
        run(0, last);
      }
    };
    if constexpr (Dim == 1) {
      row();
    } else if constexpr (Dim == 2) {
      for (Index u = low[1]; u <= high[1]; ++u) {
        c[1] = wrap(1, u);
        row();
      }
    } else {
      for (Index v = low[2]; v <= high[2]; ++v) {
        c[2] = wrap(2, v);
        for (Index u = low[1]; u <= high[1]; ++u) {
          c[1] = wrap(1, u);
          row();
        }
      }
    }
  }

  /// The rows along axis `Axis` (> 0) within the distance left (left2 = reach^2 minus the squared distances
  /// of the axes above), then axis 0's chord.
  template <int Axis, class F>
  void visit_rows(const Level& level, const Vec<Dim>& r_i, const std::vector<Vec<Dim>>& positions,
                  double radius, double left2, const std::array<Index, Dim>& low,
                  const std::array<Index, Dim>& high, std::array<Index, Dim>& c, Vec<Dim>& shift,
                  F& f) const {
    if constexpr (Axis == 0) {
      visit_chord(level, r_i, positions, radius, left2, c, shift, f);
    } else {
      const Index n = level.cells_per_axis[Axis];
      const double lower = box_.lower[Axis];
      const double w = level.width[Axis];
      for (Index u = low[Axis]; u <= high[Axis]; ++u) {
        // The band of unwrapped cell u, [lower + u w, lower + (u + 1) w], and r_i's distance from it.
        const double band_low = lower + static_cast<double>(u) * w;
        const double band_high = band_low + w;
        const double d = std::max({0.0, band_low - r_i[Axis], r_i[Axis] - band_high});
        const double rest2 = left2 - d * d;
        if (rest2 < 0.0) continue;
        Index x = u;
        shift[Axis] = 0.0;
        if (x < 0) {  // periodic (open axes were clamped): the image one period below
          x += n;
          shift[Axis] = box_.size[Axis];
        } else if (x >= n) {
          x -= n;
          shift[Axis] = -box_.size[Axis];
        }
        c[Axis] = x;
        visit_rows<Axis - 1>(level, r_i, positions, radius, rest2, low, high, c, shift, f);
      }
    }
  }

  /// The cells of the current row along axis 0 within the chord sqrt(left2) of r_i, as at most three runs
  /// (wrapped below, direct, wrapped above), each pair's separation (r_i - r_j) + shift.
  template <class F>
  void visit_chord(const Level& level, const Vec<Dim>& r_i, const std::vector<Vec<Dim>>& positions,
                   double radius, double left2, std::array<Index, Dim>& c, Vec<Dim>& shift, F& f) const {
    const double chord = std::sqrt(left2);
    const Index n = level.cells_per_axis[0];
    Index low = unwrapped_cell(level, box_, 0, r_i[0] - chord);
    Index high = unwrapped_cell(level, box_, 0, r_i[0] + chord);
    if (!box_.periodic[0]) {
      low = std::max<Index>(low, 0);
      high = std::min<Index>(high, n - 1);
      if (low > high) return;
    }
    const double radius2 = radius * radius;
    const auto run = [&](Index first, Index last, double shift_0) {
      c[0] = first;
      const std::size_t begin = cell_start_[level.first_cell + level.linear(c)];
      c[0] = last;
      const std::size_t end = cell_start_[level.first_cell + level.linear(c) + 1];
      shift[0] = shift_0;
      for (std::size_t m = begin; m < end; ++m) {
        const std::int32_t j = members_[m];
        const Vec<Dim>& r_j = positions[static_cast<std::size_t>(j)];
        Vec<Dim> r_ij;
        for (int a = 0; a < Dim; ++a) r_ij[a] = (r_i[a] - r_j[a]) + shift[a];
        double r2 = 0.0;
        for (int a = 0; a < Dim; ++a) r2 += r_ij[a] * r_ij[a];
        if (r2 < radius2) f(j, r_ij, r2);
      }
    };
    if (low < 0) run(low + n, n - 1, box_.size[0]);
    if (std::max<Index>(low, 0) <= std::min(high, n - 1))
      run(std::max<Index>(low, 0), std::min(high, n - 1), 0.0);
    if (high >= n) run(0, high - n, -box_.size[0]);
  }

  Box<Dim> box_;
  double smallest_ = 0.0;
  std::array<double, max_levels> bound_{};
  std::vector<Level> levels_;              // the non-empty levels, ascending
  std::vector<std::int8_t> level_of_;      // per particle
  std::vector<std::uint32_t> cell_of_;     // per particle: its cell (build scratch)
  std::vector<std::uint32_t> cell_start_;  // members_[cell_start_[c], cell_start_[c + 1]) lie in cell c
  std::vector<std::int32_t> members_;      // particle indices by level and cell
};

}  // namespace spsph
