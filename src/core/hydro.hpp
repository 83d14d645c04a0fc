// The generic driver of the SPH passes, templated on method, dimension and kernel: the density pass
// (smoothing length by Newton-Raphson with bisection fallback, then the method's end step) and the force
// pass (the method's pair function over all neighbours). Loops gather over j for each i, so they are
// race-free and deterministic for any thread count; the force pass, in 1D and 2D, evaluates a pair within a
// fixed chunk of particles once for both (see compute_forces). In 1D and 2D each particle keeps a list of its
// candidates (every j within the larger of its own and j's reach, its support with a skin; ascending j)
// that both passes walk, over steps, until a move or a growth of h could leave a list incomplete or the
// particles are re-sorted (Verlet lists).
#pragma once

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "core/box.hpp"
#include "core/config.hpp"
#include "core/errors.hpp"
#include "eos/eos.hpp"
#include "kernels/kernels.hpp"
#include "methods/general_volume.hpp"
#include "methods/pair.hpp"
#include "neighbours/cell_list.hpp"
#include "physics/viscosity.hpp"
#include "physics/walls.hpp"

namespace spsph {

inline MethodParameters method_parameters(const RunConfig& c) {
  MethodParameters m;
  m.viscosity_alpha = c.viscosity_alpha;
  m.viscosity_beta = c.viscosity_beta;
  if (c.viscosity_switch == "balsara") {
    m.balsara_switch = true;
  } else if (c.viscosity_switch == "none") {
    m.balsara_switch = false;
  } else if (c.viscosity_switch == "cullen_dehnen") {
    m.balsara_switch = true;
    m.time_dependent_alpha = true;
  } else {
    throw InputError("parameter viscosity_switch: expected none, balsara or cullen_dehnen, got '" +
                     c.viscosity_switch + "'");
  }
  m.diffusion_alpha = c.diffusion_alpha;
  if (c.spsph_variant == "summed") {
    m.spsph_variant = MethodParameters::SpsphVariant::summed;
  } else if (c.spsph_variant == "integrated") {
    m.spsph_variant = MethodParameters::SpsphVariant::integrated;
  } else if (c.spsph_variant == "printed_sign") {
    m.spsph_variant = MethodParameters::SpsphVariant::printed_sign;
  } else {
    throw InputError("parameter spsph_variant: expected summed, integrated or printed_sign, got '" +
                     c.spsph_variant + "'");
  }
  m.grad_h = c.grad_h != 0;
  m.gravity = {c.gravity_x, c.gravity_y, c.gravity_z};
  m.density_diffusion_delta = c.wcsph_delta;
  if (c.wall_slip != "no_slip" && c.wall_slip != "free_slip") {
    throw InputError("parameter wall_slip: expected no_slip or free_slip, got '" + c.wall_slip + "'");
  }
  m.no_slip_walls = c.wall_slip == "no_slip";
  return m;
}

/// Particles are sorted by cell every this many steps (between steps; a particle moves less than h / 10 per
/// step), on the step number, so that a restart sorts where the uninterrupted run did.
inline constexpr std::int64_t sort_interval_steps = 16;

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

/// 2D: scalar z-component of a x b; 3D: the vector; 1D: zero.
template <int Dim>
inline Eigen::Matrix<double, (Dim == 3 ? 3 : 1), 1> cross(const Vec<Dim>& a, const Vec<Dim>& b) {
  Eigen::Matrix<double, (Dim == 3 ? 3 : 1), 1> c;
  if constexpr (Dim == 3) {
    c = a.cross(b);
  } else if constexpr (Dim == 2) {
    c[0] = a[0] * b[1] - a[1] * b[0];
  } else {
    c[0] = 0.0;
  }
  return c;
}

template <class Method, int Dim, class Kernel>
class Hydro {
 public:
  Hydro(ParticleSet<Dim>& particles, const Box<Dim>& box, const RunConfig& config)
      : p_(particles),
        box_(box),
        config_(config),
        eos_(config.materials),
        parameters_(method_parameters(config)) {
    for (std::size_t i = 0; i < p_.material_id.size(); ++i) {
      if (p_.material_id[i] < 0 || static_cast<std::size_t>(p_.material_id[i]) >= eos_.size()) {
        throw InputError("MaterialIDs: particle " + std::to_string(i) + " has material " +
                         std::to_string(p_.material_id[i]) + " but only " + std::to_string(eos_.size()) +
                         " materials are defined");
      }
    }
    if (p_.size() > std::numeric_limits<std::int32_t>::max()) {
      throw InputError("the run holds " + std::to_string(p_.size()) + " particles; at most " +
                       std::to_string(std::numeric_limits<std::int32_t>::max()) + " are supported");
    }
    h_min_ = config.h_min > 0.0 ? config.h_min : 1e-6 * box.size.minCoeff();
    h_max_ = config.h_max;
    if (h_max_ <= 0.0) {
      double limit = box.size.maxCoeff();
      for (int a = 0; a < Dim; ++a) {
        if (box.periodic[a]) limit = std::min(limit, 0.5 * box.size[a] / Kernel::template gamma<Dim>());
      }
      h_max_ = limit;
    }
  }

  [[nodiscard]] const EosTable& eos() const { return eos_; }
  [[nodiscard]] const MethodParameters& parameters() const { return parameters_; }
  [[nodiscard]] double h_min() const { return h_min_; }
  [[nodiscard]] double h_max() const { return h_max_; }
  [[nodiscard]] bool integrated_pseudo_density() const {
    if constexpr (requires { Method::density_by_continuity; }) return true;
    return Method::integrates_pseudo_density &&
           parameters_.spsph_variant == MethodParameters::SpsphVariant::integrated;
  }

  /// Sorts the particle arrays by cell for memory locality (call only between steps).
  void sort_particles() {
    cells_.build(box_, p_.position, max_support() * list_skin);
    // The force factors are not live between steps: their storage is the sort's scratch.
    static_assert(sizeof(ParticleFactors) >= sizeof(Vec<Dim>));
    factors_.resize(static_cast<std::size_t>(p_.size()));
    p_.reorder(cells_.sorted_order(), std::as_writable_bytes(std::span(factors_)));
    cells_.adopt_sorted_order();
    list_reach_.clear();  // the candidate lists name the old order
  }

  /// Density pass: h_i from n_i h_i^D = eta^D (Newton-Raphson, steps clipped to [h/2, 2h], bisection
  /// fallback; REFERENCES.md "Kernels"), then y_i, rho_i, P_i, c_i, grad-h term, div v, curl v, Balsara.
  void compute_density() {
    const Index n = p_.size();
    volume_weight_.resize(static_cast<std::size_t>(n));
    Index first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad)
    for (Index i = 0; i < n; ++i) {
      const double x = Method::volume_weight(p_, i, eos_);
      volume_weight_[static_cast<std::size_t>(i)] = x;
      if (!(x > 0.0) || !std::isfinite(x)) first_bad = std::min(first_bad, i);
    }
    if (first_bad < n) {
      const auto k = static_cast<std::size_t>(first_bad);
      throw InstabilityError("particle " + std::to_string(p_.particle_id[k]) +
                             ": volume weight x = " + std::to_string(volume_weight_[k]) + " of method " +
                             std::string(Method::name) + " is not positive (pseudo-mass or pressure weight)");
    }

    pending_.assign(static_cast<std::size_t>(n), 1);
    // Every j within `reach` of particle i is among its candidates: from the cells, one reach for all (3D),
    // or from its list, kept while every list still holds every pair it must (1D, 2D).
    double reach = 0.0;     // 3D
    double approach = 0.0;  // 1D, 2D: how much a pair's separation may have shrunk since the lists were built
    if constexpr (keeps_candidates) {
      const ListCoverage coverage = list_coverage();
      if (coverage.complete) {
        approach = coverage.approach;
      } else {
        build_candidate_lists();
      }
    } else {
      reach = max_support() * list_skin;
    }
    for (int attempt = 0; attempt < 8; ++attempt) {
      if constexpr (!keeps_candidates) cells_.build(box_, p_.position, reach);
      double needed = 0.0;
      Index failed = -1;
#pragma omp parallel reduction(max : needed)
      {
        DensityScratch candidates;
#pragma omp for schedule(dynamic, 64)
        for (Index i = 0; i < n; ++i) {
          if (!pending_[static_cast<std::size_t>(i)]) continue;
          const auto k = static_cast<std::size_t>(i);
          const double reach_i = keeps_candidates ? list_reach_[k] - approach : reach;
          const double support_needed = density_particle(i, reach_i, approach, candidates);
          if (support_needed == 0.0) {
            pending_[k] = 0;
          } else if (support_needed < 0.0) {
#pragma omp critical
            failed = failed < 0 ? i : std::min(failed, i);
          } else {
            needed = std::max(needed, support_needed);
            if constexpr (keeps_candidates) support_needed_[k] = support_needed;
          }
        }
      }
      if (failed >= 0) {
        const auto k = static_cast<std::size_t>(failed);
        std::ostringstream msg;
        msg << "particle " << p_.particle_id[k] << ": smoothing length iteration left [h_min, h_max] = ["
            << h_min_ << ", " << h_max_ << "] (h = " << p_.smoothing_length[k] << ")";
        throw InstabilityError(msg.str());
      }
      if (needed == 0.0) {
        const auto for_each_candidate = [this](Index w, const auto& f) { for_each_candidate_index(w, f); };
        walls::extrapolate_wall_states<Dim, Kernel>(
            p_, box_, for_each_candidate, eos_, parameters_, requires { Method::clamps_pressure; });
        return;
      }
      if constexpr (keeps_candidates) {
        build_candidate_lists();
        approach = 0.0;
      } else {
        reach = needed * list_skin;
      }
    }
    throw InstabilityError("smoothing length iteration did not converge within 8 neighbour-grid rebuilds");
  }

  /// Force pass: accelerations, du/dt, dZ/dt, dy/dt, signal velocities and diffusion coefficients. Chunks of
  /// force_chunk consecutive particles are one thread's work each; in 1D and 2D a pair of particles of the
  /// same chunk is evaluated once, on its lower side, for both (force_pair_both), j's terms added to the
  /// chunk's accumulators, and a particle's sums are those accumulators plus its own pairs' terms.
  void compute_forces() {
    const Index n = p_.size();
    // 1D, 2D: how much a pair's separation may have changed since the lists were built
    double approach = 0.0;
    if constexpr (keeps_candidates) {
      const ListCoverage coverage = list_coverage();
      if (coverage.complete) {
        approach = coverage.approach;
      } else {
        build_candidate_lists();
      }
    } else if (const double support = max_support(); support > cells_.cell_size()) {
      cells_.build(box_, p_.position, support * list_skin);
    }
    factors_.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const double y = p_.pseudo_density[k];
      factors_[k] = {p_.pressure[k] / (y * y), 1.0 / volume_weight_[k], 1.0 / p_.mass[k],
                     1.0 / Kernel::template support<Dim>(p_.smoothing_length[k])};
    }
    const ForceView<Dim> view{p_, volume_weight_, factors_, parameters_};
    const bool has_pseudo_mass_rate = !p_.pseudo_mass_rate.empty();  // released where unused
    const bool has_pseudo_density_rate = !p_.pseudo_density_rate.empty();
    const Index chunks = (n + force_chunk - 1) / force_chunk;
#pragma omp parallel
    {
      ForceScratch scratch;
#pragma omp for schedule(dynamic, 1)
      for (Index chunk = 0; chunk < chunks; ++chunk) {
        const Index begin = chunk * force_chunk;
        const Index end = std::min(n, begin + force_chunk);
        // What the chunk's particles receive from pairs evaluated on the lower side (symmetric pairs).
        std::vector<ForceAcc<Dim>>& received = scratch.received;
        if constexpr (keeps_candidates) {
          received.assign(static_cast<std::size_t>(end - begin), ForceAcc<Dim>());
        }
        for (Index i = begin; i < end; ++i) {
          const auto k = static_cast<std::size_t>(i);
          const InteractingPairs counts = interacting_pairs(i, approach, scratch);
          ForceAcc<Dim> acc;
          acc.signal_velocity = 2.0 * p_.sound_speed[k];
          const CandidateList<Dim>& pairs = scratch.pairs;
          for (std::size_t m = 0; m < counts.total; ++m) {
            PairGeom<Dim> g;
            g.i = i;
            g.j = pairs.index[m];
            for (int a = 0; a < Dim; ++a) g.r_ij[a] = pairs.separation[a][m];
            g.r = pairs.distance[m];
            g.inverse_r = scratch.inverse_distance[m];
            g.gradient_i = scratch.gradient_i[m];
            g.gradient_j = scratch.gradient_j[m];
            g.v_dot_r = (p_.velocity[k] - p_.velocity[static_cast<std::size_t>(g.j)]).dot(g.r_ij);
            if (m >= counts.symmetric_begin && m < counts.symmetric_end) {
              force_pair_both<Method>(view, g, acc, received[static_cast<std::size_t>(g.j - begin)]);
            } else {
              Method::force_pair(view, g, acc);
            }
          }
          if constexpr (keeps_candidates) acc = merged(received[static_cast<std::size_t>(i - begin)], acc);
          p_.acceleration[k] = acc.acceleration;
          p_.internal_energy_rate[k] = acc.du_dt;
          if (has_pseudo_mass_rate) p_.pseudo_mass_rate[k] = acc.pseudo_mass_rate;
          if (has_pseudo_density_rate) p_.pseudo_density_rate[k] = acc.pseudo_density_rate;
          p_.signal_velocity[k] = acc.signal_velocity;
          p_.diffusion_coefficient[k] = acc.diffusion_coefficient;
        }
      }
    }
    walls::finish_forces(p_, parameters_);
  }

  /// Particles per chunk of the force pass: one thread's work, fixed so that the sums do not depend on the
  /// number of threads. The pairs within a chunk are evaluated once for both particles (1D, 2D); the
  /// particles are sorted by cell row by row, so a chunk is a strip (2048 are 16 rows of the 128^2 square)
  /// and pairs across its two long sides are evaluated from each side. Measured on the square (force pass,
  /// 1 thread): 2.66 ms with 256, 2.31 with 1024, 2.24 with 2048, 2.22 with 4096 (3.08 gathering); a Morton
  /// order of the cells, whose chunks are squares, measured slower (2.43 ms at 1024), its neighbours being
  /// further apart in memory. The accumulators of a chunk (56 bytes per particle in 2D) stay in cache.
  static constexpr Index force_chunk = 2048;

  [[nodiscard]] const std::vector<double>& volume_weight() const { return volume_weight_; }
  /// How many times the candidate lists were built (1D, 2D; always 0 in 3D).
  [[nodiscard]] std::int64_t candidate_list_builds() const { return candidate_list_builds_; }

  [[nodiscard]] double max_support() const {
    double h = 0.0;
    for (double v : p_.smoothing_length) h = std::max(h, v);
    return Kernel::template support<Dim>(h);
  }

 private:
  /// The candidates of the density pass and their kernel terms at the last h tried (number_sums writes
  /// them, density_sums reads them), parallel to the candidate arrays.
  struct DensityScratch {
    CandidateList<Dim> list;
    std::vector<double> w;         // W(r_ij, h)
    std::vector<double> dw_dh;     // dW/dh
    std::vector<double> gradient;  // dW/dr / r (0 at r = 0): grad_i W = gradient r_ij
  };

  /// The interacting pairs of one particle in the force pass (index, separation, r^2, r) and what
  /// interacting_pairs computes for them.
  struct ForceScratch {
    CandidateList<Dim> pairs;
    std::vector<double> inverse_support_j;  // 1 / H_j
    std::vector<double> inverse_distance;   // 1 / r_ij
    std::vector<double> gradient_i;         // dW(r_ij, h_i)/dr / r_ij: grad_i W(h_i) = gradient_i r_ij
    std::vector<double> gradient_j;         // dW(r_ij, h_j)/dr / r_ij
    // Per particle of the chunk: what it received from the symmetric pairs of lower particles (1D, 2D).
    std::vector<ForceAcc<Dim>> received;
    /// Makes room for `extra` more pairs beyond pairs.size.
    void reserve_more(std::size_t extra) {
      pairs.reserve_more(extra);
      const std::size_t capacity = pairs.index.size();
      if (inverse_support_j.size() >= capacity) return;
      inverse_support_j.resize(capacity);
      inverse_distance.resize(capacity);
      gradient_i.resize(capacity);
      gradient_j.resize(capacity);
    }
  };

  /// Whether each particle keeps a list of its candidates (Verlet list) for both passes: in 1D and 2D
  /// (about 25 per particle at eta 1.2348, 4 bytes each, and 8 Dim + 16 bytes for the positions the lists
  /// were built at, the reaches and the supports a failed h iteration needed). In 3D there are about 100, so
  /// each pass walks the cells rather than hold 400 bytes per particle.
  static constexpr bool keeps_candidates = Dim < 3;

  /// A particle's reach is list_skin times the support it must cover; the 10 % skin lets the lists serve
  /// while particles move (by at most 5 % of a support) or h grows.
  static constexpr double list_skin = 1.1;

  /// Calls f(j) for every candidate j of particle i: from the list or the cells.
  template <class F>
  void for_each_candidate_index(Index i, const F& f) const {
    if constexpr (keeps_candidates) {
      for (const std::int32_t j : candidate_lists_[static_cast<std::size_t>(i)]) f(Index{j});
    } else {
      cells_.for_each_candidate(p_.position[static_cast<std::size_t>(i)], f);
    }
  }

  struct ListCoverage {
    double approach = 0.0;  // twice the largest displacement since the build: the most a separation shrank
    bool complete = false;  // every list still holds every pair within the larger support of the two
  };

  /// Whether the lists still hold every pair that interacts: list i held every j with |r_ij| <
  /// max(R_i, R_j) at list_positions_, and a separation has since shrunk by at most twice the largest
  /// displacement d (triangle inequality). So while every particle's support H_k + 2 d <= R_k, any pair
  /// with |r_ij| < max(H_i, H_j) now was within max(R_i, R_j) then. Not complete when there are no lists.
  [[nodiscard]] ListCoverage list_coverage() const {
    if (list_reach_.empty()) return {};
    const Index n = p_.size();
    double displacement2 = 0.0;
    double excess = -std::numeric_limits<double>::infinity();  // the largest H_k - R_k
#pragma omp parallel for schedule(static) reduction(max : displacement2, excess)
    for (Index i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      displacement2 =
          std::max(displacement2, box_.separation(p_.position[k], list_positions_[k]).squaredNorm());
      excess = std::max(excess, Kernel::template support<Dim>(p_.smoothing_length[k]) - list_reach_[k]);
    }
    const double approach = 2.0 * std::sqrt(displacement2);
    return {approach, excess + approach <= 0.0};
  }

  /// Where an ascending list of particle i's candidates crosses the bounds of i's force chunk [begin, end):
  /// list[0, below_begin) holds j < begin, [below_begin, up_to_i) begin <= j <= i, [up_to_i, below_end)
  /// i < j < end and [below_end, size) j >= end. Fixed while the list is (the chunks depend only on n).
  struct ListRuns {
    std::int32_t below_begin = 0;
    std::int32_t up_to_i = 0;
    std::int32_t below_end = 0;
  };

  static ListRuns runs_of(const std::vector<std::int32_t>& list, Index i, Index n) {
    const Index begin = i / force_chunk * force_chunk;
    const Index end = std::min(n, begin + force_chunk);
    const auto count_below = [&](Index bound) {
      return static_cast<std::int32_t>(std::lower_bound(list.begin(), list.end(), bound) - list.begin());
    };
    return {count_below(begin), count_below(i + 1), count_below(end)};
  }

  /// Builds every particle's list: the j within max(R_i, R_j), each particle's reach R_k being list_skin
  /// times its support (or the support a failed h iteration needed), from the cells, in ascending order, so
  /// that the sums over a list do not depend on when it was built (a restart, which builds them afresh,
  /// then repeats the uninterrupted run bit for bit). The larger of the two reaches makes the lists
  /// symmetric: a pair is kept if either particle's support could come to hold the other.
  void build_candidate_lists() {
    const Index n = p_.size();
    list_reach_.resize(static_cast<std::size_t>(n));
    support_needed_.resize(static_cast<std::size_t>(n), 0.0);
    double largest_reach = 0.0;
#pragma omp parallel for schedule(static) reduction(max : largest_reach)
    for (Index i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const double support = Kernel::template support<Dim>(p_.smoothing_length[k]);
      list_reach_[k] = list_skin * std::max(support, support_needed_[k]);
      largest_reach = std::max(largest_reach, list_reach_[k]);
      support_needed_[k] = 0.0;
    }
    cells_.build(box_, p_.position, largest_reach);
    largest_list_reach_ = largest_reach;
    candidate_lists_.resize(static_cast<std::size_t>(n));
    list_runs_.resize(static_cast<std::size_t>(n));
#pragma omp parallel
    {
      CandidateList<Dim> candidates;
#pragma omp for schedule(dynamic, 64)
      for (Index i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        cells_.gather(p_.position[k], p_.position, largest_reach, candidates);
        auto& list = candidate_lists_[k];
        list.clear();
        for (std::size_t m = 0; m < candidates.size; ++m) {
          const std::int32_t j = candidates.index[m];
          const double reach = std::max(list_reach_[k], list_reach_[static_cast<std::size_t>(j)]);
          if (candidates.distance2[m] < reach * reach) list.push_back(j);
        }
        sort_nearly_sorted(list);
        list_runs_[k] = runs_of(list, i, n);
      }
    }
    list_positions_ = p_.position;
    ++candidate_list_builds_;
  }

  /// Calls f(separation), separation(r_j) giving the minimum image r_i - r_j for the candidates of particle
  /// i's list. A list holds the j within the largest reach at its build, and a separation has changed since
  /// by at most `approach`; where r_i lies farther than their sum from every periodic face (Box::interior),
  /// separation is the plain difference, without the wrap's tests.
  template <class F>
  void with_list_separation(const Vec<Dim>& r_i, double approach, const F& f) const {
    if (box_.interior(r_i, largest_list_reach_ + approach)) {
      f([&r_i](const Vec<Dim>& r_j) -> Vec<Dim> { return r_i - r_j; });
    } else {
      f([&](const Vec<Dim>& r_j) { return box_.separation(r_i, r_j); });
    }
  }

  /// The candidates of particle i (every j within `reach`, from its list or the cells) with their
  /// separations, and the kernel-term arrays sized to them; `approach` as for with_list_separation (1D, 2D).
  void gather_candidates(Index i, double reach, double approach, DensityScratch& scratch) const {
    const auto k = static_cast<std::size_t>(i);
    if constexpr (keeps_candidates) {
      const auto& list = candidate_lists_[k];
      CandidateList<Dim>& c = scratch.list;
      c.size = 0;
      c.reserve_more(list.size());
      const Vec<Dim>& r_i = p_.position[k];
      with_list_separation(r_i, approach, [&](const auto& separation) {
        for (std::size_t m = 0; m < list.size(); ++m) {
          const std::int32_t j = list[m];
          const Vec<Dim> r_ij = separation(p_.position[static_cast<std::size_t>(j)]);
          c.index[m] = j;
          for (int a = 0; a < Dim; ++a) c.separation[a][m] = r_ij[a];
          c.distance2[m] = r_ij.squaredNorm();
        }
      });
      c.size = list.size();
      c.take_square_roots();
    } else {
      cells_.gather(p_.position[k], p_.position, reach, scratch.list);
    }
    if (scratch.w.size() < scratch.list.size) {
      scratch.w.resize(scratch.list.index.size());
      scratch.dw_dh.resize(scratch.list.index.size());
      scratch.gradient.resize(scratch.list.index.size());
    }
  }

  /// A particle's sums: what it received from the symmetric pairs of lower particles, then its own.
  static ForceAcc<Dim> merged(const ForceAcc<Dim>& from_lower, const ForceAcc<Dim>& own) {
    ForceAcc<Dim> sum;
    sum.acceleration = from_lower.acceleration + own.acceleration;
    sum.du_dt = from_lower.du_dt + own.du_dt;
    sum.pseudo_mass_rate = from_lower.pseudo_mass_rate + own.pseudo_mass_rate;
    sum.pseudo_density_rate = from_lower.pseudo_density_rate + own.pseudo_density_rate;
    sum.signal_velocity = std::max(from_lower.signal_velocity, own.signal_velocity);
    sum.diffusion_coefficient = std::max(from_lower.diffusion_coefficient, own.diffusion_coefficient);
    return sum;
  }

  /// How interacting_pairs split a particle's pairs: [symmetric_begin, symmetric_end) are evaluated for
  /// both sides, the others for i only.
  struct InteractingPairs {
    std::size_t total = 0;
    std::size_t symmetric_begin = 0;
    std::size_t symmetric_end = 0;
  };

  /// The pairs of particle i that interact in the force pass (r < H_i or r < H_j, r > 0), with 1/r and the
  /// kernel gradients' radial factors dW(r, h_i)/dr / r and dW(r, h_j)/dr / r. With candidate lists (1D,
  /// 2D), i being in its force chunk [begin, end) (list_runs_): the pairs with chunk particles j > i are
  /// symmetric (evaluated here for both sides), those with chunk particles j < i are left out (evaluated on
  /// j's side), and those with particles outside the chunk are for i alone; all in list order. In 3D (cells)
  /// every pair is for i alone, in cell order. The candidates are kept without a branch (each is written, and
  /// the count advances past those that interact); the arithmetic is then one branch-free loop over the pairs
  /// that vectorises and rounds as a scalar loop would, so a pair's values do not depend on its place.
  /// `approach` as for with_list_separation.
  InteractingPairs interacting_pairs(Index i, double approach, ForceScratch& scratch) const {
    const auto k = static_cast<std::size_t>(i);
    const double support_i = Kernel::template support<Dim>(p_.smoothing_length[k]);
    const double support_i2 = support_i * support_i;
    std::size_t count = 0;
    scratch.pairs.size = 0;
    const auto keep = [&](Index j, const Vec<Dim>& r_ij) {
      const double r2 = r_ij.squaredNorm();
      const double inverse_support_j = factors_[static_cast<std::size_t>(j)].inverse_support;
      CandidateList<Dim>& pairs = scratch.pairs;
      pairs.index[count] = static_cast<std::int32_t>(j);
      for (int a = 0; a < Dim; ++a) pairs.separation[a][count] = r_ij[a];
      pairs.distance2[count] = r2;
      scratch.inverse_support_j[count] = inverse_support_j;
      // Pairs interact within the larger support; r = 0 is the particle itself (or one at the same place:
      // no direction).
      const bool within = r2 < support_i2 || r2 * inverse_support_j * inverse_support_j < 1.0;
      count += r2 != 0.0 && within ? 1 : 0;
    };
    InteractingPairs split;
    if constexpr (keeps_candidates) {
      // The list ascends: [first, lower) j < begin, [lower, above_i) begin <= j <= i (left out), [above_i,
      // upper) i < j < end (symmetric), [upper, last) j >= end.
      const auto& list = candidate_lists_[k];
      scratch.reserve_more(list.size());
      const Vec<Dim>& r_i = p_.position[k];
      const ListRuns& runs = list_runs_[k];
      const auto lower = list.begin() + runs.below_begin;
      const auto above_i = list.begin() + runs.up_to_i;
      const auto upper = list.begin() + runs.below_end;
      with_list_separation(r_i, approach, [&](const auto& separation) {
        const auto keep_range = [&](auto from, auto to) {
          for (auto m = from; m != to; ++m)
            keep(Index{*m}, separation(p_.position[static_cast<std::size_t>(*m)]));
        };
        keep_range(list.begin(), lower);
        split.symmetric_begin = count;
        keep_range(above_i, upper);
        split.symmetric_end = count;
        keep_range(upper, list.end());
      });
    } else {
      cells_.for_each_candidate_separation(p_.position[k], p_.position, [&](Index j, const Vec<Dim>& r_ij) {
        if (count == scratch.pairs.index.size()) scratch.reserve_more(count + 1);
        keep(j, r_ij);
      });
    }
    split.total = count;
    scratch.pairs.size = count;
    const double inverse_support_i = factors_[k].inverse_support;
    const KernelScale scale_i = Kernel::template scale_from_inverse_support<Dim>(inverse_support_i);
    const double* distance2 = scratch.pairs.distance2.data();
    const double* inverse_support = scratch.inverse_support_j.data();
    double* distance = scratch.pairs.distance.data();
    double* inverse_distance = scratch.inverse_distance.data();
    double* gradient_i = scratch.gradient_i.data();
    double* gradient_j = scratch.gradient_j.data();
#pragma omp simd
    for (std::size_t m = 0; m < count; ++m) {
      const double r = std::sqrt(distance2[m]);
      distance[m] = r;
      const double inverse_r = 1.0 / r;
      const KernelScale scale_j = Kernel::template scale_from_inverse_support<Dim>(inverse_support[m]);
      const double q_i_of_r = r * inverse_support_i;
      const double q_j_of_r = r * inverse_support[m];
      const double q_i = q_i_of_r < 1.0 ? q_i_of_r : 1.0;  // f'(1) = 0: no force beyond a support
      const double q_j = q_j_of_r < 1.0 ? q_j_of_r : 1.0;
      double f = 0.0;
      double df_i = 0.0;
      double df_j = 0.0;
      Kernel::template shape<Dim>(q_i, f, df_i);
      Kernel::template shape<Dim>(q_j, f, df_j);
      inverse_distance[m] = inverse_r;
      gradient_i[m] = (scale_i.norm_gradient * df_i) * inverse_r;
      gradient_j[m] = (scale_j.norm_gradient * df_j) * inverse_r;
    }
    return split;
  }

  /// The number-density sums n_i and dn_i/dh at smoothing length h (all the iteration of h needs). Keeps
  /// each candidate's kernel terms (zero beyond the support), so that density_sums at the converged h
  /// evaluates no kernel. The kernel terms come from a branch-free loop that vectorises (q = 1 beyond the
  /// support gives f = f' = 0 for every kernel); the sums are then taken in candidate order, where the zeros
  /// add nothing, so they equal a sum over the neighbours alone.
  [[nodiscard]] DensityAcc<Dim> number_sums(double h, DensityScratch& scratch) const {
    const KernelScale scale = Kernel::template scale<Dim>(h);
    const double support = Kernel::template support<Dim>(h);
    const double support2 = support * support;
    const double inverse_h = 1.0 / h;
    const double* distance2 = scratch.list.distance2.data();
    const double* distance = scratch.list.distance.data();
    double* w = scratch.w.data();
    double* dw_dh = scratch.dw_dh.data();
    double* gradient = scratch.gradient.data();
    const std::size_t size = scratch.list.size;
    // Every value computed before the selects, so that they become blends (vectorisable only with
    // -fno-trapping-math: CMakeLists.txt).
    const double inverse_support = scale.inverse_support;
    const double norm = scale.norm;
    const double norm_gradient = scale.norm_gradient;
#pragma omp simd
    for (std::size_t k = 0; k < size; ++k) {
      const double r = distance[k];
      const double q_of_r = r * inverse_support;
      const double q_below_1 = q_of_r < 1.0 ? q_of_r : 1.0;
      const double q = distance2[k] < support2 ? q_below_1 : 1.0;
      double f = 0.0;
      double df = 0.0;
      Kernel::template shape<Dim>(q, f, df);
      const KernelValue kv{norm * f, norm_gradient * df};
      w[k] = kv.w;
      dw_dh[k] = kv.template dw_dh_from_inverse_h<Dim>(r, inverse_h);
      gradient[k] = r > 0.0 ? kv.dw_dr / r : 0.0;  // 0 for the particle itself
    }
    DensityAcc<Dim> s;
    for (std::size_t k = 0; k < size; ++k) {
      s.number_density += w[k];
      s.dn_dh += dw_dh[k];
      s.neighbours += distance2[k] < support2 ? 1 : 0;
    }
    return s;
  }

  /// Completes the sums of number_sums(h) (same h, same candidates): y_i, dy_i/dh, div v and curl v terms.
  /// Scalar: vectorised, its loads of x_j and v_j would be gathers (not measured since -fno-trapping-math
  /// made vectorisation possible at all).
  void density_sums(Index i, const DensityScratch& scratch, DensityAcc<Dim>& s) const {
    const Vec<Dim> v_i = p_.velocity[static_cast<std::size_t>(i)];
    const CandidateList<Dim>& list = scratch.list;
    // Without a branch on the support (a third of the candidates lie beyond it, unpredictably): their
    // kernel terms are exact zeros, so their terms add nothing and the sums equal those over the neighbours.
    for (std::size_t k = 0; k < list.size; ++k) {
      const auto l = static_cast<std::size_t>(list.index[k]);
      const double x_j = volume_weight_[l];
      Vec<Dim> r_ij;
      for (int a = 0; a < Dim; ++a) r_ij[a] = list.separation[a][k];
      const Vec<Dim> grad_w = scratch.gradient[k] * r_ij;
      const Vec<Dim> v_ij = v_i - p_.velocity[l];
      s.weighted_density += x_j * scratch.w[k];
      s.dy_dh += x_j * scratch.dw_dh[k];
      s.divergence_sum += x_j * v_ij.dot(grad_w);
      s.curl_sum += x_j * cross<Dim>(v_ij, grad_w);
    }
  }

  /// Iterates h_i and, once converged, runs the end step. Returns 0 when done, the support radius it
  /// needs when that is beyond `reach` (h_i is then left as it was, so that the retry with a larger reach
  /// takes the same path: the result does not depend on the reach), or -1 when h left [h_min, h_max].
  /// The candidates within the reach are gathered once, so each iteration only re-evaluates the kernel
  /// for n_i, and the other sums are taken once, at the converged h.
  double density_particle(Index i, double reach, double approach, DensityScratch& candidates) {
    const auto k = static_cast<std::size_t>(i);
    const double target = std::pow(config_.eta, Dim);
    double h = p_.smoothing_length[k];
    if constexpr (requires { Method::fixed_smoothing_length; }) {
      const double support = Kernel::template support<Dim>(h);
      if (support > reach) return support;
      gather_candidates(i, reach, approach, candidates);
      DensityAcc<Dim> s = number_sums(h, candidates);
      density_sums(i, candidates, s);
      density_end(i, s);
      return 0.0;
    }
    double h_low = 0.0;
    double h_high = std::numeric_limits<double>::infinity();
    gather_candidates(i, reach, approach, candidates);
    for (int iteration = 0; iteration < 100; ++iteration) {
      if (!(h >= h_min_ && h <= h_max_)) {
        p_.smoothing_length[k] = h;
        return -1.0;
      }
      const double support = Kernel::template support<Dim>(h);
      if (support > reach) return support;
      DensityAcc<Dim> s = number_sums(h, candidates);
      const double h_pow = std::pow(h, Dim);
      const double residual = s.number_density * h_pow - target;
      if (std::abs(residual) <= config_.h_tolerance * Dim * target) {
        p_.smoothing_length[k] = h;
        density_sums(i, candidates, s);
        density_end(i, s);
        return 0.0;
      }
      if (residual < 0.0) {
        h_low = h;
      } else {
        h_high = h;
      }
      const double slope = s.dn_dh * h_pow + Dim * s.number_density * h_pow / h;
      double h_next = slope > 0.0 ? h - residual / slope : -1.0;
      h_next = std::clamp(h_next, 0.5 * h, 2.0 * h);
      if (!(h_next > h_low && h_next < h_high)) {
        h_next = std::isfinite(h_high) ? 0.5 * (h_low + h_high) : 2.0 * h;
      }
      h = h_next;
    }
    p_.smoothing_length[k] = h;
    return -1.0;
  }

  /// End of the density pass for particle i: the only place the density pass writes particle i.
  /// rho_i = m_i y_i / x_i  (seed: rho = m y / Z; SSPH: x = m gives rho = y; DISPH: rho = m P / Y)
  void density_end(Index i, const DensityAcc<Dim>& s) {
    const auto k = static_cast<std::size_t>(i);
    const double h = p_.smoothing_length[k];
    const double x_i = volume_weight_[k];
    const bool integrated = integrated_pseudo_density();
    const double y_i = integrated ? p_.pseudo_density[k] : s.weighted_density;
    p_.pseudo_density[k] = y_i;
    p_.number_density[k] = s.number_density;
    p_.neighbour_count[k] = s.neighbours;
    p_.grad_h_term[k] = integrated ? 0.0 : general_volume::grad_h_term<Dim>(h, s);
    const double rho = p_.mass[k] * y_i / x_i;
    p_.density[k] = rho;
    const int material = p_.material_id[k];
    double pressure = eos_.pressure(material, rho, p_.internal_energy[k]);
    double sound_speed = eos_.sound_speed(material, rho, p_.internal_energy[k]);
    p_.pressure_clamped[k] = 0;
    if constexpr (requires { Method::clamps_pressure; }) {
      const double floor = Method::pressure_floor(rho, sound_speed);
      if (!(pressure > floor)) {
        pressure = floor;
        p_.pressure_clamped[k] = 1;
      }
      // Wall particles keep their Y: their state comes from the fluid (walls.hpp), and one out of the fluid's
      // reach would otherwise feed its own clamped pressure back into Y and rho without bound.
      if (!eos_.is_ideal_gas(material) && !p_.is_wall(k)) p_.pseudo_mass[k] = p_.mass[k] * pressure / rho;
    }
    p_.pressure[k] = pressure;
    p_.sound_speed[k] = sound_speed;
    const double divergence = general_volume::velocity_divergence<Dim>(s);
    const double curl = general_volume::velocity_curl<Dim>(s);
    p_.velocity_divergence[k] = divergence;
    p_.velocity_curl[k] = curl;
    p_.balsara[k] = parameters_.balsara_switch ? viscosity::balsara(divergence, curl, sound_speed, h) : 1.0;
  }

  ParticleSet<Dim>& p_;
  Box<Dim> box_;
  RunConfig config_;
  EosTable eos_;
  MethodParameters parameters_;
  CellList<Dim> cells_;
  std::vector<double> volume_weight_;
  std::vector<char> pending_;             // particles whose h the density pass has yet to converge
  std::vector<ParticleFactors> factors_;  // per-particle factors of the force pass; the sort's scratch
  std::vector<std::vector<std::int32_t>> candidate_lists_;  // candidates j of each i, ascending (1D, 2D)
  std::vector<ListRuns> list_runs_;                         // where each list crosses its chunk's bounds
  std::vector<Vec<Dim>> list_positions_;                    // the positions the lists were built at
  double largest_list_reach_ = 0.0;                         // the largest R_k at the build
  std::vector<double> list_reach_;      // R_k: list i holds every j within max(R_i, R_j) (empty: no lists)
  std::vector<double> support_needed_;  // the support a particle's h iteration needed beyond its reach
  std::int64_t candidate_list_builds_ = 0;
  double h_min_ = 0.0;
  double h_max_ = 0.0;
};

}  // namespace spsph
