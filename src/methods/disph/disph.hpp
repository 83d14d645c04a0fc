// Density-independent SPH (pressure-energy) with grad-h terms, and its general-EoS form.
#pragma once

#include <string_view>

#include "methods/general_volume.hpp"
#include "methods/output_fields.hpp"
#include "physics/viscosity.hpp"

namespace spsph {

struct Disph {
  static constexpr std::string_view name = "disph";
  static constexpr std::string_view description =
      "density-independent SPH, pressure-energy (Saitoh & Makino 2013)";
  static constexpr bool evolves_pseudo_mass = false;
  static constexpr bool integrates_pseudo_density = false;

  static std::vector<std::string_view> output_fields() { return common_output_fields(); }

  /// Ideal gas: x_i = (gamma-1) m_i u_i, so y_i = P_i = sum_j (gamma-1) m_j u_j W(r_ij, h_i)
  /// (Saitoh & Makino 2013, ApJ 768, 44; REFERENCES.md). Other EoS: x_i = Y_i = m_i P_i / rho_i from the last
  /// evaluation (general-EoS DISPH as in OpenSPH's DensityIndependentSolver; REFERENCES.md), kept in
  /// pseudo_mass.
  template <int Dim>
  static double volume_weight(const ParticleSet<Dim>& p, Index i, const EosTable& eos) {
    const auto k = static_cast<std::size_t>(i);
    if (eos.is_ideal_gas(p.material_id[k])) {
      return (eos.ideal_gamma(p.material_id[k]) - 1.0) * p.mass[k] * p.internal_energy[k];
    }
    return p.pseudo_mass[k];
  }

  /// DISPH requires P > 0: a non-positive EoS pressure is clamped to this floor and counted.
  static constexpr bool clamps_pressure = true;
  /// The floor: a tiny fraction of the bulk modulus, P_floor = 1e-8 rho c^2.
  static double pressure_floor(double rho, double sound_speed) {
    return 1e-8 * rho * sound_speed * sound_speed;
  }

  template <int Dim>
  static void force_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g, ForceAcc<Dim>& acc) {
    general_volume::pressure_pair(view, g, acc);
    viscosity::viscosity_pair(view, g, acc);
  }

  /// force_pair for i and for j at once (the symmetric force pass).
  template <int Dim>
  static void force_pair_symmetric(const ForceView<Dim>& view, const PairGeom<Dim>& g, ForceAcc<Dim>& acc_i,
                                   ForceAcc<Dim>& acc_j) {
    general_volume::pressure_pair_symmetric(view, g, acc_i, acc_j);
    viscosity::viscosity_pair_symmetric(view, g, acc_i, acc_j);
  }
};

}  // namespace spsph
