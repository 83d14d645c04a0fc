// The method contract: what a method declares (name, description, traits) and the hooks the drivers call.
// A method is `struct M : MethodBase<M>` in src/methods/<name>/ plus one entry of the registry
// (methods/registry.hpp); MethodBase gives every hook a default, so a method writes only where it differs.
// The drivers (core/, integrators/, app/) call these hooks and read the traits by value; they probe nothing.
#pragma once

#include <concepts>
#include <cstddef>
#include <string_view>
#include <vector>

#include "core/particles.hpp"
#include "eos/eos.hpp"
#include "methods/general_volume.hpp"
#include "methods/pair.hpp"
#include "physics/viscosity.hpp"

namespace spsph {

/// What a method is, read by value (a trait set to false is off).
struct MethodTraits {
  bool density_by_continuity = false;   // y = rho is integrated from the run file's density, never summed
  bool clamps_pressure = false;         // P is floored at Method::pressure_floor(rho, c), counted per step
  bool fixed_smoothing_length = false;  // h keeps its initial value (no iteration, no prediction)
  bool volume_weight_from_pressure = false;  // non-ideal EoS: x = Y = m P / rho in pseudo_mass, walls' too
  bool mass_density_of_ideal_gas =
      false;  // ideal gas: the density (output, viscosity) is sum_j m_j W_ij(h_i)
};

/// The per-particle fields a method integrates in time besides position, velocity and internal energy.
struct IntegratedFields {
  bool pseudo_mass = false;     // Z, from dZ/dt of the force pass
  bool pseudo_density = false;  // y, from dy/dt of the force pass (else y is summed in the density pass)
};

/// Point-data names every method writes (the same in VTU, HDF5 and ParaView states; core/particles.hpp).
inline std::vector<std::string_view> common_output_fields() {
  return {"density",          "pressure",    "internal_energy", "velocity",    "mass",
          "smoothing_length", "material_id", "particle_id",     "sound_speed", "neighbour_count"};
}

/// The hooks with their defaults: standard SPH in the general volume element dV_i = x_i / y_i (Hopkins 2013,
/// MNRAS 428, 2840) with x_i = m_i, artificial viscosity, nothing to start and nothing integrated beyond
/// x, v and u.
template <class Method>
struct MethodBase {
  static constexpr MethodTraits traits{};

  /// x_i of dV_i = x_i / y_i; the default x_i = m_i gives rho_i = y_i = sum_j m_j W(r_ij, h_i)
  /// (Price 2012, J. Comput. Phys. 231, 759, eq. 43).
  template <int Dim>
  static double volume_weight(const ParticleSet<Dim>& p, Index i, const EosTable& /*eos*/) {
    return p.mass[static_cast<std::size_t>(i)];
  }

  /// The pair terms of one pair for i alone: the general-volume pressure force and its energy equation
  /// (Hopkins 2013, general x; Price 2012, eqs. 44-45 for x = m) plus artificial viscosity (Monaghan 1997).
  template <int Dim>
  [[gnu::always_inline]] static void force_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                ForceAcc<Dim>& acc) {
    general_volume::pressure_pair(view, g, acc);
    viscosity::viscosity_pair(view, g, acc);
  }

  /// The same pair for i and for j at once (the symmetric force pass), sharing the terms common to both.
  /// j's terms must be bit for bit those of force_pair(mirrored(g)) (tests/core/test_hydro.cpp): a
  /// method that overrides force_pair overrides this too, if need be with force_pair_from_each_side.
  template <int Dim>
  [[gnu::always_inline]] static void force_pair_symmetric(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                          ForceAcc<Dim>& acc_i, ForceAcc<Dim>& acc_j) {
    general_volume::pressure_pair_symmetric(view, g, acc_i, acc_j);
    viscosity::viscosity_pair_symmetric(view, g, acc_i, acc_j);
  }

  /// force_pair_symmetric as Method::force_pair from each side.
  template <int Dim>
  static void force_pair_from_each_side(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                        ForceAcc<Dim>& acc_i, ForceAcc<Dim>& acc_j) {
    Method::force_pair(view, g, acc_i);
    Method::force_pair(view, mirrored(g), acc_j);
  }

  /// Start-up of a fresh run, after h is set and before the first density pass: the fields the method
  /// needs that the run file may lack (RunStart in core/run_start.hpp is what `run` offers). Default: the
  /// masses calibrated against the method's own summed density (mass_calibration), nothing else.
  template <class RunStart>
  static void start(RunStart& run) {
    run.calibrate_masses(RunStart::SummedDensity::own);
  }

  /// The end of the density pass for particle k, after rho_k and the EoS's P_k and c_k: returns the P_k to
  /// use and may set the method's own fields of particle k (only this step writes particle k). Default: P_k
  /// unchanged, or with traits.clamps_pressure floored at Method::pressure_floor(rho_k, c_k) and counted in
  /// pressure_clamped.
  template <int Dim>
  static double density_end(ParticleSet<Dim>& p, std::size_t k, const EosTable& /*eos*/, double rho,
                            double pressure, double sound_speed) {
    if constexpr (Method::traits.clamps_pressure) {
      const double floor = Method::pressure_floor(rho, sound_speed);
      if (!(pressure > floor)) {
        pressure = floor;
        p.pressure_clamped[k] = 1;
      }
    }
    return pressure;
  }

  /// What the integrator integrates besides x, v and u. Default: y where traits.density_by_continuity.
  static IntegratedFields integrated_fields(const MethodParameters& /*parameters*/) {
    return {false, Method::traits.density_by_continuity};
  }

  /// The point-data names the method writes to frames (core/particles.hpp's field table).
  static std::vector<std::string_view> output_fields() { return common_output_fields(); }
};

/// A method as the drivers use it: a name, a description, traits by value and the hooks of MethodBase.
template <class M>
concept SphMethod = std::derived_from<M, MethodBase<M>> &&
    requires(const ParticleSet<2>& particles, ParticleSet<2>& writable, const EosTable& eos,
             const ForceView<2>& view, const PairGeom<2>& g, ForceAcc<2>& acc,
             const MethodParameters& parameters) {
  { M::name } -> std::convertible_to<std::string_view>;
  { M::description } -> std::convertible_to<std::string_view>;
  { M::traits } -> std::convertible_to<MethodTraits>;
  { M::template volume_weight<2>(particles, Index{0}, eos) } -> std::same_as<double>;
  M::template force_pair<2>(view, g, acc);
  M::template force_pair_symmetric<2>(view, g, acc, acc);
  { M::template density_end<2>(writable, std::size_t{0}, eos, 1.0, 1.0, 1.0) } -> std::same_as<double>;
  { M::integrated_fields(parameters) } -> std::same_as<IntegratedFields>;
  { M::output_fields() } -> std::same_as<std::vector<std::string_view>>;
};

}  // namespace spsph
