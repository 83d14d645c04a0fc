// Candidate lists (Verlet lists) of 1D and 2D runs: each particle keeps the j within the larger of its own
// and j's reach (its support with a skin), in ascending order, and both passes walk these lists over steps
// until a move or a growth of h could leave a list incomplete or the particles are re-sorted.
#pragma once

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/box.hpp"
#include "core/particles.hpp"
#include "neighbours/cell_list.hpp"
#include "neighbours/support_grid.hpp"

namespace spsph {

/// Whether each particle keeps a list of its candidates (Verlet list) for both passes: in every dimension. About
/// 25 per particle in 2D at eta 1.2348 and 150 in 3D, 4 bytes each, and 8 Dim + 16 bytes for the positions the
/// lists were built at, the reaches and the supports a failed h iteration needed. In 3D the lists cost about
/// 600 bytes per particle (the 48^3 cube's peak memory 78 -> 146 MB) and halve the cost per pair of walking
/// the support grid in each pass (docs/benchmarks.md: 1.3-1.4x 2D's per pair with them, 2.2x without).
template <int Dim>
inline constexpr bool keeps_candidate_lists = true;

/// A particle's reach is candidate_skin times the support it must cover; the 10 % skin lets the lists serve
/// while particles move (by at most 5 % of a support) or h grows.
inline constexpr double candidate_skin = 1.1;

/// Particles per chunk of the force pass (core/force_pass.hpp): one thread's work, fixed so that the sums do
/// not depend on the number of threads; the lists record where they cross their particle's chunk (Runs).
/// The pairs within a chunk are evaluated once for both particles (1D, 2D); the particles are sorted by cell
/// row by row, so a chunk is a strip (2048 are 16 rows of the 128^2 square) and pairs across its two long
/// sides are evaluated from each side. On the square's force pass the gain of larger chunks levels off
/// beyond 2048, and a Morton order of the cells (square chunks) measured slower, its neighbours lying further
/// apart in memory. The accumulators of a chunk (56 bytes per particle in 2D) stay in cache.
inline constexpr Index force_chunk = 2048;

/// The largest support radius H = gamma_K h of the particles.
template <class Kernel, int Dim>
double largest_support(const ParticleSet<Dim>& p) {
  double h = 0.0;
  for (double v : p.smoothing_length) h = std::max(h, v);
  return Kernel::template support<Dim>(h);
}

/// Insertion sort: linear in the length for input already in order. The cells walked in order give lists of
/// particles sorted by cell in ascending order, but for the rows wrapped around a periodic side and the
/// particles that changed cells since the sort.
inline void sort_nearly_sorted(std::vector<std::int32_t>& values) {
  for (std::size_t k = 1; k < values.size(); ++k) {
    const std::int32_t value = values[k];
    std::size_t m = k;
    for (; m > 0 && values[m - 1] > value; --m) values[m] = values[m - 1];
    values[m] = value;
  }
}

template <int Dim, class Kernel>
class CandidateLists {
 public:
  struct Coverage {
    double approach = 0.0;  // twice the largest displacement since the build: the most a separation shrank
    bool complete = false;  // every list still holds every pair within the larger support of the two
  };

  /// Where an ascending list of particle i's candidates crosses the bounds of i's force chunk [begin, end):
  /// list[0, below_begin) holds j < begin, [below_begin, up_to_i) begin <= j <= i, [up_to_i, below_end)
  /// i < j < end and [below_end, size) j >= end. Fixed while the list is (the chunks depend only on n).
  struct Runs {
    std::int32_t below_begin = 0;
    std::int32_t up_to_i = 0;
    std::int32_t below_end = 0;
  };

  /// Whether the lists still hold every pair that interacts: list i held every j with |r_ij| <
  /// max(R_i, R_j) at the positions of the build, and a separation has since shrunk by at most twice the
  /// largest displacement d (triangle inequality). So while every particle's support H_k + 2 d <= R_k, any
  /// pair with |r_ij| < max(H_i, H_j) now was within max(R_i, R_j) then. Not complete when there are no
  /// lists.
  [[nodiscard]] Coverage coverage(const ParticleSet<Dim>& p, const Box<Dim>& box) const {
    if (reach_.empty()) return {};
    const Index n = p.size();
    double displacement2 = 0.0;
    double excess = -std::numeric_limits<double>::infinity();  // the largest H_k - R_k
#pragma omp parallel for schedule(static) reduction(max : displacement2, excess)
    for (Index i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      displacement2 = std::max(displacement2, box.separation(p.position[k], positions_[k]).squaredNorm());
      excess = std::max(excess, Kernel::template support<Dim>(p.smoothing_length[k]) - reach_[k]);
    }
    const double approach = 2.0 * std::sqrt(displacement2);
    return {approach, excess + approach <= 0.0};
  }

  /// Builds every particle's list: the j within max(R_i, R_j), each particle's reach R_k being
  /// candidate_skin times its support (or the support a failed h iteration needed), from a support grid of
  /// the reaches (rebuilt here), in ascending order, so that the sums over a list do not depend on when it
  /// was built (a restart, which builds them afresh, then repeats the uninterrupted run bit for bit). The
  /// larger of the two reaches makes the lists symmetric: a pair is kept if either particle's support could
  /// come to hold the other.
  void build(const ParticleSet<Dim>& p, const Box<Dim>& box, SupportGrid<Dim>& grid) {
    const Index n = p.size();
    reach_.resize(static_cast<std::size_t>(n));
    support_needed_.resize(static_cast<std::size_t>(n), 0.0);
    double largest_reach = 0.0;
#pragma omp parallel for schedule(static) reduction(max : largest_reach)
    for (Index i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const double support = Kernel::template support<Dim>(p.smoothing_length[k]);
      reach_[k] = candidate_skin * std::max(support, support_needed_[k]);
      largest_reach = std::max(largest_reach, reach_[k]);
      support_needed_[k] = 0.0;
    }
    grid.build(box, p.position, [this](std::size_t k) { return reach_[k]; });
    largest_reach_ = largest_reach;
    lists_.resize(static_cast<std::size_t>(n));
    runs_.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(dynamic, 64)
    for (Index i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      auto& list = lists_[k];
      list.clear();
      const double reach_i = reach_[k];
      grid.for_each_within_either(
          p.position[k], p.position, reach_i, [&](std::int32_t j, const Vec<Dim>& /*r_ij*/, double r2) {
            const double reach = std::max(reach_i, reach_[static_cast<std::size_t>(j)]);
            if (r2 < reach * reach) list.push_back(j);
          });
      sort_nearly_sorted(list);
      runs_[k] = runs_of(list, i, n);
    }
    positions_ = p.position;
    ++builds_;
  }

  /// Keeps the lists where they still hold every pair that interacts (coverage), else builds them; returns
  /// the most a separation may have shrunk since the build (0 after a build), as with_separation takes it.
  double refresh(const ParticleSet<Dim>& p, const Box<Dim>& box, SupportGrid<Dim>& grid) {
    const Coverage covered = coverage(p, box);
    if (covered.complete) return covered.approach;
    build(p, box, grid);
    return 0.0;
  }

  /// Drops the lists (they name the particles' order, which a sort changes).
  void clear() { reach_.clear(); }

  [[nodiscard]] const std::vector<std::int32_t>& list(std::size_t k) const { return lists_[k]; }
  [[nodiscard]] const Runs& runs(std::size_t k) const { return runs_[k]; }
  /// R_k: list k holds every j within max(R_k, R_j) of the build's positions.
  [[nodiscard]] double reach(std::size_t k) const { return reach_[k]; }
  /// The support particle k's h iteration needed beyond its reach: the next build covers it.
  void note_support_needed(std::size_t k, double support) { support_needed_[k] = support; }
  /// How many times the lists were built.
  [[nodiscard]] std::int64_t builds() const { return builds_; }

  /// Calls f(separation), separation(r_j) giving the minimum image r_i - r_j for the candidates of particle
  /// i's list. A list holds the j within the largest reach at its build, and a separation has changed since
  /// by at most `approach`; where r_i lies farther than their sum from every periodic face (Box::interior),
  /// separation is the plain difference, without the wrap's tests.
  template <class F>
  void with_separation(const Box<Dim>& box, const Vec<Dim>& r_i, double approach, const F& f) const {
    if (box.interior(r_i, largest_reach_ + approach)) {
      f([&r_i](const Vec<Dim>& r_j) -> Vec<Dim> { return r_i - r_j; });
    } else {
      f([&](const Vec<Dim>& r_j) { return box.separation(r_i, r_j); });
    }
  }

 private:
  static Runs runs_of(const std::vector<std::int32_t>& list, Index i, Index n) {
    const Index begin = i / force_chunk * force_chunk;
    const Index end = std::min(n, begin + force_chunk);
    const auto count_below = [&](Index bound) {
      return static_cast<std::int32_t>(std::lower_bound(list.begin(), list.end(), bound) - list.begin());
    };
    return {count_below(begin), count_below(i + 1), count_below(end)};
  }

  std::vector<std::vector<std::int32_t>> lists_;  // candidates j of each i, ascending
  std::vector<Runs> runs_;                        // where each list crosses its chunk's bounds
  std::vector<Vec<Dim>> positions_;               // the positions the lists were built at
  double largest_reach_ = 0.0;                    // the largest R_k at the build
  std::vector<double> reach_;                     // R_k (empty: no lists)
  std::vector<double> support_needed_;  // the support a particle's h iteration needed beyond its reach
  std::int64_t builds_ = 0;
};

}  // namespace spsph
