// Density-independent SPH (pressure-energy) with grad-h terms, and its general-EoS form.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string_view>

#include "methods/method.hpp"

namespace spsph {

/// The pair terms are MethodBase's (the general volume element with x = (gamma-1) m u or Y), plus, with a
/// non-ideal EoS, the rate of the integrated Y.
struct Disph : MethodBase<Disph> {
  static constexpr std::string_view name = "disph";
  static constexpr std::string_view description =
      "density-independent SPH, pressure-energy (Saitoh & Makino 2013)";
  /// DISPH requires P > 0: a non-positive EoS pressure is clamped to pressure_floor and counted. With a
  /// non-ideal EoS its volume weight is Y = m P / rho, integrated in time (pressure_weight_rate); wall
  /// particles take theirs from their extrapolated pressure (physics/walls.hpp).
  /// Its reported density, which the viscosity's rho_ij reads, is for an ideal gas the mass density
  /// sum_j m_j W_ij (h_i), not m P_bar / ((gamma - 1) m u) (docs/method.md "The general volume element").
  static constexpr MethodTraits traits{
      .clamps_pressure = true, .volume_weight_from_pressure = true, .mass_density_of_ideal_gas = true};

  /// Y (in pseudo_mass) is integrated where a material is not an ideal gas; nothing where all are.
  static IntegratedFields integrated_fields(const MethodParameters& parameters) {
    return {!parameters.non_ideal_material.empty(), false};
  }

  /// Ideal gas: x_i = (gamma-1) m_i u_i, so y_i = P_i = sum_j (gamma-1) m_j u_j W(r_ij, h_i)
  /// (Saitoh & Makino 2013, ApJ 768, 44). Other EoS: x_i = Y_i, kept in pseudo_mass and integrated
  /// (pressure_weight_rate) from Y_i = m_i P_i / rho_i at the start (docs/method.md "The general volume
  /// element").
  template <int Dim>
  static double volume_weight(const ParticleSet<Dim>& p, Index i, const EosTable& eos) {
    const auto k = static_cast<std::size_t>(i);
    if (eos.is_ideal_gas(p.material_id[k])) {
      return (eos.ideal_gamma(p.material_id[k]) - 1.0) * p.mass[k] * p.internal_energy[k];
    }
    return p.pseudo_mass[k];
  }

  /// The floor: a tiny fraction of the bulk modulus, P_floor = 1e-8 rho c^2.
  static double pressure_floor(double rho, double sound_speed) {
    return 1e-8 * rho * sound_speed * sound_speed;
  }

  /// dY/dt = -m (c^2 - P / rho) div v: Y = m P / rho with dP/dt = c^2 drho/dt and drho/dt = -rho div v (the
  /// weight evolved with the flow, as Hopkins 2013, MNRAS 428, 2840, evolves his pressure-entropy weights).
  /// Adiabatic: dissipative heating of a u-dependent EoS does not reach Y. Stable only where rho c^2 <~ 2 P
  /// (docs/free_surfaces.md "DISPH with a liquid"): a particle's own expansion then lowers its Y faster than
  /// its neighbours' sum y, and rho = m y / Y rises.
  static double pressure_weight_rate(double mass, double rho, double pressure, double sound_speed,
                                     double velocity_divergence) {
    return -mass * (sound_speed * sound_speed - pressure / rho) * velocity_divergence;
  }

  /// The masses are calibrated (mass_calibration) against the mass-weighted density, the one Y would start
  /// from without the run file's. General-EoS DISPH then starts from Y_i = m_i max(P_i, P_floor) / rho_i with
  /// the run file's density, else (SWIFT's files) the mass-weighted one: at a contact of two materials the
  /// mass-weighted sum mixes them (a liquid beside a 1000x lighter gas sums to about half its density, which
  /// Tait's P turns into P < 0).
  template <class RunStart>
  static void start(RunStart& run) {
    run.calibrate_masses(RunStart::SummedDensity::mass_weighted);
    if (run.eos().all_ideal_gas()) return;
    auto& p = run.particles();
    if (run.has_density()) {
      p.density = run.file_density();
    } else {
      run.estimate_density_with_mass_weights();
    }
    for (std::size_t k = 0; k < p.position.size(); ++k) {
      const double rho = p.density[k];
      const double pressure = run.eos().pressure(p.material_id[k], rho, p.internal_energy[k]);
      const double sound_speed = run.eos().sound_speed(p.material_id[k], rho, p.internal_energy[k]);
      p.pseudo_mass[k] = p.mass[k] * std::max(pressure, pressure_floor(rho, sound_speed)) / rho;
    }
  }

  /// MethodBase's pair terms, and with a non-ideal EoS the rate of Y.
  template <int Dim>
  [[gnu::always_inline]] static void force_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                ForceAcc<Dim>& acc) {
    MethodBase::force_pair(view, g, acc);
    pressure_weight_pair(view, g, acc);
  }

  /// force_pair for i and for j at once (the symmetric force pass).
  template <int Dim>
  [[gnu::always_inline]] static void force_pair_symmetric(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                          ForceAcc<Dim>& acc_i, ForceAcc<Dim>& acc_j) {
    MethodBase::force_pair_symmetric(view, g, acc_i, acc_j);
    pressure_weight_pair(view, g, acc_i);
    pressure_weight_pair(view, mirrored(g), acc_j);
  }

 private:
  /// One pair's share of dY_i/dt for a non-ideal particle i: pressure_weight_rate with the pair term of
  /// (div v)_i = -(1/y_i) sum_j x_j f_ij v_ij . grad_i W(h_i), the divergence of the energy equation (Hopkins
  /// 2013, general x, with its grad-h factor f_ij), so that for an ideal gas Y = m P / rho follows
  /// (gamma-1) m u exactly where no dissipation heats it.
  template <int Dim>
  [[gnu::always_inline]] static void pressure_weight_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                          ForceAcc<Dim>& acc) {
    const auto& non_ideal = view.parameters.non_ideal_material;
    if (non_ideal.empty()) return;
    const auto& p = view.particles;
    const auto i = static_cast<std::size_t>(g.i);
    if (non_ideal[static_cast<std::size_t>(p.material_id[i])] == 0) return;
    const auto j = static_cast<std::size_t>(g.j);
    const double f_ij =
        view.parameters.grad_h ? 1.0 - p.grad_h_term[i] * view.factors[j].inverse_volume_weight : 1.0;
    const double divergence_term = -f_ij * general_volume::continuity_pair(view, g) / p.pseudo_density[i];
    acc.pseudo_mass_rate +=
        pressure_weight_rate(p.mass[i], p.density[i], p.pressure[i], p.sound_speed[i], divergence_term);
  }
};

}  // namespace spsph
