// SPH with smoothed pseudo-density (Yamamoto, seed note; Yamamoto, Saitoh & Makino 2015, PASJ 67, 37).
#pragma once

#include <algorithm>
#include <cstddef>
#include <string_view>

#include "core/method_parameters.hpp"
#include "methods/method.hpp"
#include "physics/diffusion.hpp"

namespace spsph {

struct Spsph : MethodBase<Spsph> {
  static constexpr std::string_view name = "spsph";
  static constexpr std::string_view description =
      "SPH with smoothed pseudo-density (pseudo-mass Z, y = sum Z W)";

  /// Z always; y only in the integrated variant (else it is summed, seed eq. 9).
  static IntegratedFields integrated_fields(const MethodParameters& parameters) {
    return {true, parameters.spsph_variant == SpsphVariant::integrated};
  }

  /// Where the run file has no PseudoMass, Z from a kernel sum (pseudo_mass_start), so that y = sum Z W ~ 1:
  /// the number-density volume Z_i = 1 / n_i, n_i = sum_j W(r_ij, h_i) (Hu & Adams 2006, J. Comput. Phys.
  /// 213, 844), which does not see the masses, so y ~ 1 on any lattice, across a mass jump included; or Z_i =
  /// m_i / rho_i from a mass-weighted density estimate (docs/method.md "The choices"). Then the masses are
  /// calibrated (mass_calibration) against SPSPH's own summed density m y / Z, and the integrated y starts
  /// from its summed value (seed: y = 1 on the lattice).
  template <class RunStart>
  static void start(RunStart& run) {
    auto& p = run.particles();
    if (!run.has_pseudo_mass()) {
      const auto from = choice_value("pseudo_mass_start", pseudo_mass_starts, run.config().pseudo_mass_start);
      run.estimate_density_with_mass_weights();
      for (std::size_t k = 0; k < p.position.size(); ++k) {
        p.pseudo_mass[k] =
            from == PseudoMassStart::number_density ? 1.0 / p.number_density[k] : p.mass[k] / p.density[k];
      }
    }
    run.calibrate_masses(RunStart::SummedDensity::own);
    if (integrated_fields(run.parameters()).pseudo_density) {
      RunConfig summed = run.config();
      summed.spsph_variant = "summed";
      run.density_pass(summed);
    }
  }

  static std::vector<std::string_view> output_fields() {
    auto fields = common_output_fields();
    fields.push_back("pseudo_density");
    fields.push_back("pseudo_mass");
    return fields;
  }

  /// x_i = Z_i: dV_i = Z_i / y_i, y_i = sum_j Z_j W(r_ij, h_i)   (seed eqs. 5 and 9)
  template <int Dim>
  static double volume_weight(const ParticleSet<Dim>& p, Index i, const EosTable& /*eos*/) {
    return p.pseudo_mass[static_cast<std::size_t>(i)];
  }

  /// Seed eq. (10) with grad-h terms and its energy equation and viscosity (MethodBase's pair terms), and the
  /// y-diffusion carried by Z:
  ///   dZ_i/dt = +D (Z_i/y_i) (lap y)_i   (seed eq. 8, its sign corrected: docs/method.md "Errata";
  ///   printed_sign: -D) dy_i/dt = -y_i (div v)_i + D (lap y)_i   (seed eq. 6, starred; integrated variant
  ///   only)
  template <int Dim>
  [[gnu::always_inline]] static void force_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                ForceAcc<Dim>& acc) {
    MethodBase::force_pair(view, g, acc);
    pseudo_density_pair(view, g, acc);
  }

  /// force_pair for i and for j at once (the symmetric force pass).
  template <int Dim>
  [[gnu::always_inline]] static void force_pair_symmetric(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                          ForceAcc<Dim>& acc_i, ForceAcc<Dim>& acc_j) {
    MethodBase::force_pair_symmetric(view, g, acc_i, acc_j);
    pseudo_density_pair(view, g, acc_i);
    pseudo_density_pair(view, mirrored(g), acc_j);
  }

 private:
  /// The rates of y (integrated variant) and Z of one pair, and the diffusion coefficient.
  template <int Dim>
  [[gnu::always_inline]] static void pseudo_density_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                         ForceAcc<Dim>& acc) {
    const auto& prm = view.parameters;
    const bool integrated = prm.spsph_variant == SpsphVariant::integrated;
    if (integrated) acc.pseudo_density_rate += general_volume::continuity_pair(view, g);
    if (prm.diffusion_alpha <= 0.0) return;
    const auto& p = view.particles;
    const auto i = static_cast<std::size_t>(g.i);
    const auto j = static_cast<std::size_t>(g.j);
    const double d_ij = diffusion::coefficient(prm.diffusion_alpha, p.smoothing_length[i],
                                               p.smoothing_length[j], p.sound_speed[i], p.sound_speed[j]);
    const double sign = prm.spsph_variant == SpsphVariant::printed_sign ? -1.0 : 1.0;
    const double lap_term = sign * diffusion::laplacian_pair(view, g, d_ij);
    acc.pseudo_mass_rate += (p.pseudo_mass[i] / p.pseudo_density[i]) * lap_term;
    if (integrated) acc.pseudo_density_rate += lap_term;
    acc.diffusion_coefficient = std::max(acc.diffusion_coefficient, d_ij);
  }
};

}  // namespace spsph
