// Standard SPH in density-energy form with grad-h terms.
#pragma once

#include <string_view>

#include "methods/general_volume.hpp"
#include "methods/output_fields.hpp"
#include "physics/viscosity.hpp"

namespace spsph {

struct Ssph {
  static constexpr std::string_view name = "ssph";
  static constexpr std::string_view description = "standard SPH, density-energy with grad-h (Price 2012)";
  static constexpr bool evolves_pseudo_mass = false;
  static constexpr bool integrates_pseudo_density = false;

  static std::vector<std::string_view> output_fields() { return common_output_fields(); }

  /// x_i = m_i: rho_i = sum_j m_j W(r_ij, h_i)  (Price 2012, J. Comput. Phys. 231, 759, eq. 43)
  template <int Dim>
  static double volume_weight(const ParticleSet<Dim>& p, Index i, const EosTable& /*eos*/) {
    return p.mass[static_cast<std::size_t>(i)];
  }

  /// Pressure force with grad-h terms (Price 2012, eqs. 44-45, via the general form) plus viscosity.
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
