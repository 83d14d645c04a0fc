// Density-independent SPH (pressure-energy) with grad-h terms, and its general-EoS form.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string_view>

#include "methods/method.hpp"

namespace spsph {

/// The pair terms are MethodBase's (the general volume element with x = (gamma-1) m u or Y).
struct Disph : MethodBase<Disph> {
  static constexpr std::string_view name = "disph";
  static constexpr std::string_view description =
      "density-independent SPH, pressure-energy (Saitoh & Makino 2013)";
  /// DISPH requires P > 0: a non-positive EoS pressure is clamped to pressure_floor and counted. With a
  /// non-ideal EoS its volume weight is Y = m P / rho, which wall particles take from their extrapolated
  /// pressure (physics/walls.hpp).
  /// Its reported density, which the viscosity's rho_ij reads, is for an ideal gas the mass density
  /// sum_j m_j W_ij (h_i), not m P_bar / ((gamma - 1) m u) (docs/method.md "DISPH on the Sedov blast").
  static constexpr MethodTraits traits{
      .clamps_pressure = true, .volume_weight_from_pressure = true, .mass_density_of_ideal_gas = true};

  /// Ideal gas: x_i = (gamma-1) m_i u_i, so y_i = P_i = sum_j (gamma-1) m_j u_j W(r_ij, h_i)
  /// (Saitoh & Makino 2013, ApJ 768, 44). Other EoS: x_i = Y_i = m_i P_i / rho_i from the last evaluation
  /// (general-EoS DISPH as in OpenSPH's DensityIndependentSolver; docs/method.md "The general volume
  /// element"), kept in pseudo_mass.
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

  /// The clamp, then (other EoS) Y_i = m_i P_i / rho_i of a fluid particle for the next pass's volume weight.
  /// Wall particles keep their Y: their state comes from the fluid (physics/walls.hpp), and one out of the
  /// fluid's reach would otherwise feed its own clamped pressure back into Y and rho without bound.
  template <int Dim>
  static double density_end(ParticleSet<Dim>& p, std::size_t k, const EosTable& eos, double rho,
                            double pressure, double sound_speed) {
    pressure = MethodBase::density_end(p, k, eos, rho, pressure, sound_speed);
    if (!eos.is_ideal_gas(p.material_id[k]) && !p.is_wall(k)) p.pseudo_mass[k] = p.mass[k] * pressure / rho;
    return pressure;
  }
};

}  // namespace spsph
