// Particle storage: one array per named field (structure of arrays), dimension a template parameter.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <vector>

namespace spsph {

using Index = std::int64_t;

template <int Dim>
using Vec = Eigen::Matrix<double, Dim, 1>;

/// The state of every particle. Fields marked "state" are integrated in time and define the run;
/// fields marked "derived" are recomputed from the state by the density and force passes but are
/// stored in checkpoints as well, so that a restart continues bit for bit.
/// Values of ParticleSet::particle_kind (/PartType0/ParticleKind in the run file).
enum ParticleKind : std::int32_t { fluid_particle = 0, wall_particle = 1 };

/// Whether a run file must hold a /PartType0 dataset.
enum class RunFilePresence {
  required,       // in every run file
  in_checkpoint,  // in checkpoints (a run file without it gets a default)
  optional,       // never required
};

/// Where a field is stored besides memory (FieldInfo::storage, a bit set).
enum FieldStorage : unsigned {
  in_memory_only = 0,
  in_frames = 1,      // may be written to VTU frames (Method::output_fields picks which)
  in_checkpoint = 2,  // a /Checkpoint dataset, so that a restart continues bit for bit
  released = 4,       // released where a run does not use it (size_optional_fields); stored only if sized
};

/// One row of the field table (ParticleSet::for_each_field): a per-particle field's names and where it is
/// stored. The VTU frames, the run-file reader and writer and the checkpoints all loop over this table.
struct FieldInfo {
  std::string_view name;      // the point-data name (VTU, ParaView) and the /Checkpoint dataset name
  std::string_view run_file;  // its /PartType0 dataset (SWIFT/Gadget names), "" if none
  unsigned storage = in_memory_only;
  RunFilePresence presence = RunFilePresence::optional;  // of the /PartType0 dataset
  std::string_view meaning;
  [[nodiscard]] constexpr bool frames() const { return (storage & in_frames) != 0; }
  [[nodiscard]] constexpr bool checkpoint() const { return (storage & in_checkpoint) != 0; }
  [[nodiscard]] constexpr bool optional() const { return (storage & released) != 0; }
};

template <int Dim>
struct ParticleSet {
  // --- state ---------------------------------------------------------------------------------
  std::vector<Vec<Dim>> position;
  std::vector<Vec<Dim>> velocity;
  std::vector<double> mass;
  std::vector<double> internal_energy;   // specific, u
  std::vector<double> smoothing_length;  // h (support radius H = gamma_K h)
  std::vector<double> pseudo_mass;       // Z (SPSPH); Y = m P / rho (DISPH); unused by SSPH
  std::vector<double> pseudo_density;    // y (SPSPH); integrated in the continuity variant
  std::vector<std::int64_t> particle_id;
  std::vector<std::int32_t> material_id;
  std::vector<std::int32_t> particle_kind;  // ParticleKind: fluid (0) or fixed wall (1)

  // --- time derivatives from the last force pass (needed by the next half kick) --------------
  std::vector<Vec<Dim>> acceleration;
  std::vector<double> internal_energy_rate;  // du/dt
  std::vector<double> pseudo_mass_rate;      // dZ/dt
  std::vector<double> pseudo_density_rate;   // dy/dt (integrated SPSPH variant only)

  // --- derived each step ---------------------------------------------------------------------
  std::vector<double> density;         // physical density rho
  std::vector<double> pressure;        // P from the equation of state
  std::vector<double> sound_speed;     // c
  std::vector<double> number_density;  // n_i = sum_j W(r_ij, h_i)
  std::vector<double> grad_h_term;     // psi_i of the general grad-h factor f_ij = 1 - psi_i / x_j
  std::vector<double> velocity_divergence;
  std::vector<double> velocity_curl;          // magnitude
  std::vector<double> balsara;                // Balsara (1995) switch in [0, 1]
  std::vector<double> signal_velocity;        // max_j v_sig,ij from the last force pass
  std::vector<double> diffusion_coefficient;  // max_j D_ij from the last force pass (SPSPH)
  std::vector<std::int32_t> neighbour_count;
  std::vector<std::int32_t> pressure_clamped;  // 1 where the EoS pressure was clamped this step
  std::vector<Vec<Dim>> wall_velocity;         // wall particles: velocity seen by the viscous term (*)

  // --- time-dependent viscosity switch (viscosity_switch = cullen_dehnen; in checkpoints) -----
  std::vector<double> viscosity_alpha;               // alpha_i, evolved each step (*)
  std::vector<double> previous_velocity_divergence;  // div v of the previous density pass (*)

  // --- individual time steps (time_steps = individual; integrators/individual_steps.hpp) -------
  std::vector<std::int32_t> time_bin;        // b: the step is the block's length / 2^b (*)
  std::vector<std::int64_t> step_begin;      // the step's ends in ticks of the block (2^52 per block) (*)
  std::vector<std::int64_t> step_end;        // (*)
  std::vector<Vec<Dim>> velocity_half;       // v + a dt/2 at the step's start: the drift's velocity (*)
  std::vector<double> internal_energy_half;  // u + du/dt dt/2 (*)
  std::vector<double> pseudo_mass_half;      // Z + dZ/dt dt/2 (*)
  std::vector<double> pseudo_density_half;   // y + dy/dt dt/2 (integrated variant) (*)
  // (*) and the Z and y rates: empty in runs that do not use them (size_optional_fields).

  [[nodiscard]] Index size() const { return static_cast<Index>(position.size()); }
  [[nodiscard]] bool is_wall(std::size_t k) const { return particle_kind[k] == wall_particle; }
  [[nodiscard]] bool has_walls() const {
    for (std::size_t k = 0; k < particle_kind.size(); ++k) {
      if (is_wall(k)) return true;
    }
    return false;
  }

  /// Calls f(info, field) for every per-particle array, in a fixed order: the field table (FieldInfo).
  template <class F>
  void for_each_field(F&& f) {
    visit_fields(*this, f);
  }
  template <class F>
  void for_each_field(F&& f) const {
    visit_fields(*this, f);
  }

  void resize(Index n) {
    for_each_field([n](const FieldInfo&, auto& field) {
      using Elem = typename std::decay_t<decltype(field)>::value_type;
      if constexpr (std::is_arithmetic_v<Elem>) {
        field.resize(static_cast<std::size_t>(n), Elem{0});
      } else {
        field.resize(static_cast<std::size_t>(n), Elem::Zero());
      }
    });
  }

  /// Sizes the optional fields a run uses (keeping their values) and empties the others, so that those
  /// cost no memory (up to 56 bytes per particle in 3D): wall_velocity without wall particles, the Z and y
  /// rates where the method does not integrate them, viscosity_alpha and previous_velocity_divergence
  /// without the time-dependent viscosity switch, the time bins and half-step values with a global step.
  /// Every reader and writer of them checks that they are sized.
  void size_optional_fields(bool uses_pseudo_mass_rate, bool uses_pseudo_density_rate,
                            bool uses_viscosity_alpha, bool individual_steps = false) {
    const auto n = position.size();
    const auto size_if = [n](bool used, auto& field) {
      using Field = std::decay_t<decltype(field)>;
      if (!used) {
        Field().swap(field);
      } else if constexpr (std::is_arithmetic_v<typename Field::value_type>) {
        field.resize(n, 0.0);
      } else {
        field.resize(n, Field::value_type::Zero());
      }
    };
    size_if(has_walls(), wall_velocity);
    size_if(uses_pseudo_mass_rate, pseudo_mass_rate);
    size_if(uses_pseudo_density_rate, pseudo_density_rate);
    size_if(uses_viscosity_alpha, viscosity_alpha);
    size_if(uses_viscosity_alpha, previous_velocity_divergence);
    size_if(individual_steps, time_bin);
    size_if(individual_steps, step_begin);
    size_if(individual_steps, step_end);
    size_if(individual_steps, velocity_half);
    size_if(individual_steps, internal_energy_half);
    size_if(individual_steps && uses_pseudo_mass_rate, pseudo_mass_half);
    size_if(individual_steps && uses_pseudo_density_rate, pseudo_density_half);
  }

  /// Bytes of scratch that reorder needs: one of the widest field (a position or velocity vector).
  [[nodiscard]] static std::size_t reorder_scratch_bytes(Index n) {
    return static_cast<std::size_t>(n) * sizeof(Vec<Dim>);
  }

  /// Puts particle order[k] at index k in every field (order is a permutation of 0..N-1); nothing to do
  /// when it is the identity (particles that stayed in their cells). Each field is gathered into
  /// `scratch` (at least reorder_scratch_bytes) and copied back, so that the sort allocates nothing: a
  /// fresh array per field would be a fresh mapping above glibc's mmap threshold, faulted in page by page
  /// at every sort.
  void reorder(const std::vector<Index>& order, std::span<std::byte> scratch) {
    const auto n = static_cast<std::int64_t>(order.size());
    bool identity = true;
    for (std::int64_t k = 0; k < n && identity; ++k) identity = order[static_cast<std::size_t>(k)] == k;
    if (identity) return;
    if (scratch.size() < reorder_scratch_bytes(n)) {
      throw std::logic_error("ParticleSet::reorder: scratch smaller than reorder_scratch_bytes");
    }
    for_each_field([&order, n, scratch](const FieldInfo&, auto& field) {
      if (field.empty()) return;  // a released field
      // The field as an array of scalars, `width` per particle (a vector's components are contiguous).
      using Elem = typename std::decay_t<decltype(field)>::value_type;
      constexpr std::size_t width = std::is_arithmetic_v<Elem> ? 1 : static_cast<std::size_t>(Dim);
      auto* scalars = [&field] {
        if constexpr (std::is_arithmetic_v<Elem>) {
          return field.data();
        } else {
          static_assert(sizeof(Elem) == Dim * sizeof(double));
          return field.front().data();
        }
      }();
      using Scalar = std::remove_pointer_t<decltype(scalars)>;
      constexpr std::size_t bytes = width * sizeof(Scalar);
      std::byte* gathered = scratch.data();
#ifdef _OPENMP  // the I/O library includes this header without OpenMP
#pragma omp parallel for schedule(static)
#endif
      for (std::int64_t k = 0; k < n; ++k) {
        std::memcpy(gathered + static_cast<std::size_t>(k) * bytes,
                    scalars + static_cast<std::size_t>(order[static_cast<std::size_t>(k)]) * width, bytes);
      }
      std::memcpy(scalars, gathered, field.size() * bytes);
    });
  }

 private:
  template <class Self, class F>
  static void visit_fields(Self& s, F& f) {
    using P = RunFilePresence;
    // {point-data and /Checkpoint name, /PartType0 dataset, storage, /PartType0 presence, meaning}, member
    f(FieldInfo{"position", "Coordinates", in_memory_only, P::required, "x"}, s.position);
    f(FieldInfo{"velocity", "Velocities", in_frames, P::in_checkpoint, "v"}, s.velocity);
    f(FieldInfo{"mass", "Masses", in_frames, P::required, "m"}, s.mass);
    f(FieldInfo{"internal_energy", "InternalEnergy", in_frames, P::required, "u"}, s.internal_energy);
    f(FieldInfo{"smoothing_length", "SmoothingLength", in_frames, P::in_checkpoint,
                "h; support H = gamma_K h"},
      s.smoothing_length);
    f(FieldInfo{"pseudo_mass", "PseudoMass", in_frames, P::in_checkpoint, "Z (SPSPH); Y = m P / rho (DISPH)"},
      s.pseudo_mass);
    f(FieldInfo{"pseudo_density", "", in_frames | in_checkpoint, P::optional, "y = sum_j x_j W_ij"},
      s.pseudo_density);
    f(FieldInfo{"particle_id", "ParticleIDs", in_frames, P::in_checkpoint, "unique id"}, s.particle_id);
    f(FieldInfo{"material_id", "MaterialIDs", in_frames, P::in_checkpoint, "index in /Materials"},
      s.material_id);
    f(FieldInfo{"particle_kind", "ParticleKind", in_frames, P::optional, "0 fluid, 1 wall"}, s.particle_kind);
    f(FieldInfo{"acceleration", "", in_checkpoint, P::optional, "dv/dt"}, s.acceleration);
    f(FieldInfo{"internal_energy_rate", "", in_checkpoint, P::optional, "du/dt"}, s.internal_energy_rate);
    f(FieldInfo{"pseudo_mass_rate", "", in_checkpoint | released, P::optional, "dZ/dt"}, s.pseudo_mass_rate);
    f(FieldInfo{"pseudo_density_rate", "", in_checkpoint | released, P::optional, "dy/dt"},
      s.pseudo_density_rate);
    f(FieldInfo{"density", "Density", in_frames | in_checkpoint, P::optional, "rho = m y / x"}, s.density);
    f(FieldInfo{"pressure", "", in_frames | in_checkpoint, P::optional, "P from the EoS"}, s.pressure);
    f(FieldInfo{"sound_speed", "", in_frames | in_checkpoint, P::optional, "c from the EoS"}, s.sound_speed);
    f(FieldInfo{"number_density", "", in_checkpoint, P::optional, "n = sum_j W_ij"}, s.number_density);
    f(FieldInfo{"grad_h_term", "", in_checkpoint, P::optional, "psi of f_ij = 1 - psi_i / x_j"},
      s.grad_h_term);
    f(FieldInfo{"velocity_divergence", "", in_checkpoint, P::optional, "div v"}, s.velocity_divergence);
    f(FieldInfo{"velocity_curl", "", in_checkpoint, P::optional, "|curl v|"}, s.velocity_curl);
    f(FieldInfo{"balsara", "", in_checkpoint, P::optional, "Balsara switch B_i"}, s.balsara);
    f(FieldInfo{"signal_velocity", "", in_checkpoint, P::optional, "max_j v_sig,ij"}, s.signal_velocity);
    f(FieldInfo{"diffusion_coefficient", "", in_checkpoint, P::optional, "max_j D_ij"},
      s.diffusion_coefficient);
    f(FieldInfo{"neighbour_count", "", in_frames | in_checkpoint, P::optional, "neighbours in the support"},
      s.neighbour_count);
    f(FieldInfo{"pressure_clamped", "", in_checkpoint, P::optional, "1: P clamped this step"},
      s.pressure_clamped);
    f(FieldInfo{"wall_velocity", "", in_checkpoint | released, P::optional, "walls: v seen by viscosity"},
      s.wall_velocity);
    f(FieldInfo{"viscosity_alpha", "", in_checkpoint | released, P::optional, "alpha_i (cullen_dehnen)"},
      s.viscosity_alpha);
    f(FieldInfo{"previous_velocity_divergence", "", in_checkpoint | released, P::optional,
                "div v, previous pass"},
      s.previous_velocity_divergence);
    f(FieldInfo{"time_bin", "", in_frames | in_checkpoint | released, P::optional,
                "individual steps: the block's length / 2^b"},
      s.time_bin);
    f(FieldInfo{"step_begin", "", in_checkpoint | released, P::optional, "step start, ticks of the block"},
      s.step_begin);
    f(FieldInfo{"step_end", "", in_checkpoint | released, P::optional, "step end, ticks of the block"},
      s.step_end);
    f(FieldInfo{"velocity_half", "", in_checkpoint | released, P::optional, "v + a dt/2"}, s.velocity_half);
    f(FieldInfo{"internal_energy_half", "", in_checkpoint | released, P::optional, "u + du/dt dt/2"},
      s.internal_energy_half);
    f(FieldInfo{"pseudo_mass_half", "", in_checkpoint | released, P::optional, "Z + dZ/dt dt/2"},
      s.pseudo_mass_half);
    f(FieldInfo{"pseudo_density_half", "", in_checkpoint | released, P::optional, "y + dy/dt dt/2"},
      s.pseudo_density_half);
  }
};

}  // namespace spsph
