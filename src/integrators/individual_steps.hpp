// Individual time steps (time_steps = individual): each particle steps by its own power-of-two fraction of a
// block, the time to the next frame, as SWIFT and GADGET do (Springel 2005, MNRAS 364, 1105, sec. 5), with
// kick-drift-kick per particle and the limiter of Saitoh & Makino (2009, ApJ 697, L99): no particle's step
// more than 4 times a neighbour's, and a particle woken, its step cut short, when a neighbour's signal would
// outrun it (Durier & Dalla Vecchia 2012, MNRAS 419, 465). Only the particles whose step ends are updated
// (the density and force passes gather over their full neighbour sums); the others are drifted: positions,
// velocities, internal energy, Z and y predicted from their last kick, h from div v.
#pragma once

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/active_set.hpp"
#include "core/box.hpp"
#include "core/hydro.hpp"
#include "integrators/leapfrog.hpp"
#include "io/run_file.hpp"
#include "physics/viscosity.hpp"

namespace spsph {

/// A block has 2^block_depth ticks; a particle in time bin b steps 2^(block_depth - b) of them, the block's
/// length / 2^b, and its steps start at multiples of that.
inline constexpr int block_depth = 52;
inline constexpr std::int64_t block_ticks = std::int64_t{1} << block_depth;

/// No particle's step is more than 2^neighbour_bin_gap = 4 times any neighbour's (Saitoh & Makino 2009).
inline constexpr int neighbour_bin_gap = 2;

/// The time bin of a step dt in a block of length span: the smallest b >= 0 with span / 2^b <= dt;
/// block_depth + 1 (no bin) for a step below span / 2^block_depth or not a number.
inline int time_bin_for(double dt, double span) {
  if (!(dt > 0.0)) return block_depth + 1;
  const double ratio = span / dt;
  if (!(ratio > 1.0)) return 0;
  int exponent = 0;
  const double mantissa = std::frexp(ratio, &exponent);  // ratio = mantissa 2^exponent, mantissa in [1/2, 1)
  const int bin = mantissa == 0.5 ? exponent - 1 : exponent;
  return std::min(bin, block_depth + 1);
}

/// The smallest bin a step starting at `tick` may take: its steps must start at multiples of their length.
inline int smallest_bin_at(std::int64_t tick) {
  return tick == 0 ? 0 : block_depth - std::countr_zero(static_cast<std::uint64_t>(tick));
}

/// exp(x) for the drift of h over one system step: the Taylor polynomial to x^4 where |x| <= 0.05 (relative
/// error below x^5 / 120 = 3e-9), as SWIFT drifts h (hydro_predict_extra); std::exp beyond.
inline double drift_exp(double x) {
  if (std::abs(x) > 0.05) return std::exp(x);
  return 1.0 + x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x * (1.0 / 24.0))));
}

template <SphMethod Method, int Dim, class Kernel>
class IndividualSteps {
 public:
  /// What one call did.
  struct Report {
    Index active = 0;         // particles updated
    double drift = 0.0;       // the time advanced
    bool block_done = false;  // every particle synchronised at the block's end
    Index woken = 0;          // particles whose step the limiter cut short
    Index too_short = -1;     // storage index of a particle whose step fell below dt_min (-1: none)
    double too_short_dt = 0.0;
  };

  IndividualSteps(Hydro<Method, Dim, Kernel>& hydro, const RunConfig& config, double dt_min)
      : hydro_(hydro), config_(config), dt_min_(dt_min) {}

  /// The floor below which a particle's step makes the run unstable.
  void set_dt_min(double dt_min) { dt_min_ = dt_min; }

  /// The time of tick `tick` of the state's block (its end exactly at block_ticks).
  static double time_of(const io::RunState& s, std::int64_t tick) {
    if (tick >= block_ticks) return s.block_end;
    return s.block_start +
           (s.block_end - s.block_start) * std::ldexp(static_cast<double>(tick), -block_depth);
  }

  /// Starts the block [state.time, end] from a synchronised state (every particle's forces current): each
  /// particle's bin, and its opening half kick.
  Report start_block(ParticleSet<Dim>& p, io::RunState& state, double end) {
    state.in_block = true;
    state.block_start = state.time;
    state.block_end = end;
    state.block_tick = 0;
    all_.resize(static_cast<std::size_t>(p.size()));
    for (std::size_t k = 0; k < all_.size(); ++k) all_[k] = static_cast<std::int32_t>(k);
    Report report;
    assign_steps(p, state, all_, report);
    return report;
  }

  /// One system step: to the next tick at which some particle's step ends, the particles whose step ends
  /// there are updated (density and force passes, closing kick) and, but at the block's end, given their
  /// next step (limiter, opening kick); the others are drifted.
  Report step(ParticleSet<Dim>& p, const Box<Dim>& box, io::RunState& state) {
    const Index n = p.size();
    if (state.block_tick == 0 || state.updates_since_sort >= sort_interval_steps * n) {
      hydro_.sort_particles();  // every field moves with its particle, the bins and half steps included
      state.updates_since_sort = 0;
    }
    const std::int64_t next = earliest_step_end(p);
    const double t_now = time_of(state, state.block_tick);
    const double t_next = time_of(state, next);
    const double drift = t_next - t_now;
    drift_all(p, box, state, next, t_next, drift);
    // Every particle at once takes the passes' path of a global step (1D, 2D: the candidate lists).
    const ActiveSet active = ActiveSet::of(active_, n);
    hydro_.compute_density(active);
    if (hydro_.parameters().time_dependent_alpha) {
      for (const std::int32_t i : active_) {
        const auto k = static_cast<std::size_t>(i);
        viscosity::update_alpha_of(p, k, t_next - time_of(state, p.step_begin[k]),
                                   Kernel::template gamma<Dim>(), hydro_.parameters().viscosity_alpha);
      }
    }
    hydro_.compute_forces(active);
    const bool pseudo_mass = !p.pseudo_mass_half.empty();
    const bool pseudo_density = !p.pseudo_density_half.empty();
    const auto count = static_cast<Index>(active_.size());
#pragma omp parallel for schedule(static)
    for (Index m = 0; m < count; ++m) {
      const auto k = static_cast<std::size_t>(active_[static_cast<std::size_t>(m)]);
      if (p.is_wall(k)) continue;
      const double half = 0.5 * (t_next - time_of(state, p.step_begin[k]));
      p.velocity[k] = p.velocity_half[k] + half * p.acceleration[k];
      p.internal_energy[k] = p.internal_energy_half[k] + half * p.internal_energy_rate[k];
      if (pseudo_mass) p.pseudo_mass[k] = p.pseudo_mass_half[k] + half * p.pseudo_mass_rate[k];
      if (pseudo_density) p.pseudo_density[k] = p.pseudo_density_half[k] + half * p.pseudo_density_rate[k];
    }
    for (const std::int32_t i : active_) {
      const auto b = static_cast<std::size_t>(p.time_bin[static_cast<std::size_t>(i)]);
      if (b >= updates_per_bin_.size()) updates_per_bin_.resize(b + 1, 0);
      ++updates_per_bin_[b];
    }
    state.block_tick = next;
    state.time = t_next;
    state.updates_since_sort += count;
    Report report;
    report.active = count;
    report.drift = drift;
    if (next == block_ticks) {
      state.in_block = false;  // every step ends at the block's end: all are synchronised
      report.block_done = true;
      return report;
    }
    assign_steps(p, state, active_, report);
    return report;
  }

  /// The particles the last step updated, ascending.
  [[nodiscard]] const std::vector<std::int32_t>& active() const { return active_; }
  /// Particle updates so far by the bin of the step they completed.
  [[nodiscard]] const std::vector<std::int64_t>& updates_per_bin() const { return updates_per_bin_; }
  /// Particles the limiter woke so far.
  [[nodiscard]] std::int64_t wake_ups() const { return wake_ups_; }

 private:
  /// The smallest step end of all particles: the next tick at which any is updated.
  static std::int64_t earliest_step_end(const ParticleSet<Dim>& p) {
    std::int64_t earliest = block_ticks;
    const Index n = p.size();
#pragma omp parallel for schedule(static) reduction(min : earliest)
    for (Index i = 0; i < n; ++i) earliest = std::min(earliest, p.step_end[static_cast<std::size_t>(i)]);
    return earliest;
  }

  /// Every particle but the walls drifted by `drift` to t_next with its half-step velocity, its v, u, Z and
  /// y predicted at t_next from its last kick, h from div v; active_ set to those whose step ends at `next`.
  void drift_all(ParticleSet<Dim>& p, const Box<Dim>& box, const io::RunState& state, std::int64_t next,
                 double t_next, double drift) {
    const Index n = p.size();
    const bool pseudo_mass = !p.pseudo_mass_half.empty();
    const bool pseudo_density = !p.pseudo_density_half.empty();
    const double h_min = hydro_.h_min();
    const double h_max = hydro_.h_max();
    const int threads = omp_get_max_threads();
    found_.resize(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
    {
      // Static partition: each thread's run of indices, gathered in thread order, ascends.
      std::vector<std::int32_t>& found = found_[static_cast<std::size_t>(omp_get_thread_num())];
      found.clear();
#pragma omp for schedule(static)
      for (Index i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (p.step_end[k] == next) found.push_back(static_cast<std::int32_t>(i));
        if (p.is_wall(k)) continue;  // fixed boundary particles (src/physics/walls.hpp)
        p.position[k] += drift * p.velocity_half[k];
        box.wrap(p.position[k]);
        const double t_begin = time_of(state, p.step_begin[k]);
        const double half = 0.5 * (time_of(state, p.step_end[k]) - t_begin);
        const double since = (t_next - t_begin) - half;  // from the step's middle; at its end exactly half
        p.velocity[k] = p.velocity_half[k] + since * p.acceleration[k];
        p.internal_energy[k] = p.internal_energy_half[k] + since * p.internal_energy_rate[k];
        if (pseudo_mass) p.pseudo_mass[k] = p.pseudo_mass_half[k] + since * p.pseudo_mass_rate[k];
        if (pseudo_density) p.pseudo_density[k] = p.pseudo_density_half[k] + since * p.pseudo_density_rate[k];
        if constexpr (!Method::traits.fixed_smoothing_length) {
          // dh/dt = (h/D) div v (predicted_smoothing_length), step by step
          p.smoothing_length[k] =
              std::clamp(p.smoothing_length[k] *
                             drift_exp(std::clamp(p.velocity_divergence[k] * drift / Dim, -0.2, 0.2)),
                         h_min, h_max);
        }
      }
    }
    active_.clear();
    for (const auto& found : found_) active_.insert(active_.end(), found.begin(), found.end());
  }

  /// The next step of each particle of `updated` (synchronised at the state's tick): its bin from
  /// particle_time_step, no larger a step than its start allows, within neighbour_bin_gap of every
  /// neighbour's; then its opening half kick. Inactive neighbours more than the gap above it, or whose step
  /// is longer than the signal velocity of the pair allows, are woken: their step ends at the next system
  /// step, their opening kick cut to match.
  void assign_steps(ParticleSet<Dim>& p, io::RunState& state, const std::vector<std::int32_t>& updated,
                    Report& report) {
    const Index n = p.size();
    const std::int64_t tick = state.block_tick;
    const double span = state.block_end - state.block_start;
    const double t_now = time_of(state, tick);
    const int smallest = smallest_bin_at(tick);
    const auto count = static_cast<Index>(updated.size());
    wanted_.resize(static_cast<std::size_t>(n));
    updating_.assign(static_cast<std::size_t>(n), 0);
    woken_.assign(static_cast<std::size_t>(n), 0);
    double shortest = std::numeric_limits<double>::infinity();
    Index shortest_at = -1;
    for (Index m = 0; m < count; ++m) {
      const auto k = static_cast<std::size_t>(updated[static_cast<std::size_t>(m)]);
      const double dt = particle_time_step<Kernel>(p, config_, k);
      const int bin = time_bin_for(dt, span);
      if (!(dt >= dt_min_) || bin > block_depth) {
        if (shortest_at < 0 || !(dt >= shortest)) {
          shortest = dt;
          shortest_at = static_cast<Index>(k);
        }
      }
      wanted_[k] = std::max(std::min(bin, block_depth), smallest);
      updating_[k] = 1;
    }
    if (shortest_at >= 0) {
      report.too_short = shortest_at;
      report.too_short_dt = shortest;
      return;
    }
    hydro_.prepare_neighbour_queries();
    const double cfl_length = 2.0 * config_.cfl * Kernel::template gamma<Dim>();
    const double beta = hydro_.parameters().viscosity_beta;
#pragma omp parallel
    {
      std::vector<std::int32_t> neighbours;
#pragma omp for schedule(dynamic, 16)
      for (Index m = 0; m < count; ++m) {
        const Index i = updated[static_cast<std::size_t>(m)];
        const auto k = static_cast<std::size_t>(i);
        int bin = wanted_[k];
        neighbours.clear();
        hydro_.for_each_gathered_neighbour(i, [&](std::int32_t j, const Vec<Dim>&, double) {
          const auto l = static_cast<std::size_t>(j);
          bin = std::max(bin, (updating_[l] ? wanted_[l] : p.time_bin[l]) - neighbour_bin_gap);
          if (!updating_[l]) neighbours.push_back(j);
        });
        bin = std::min(bin, block_depth);
        p.time_bin[k] = bin;  // read by no other particle of this loop: they read the wanted bins of these
        // Wake-ups: inactive neighbours too far above in step, or too slow for this pair's signal
        // (v_sig,ij = c_i + c_j - beta min(v_ij . r_ij / r, 0), the force pass's).
        for (const std::int32_t j : neighbours) {
          const auto l = static_cast<std::size_t>(j);
          bool wake = p.time_bin[l] < bin - neighbour_bin_gap;
          if (!wake) {
            const Vec<Dim> r_ij = p.position[k] - p.position[l];  // the sign of v_ij . r_ij is what counts
            const double v_dot_r = (p.velocity[k] - p.velocity[l]).dot(r_ij);
            double v_sig = p.sound_speed[k] + p.sound_speed[l];
            if (v_dot_r < 0.0)
              v_sig -= beta * v_dot_r / std::max(r_ij.norm(), std::numeric_limits<double>::min());
            const double length = time_of(state, p.step_end[l]) - time_of(state, p.step_begin[l]);
            wake = length * v_sig > cfl_length * p.smoothing_length[l];
          }
          if (wake) std::atomic_ref<std::uint8_t>(woken_[l]).store(1, std::memory_order_relaxed);
        }
      }
    }
    const bool pseudo_mass = !p.pseudo_mass_half.empty();
    const bool pseudo_density = !p.pseudo_density_half.empty();
#pragma omp parallel for schedule(static)
    for (Index m = 0; m < count; ++m) {
      const auto k = static_cast<std::size_t>(updated[static_cast<std::size_t>(m)]);
      p.step_begin[k] = tick;
      p.step_end[k] = tick + (std::int64_t{1} << (block_depth - p.time_bin[k]));
      if (p.is_wall(k)) continue;
      const double half = 0.5 * (time_of(state, p.step_end[k]) - t_now);
      p.velocity_half[k] = p.velocity[k] + half * p.acceleration[k];
      p.internal_energy_half[k] = p.internal_energy[k] + half * p.internal_energy_rate[k];
      if (pseudo_mass) p.pseudo_mass_half[k] = p.pseudo_mass[k] + half * p.pseudo_mass_rate[k];
      if (pseudo_density) p.pseudo_density_half[k] = p.pseudo_density[k] + half * p.pseudo_density_rate[k];
    }
    // The woken end their step now, where the drift has predicted them (their old step's acceleration carried
    // them here, as SWIFT's synchronisation of woken particles does), and start a step to the next system
    // step: a kick-drift-kick over the short interval, not one trapezoid over the whole of their long step,
    // which would credit the shock's force that woke them to all of it.
    const std::int64_t next = earliest_step_end(p);
    const double half_to_next = 0.5 * (time_of(state, next) - t_now);
    const int bin_to_next = block_depth - (63 - std::countl_zero(static_cast<std::uint64_t>(next - tick)));
    Index woken = 0;
    for (Index i = 0; i < n; ++i) {
      const auto l = static_cast<std::size_t>(i);
      if (!woken_[l] || p.step_end[l] <= next) continue;
      ++woken;
      p.step_begin[l] = tick;
      p.step_end[l] = next;
      p.time_bin[l] = bin_to_next;
      if (p.is_wall(l)) continue;
      p.velocity_half[l] = p.velocity[l] + half_to_next * p.acceleration[l];
      p.internal_energy_half[l] = p.internal_energy[l] + half_to_next * p.internal_energy_rate[l];
      if (pseudo_mass) p.pseudo_mass_half[l] = p.pseudo_mass[l] + half_to_next * p.pseudo_mass_rate[l];
      if (pseudo_density)
        p.pseudo_density_half[l] = p.pseudo_density[l] + half_to_next * p.pseudo_density_rate[l];
    }
    report.woken = woken;
    wake_ups_ += woken;
  }

  Hydro<Method, Dim, Kernel>& hydro_;
  const RunConfig& config_;
  double dt_min_;
  std::vector<std::int32_t> all_;                 // 0 .. n-1 (a block's start updates every particle)
  std::vector<std::int32_t> active_;              // those the last step updated
  std::vector<std::vector<std::int32_t>> found_;  // per thread, while drifting
  std::vector<int> wanted_;                       // the bin a particle being updated asks for
  std::vector<std::uint8_t> updating_;            // 1: being given its next step now
  std::vector<std::uint8_t> woken_;               // 1: its step is cut short
  std::vector<std::int64_t> updates_per_bin_;
  std::int64_t wake_ups_ = 0;
};

}  // namespace spsph
