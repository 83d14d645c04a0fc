// The start of a liquid run with a summed density: the masses of each barotropic (Tait) material are scaled
// by one factor, so that the kernel sum reproduces the run file's density in the material's bulk.
//
// A kernel sum over a lattice is not exactly the lattice's density: with the Wendland C2 kernel at eta =
// 1.2348 in 2D, sum_j V W_ij = 1.0206 on the square lattice (M4: 1.0019), and the h iteration moves it
// again. Through Tait's P = B [(rho/rho0)^gamma - 1] that is a pressure of gamma 0.02 B, four times the
// hydrostatic pressure at the bottom of the dam break's column, against an atmosphere at rest. Gases, with P
// proportional to rho, shift only by the same fraction, and their scenes are defined by their masses: they
// are calibrated only on request (mass_calibration = all: a gas atmosphere against a calibrated liquid, whose
// pressures must match at the surface). One factor per material, not one per particle, keeps the deficit of a
// truncated kernel at a free surface in vacuum, which is what the methods are compared on.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "core/particles.hpp"
#include "eos/eos.hpp"

namespace spsph::liquid_start {

/// f_m = median over the fluid particles of material m of rho_target,i / rho_summed,i, for the barotropic
/// materials (every material: all of them); 1 for the others and where no fluid particle has one. target: the
/// run file's density; summed: the method's.
template <int Dim>
std::vector<double> mass_factors(const ParticleSet<Dim>& p, const std::vector<double>& target,
                                 const std::vector<double>& summed, const EosTable& eos,
                                 bool every_material) {
  std::vector<double> factors(eos.size(), 1.0);
  for (std::size_t m = 0; m < eos.size(); ++m) {
    if (!every_material && !eos.is_barotropic(static_cast<int>(m))) continue;
    std::vector<double> ratios;
    for (std::size_t k = 0; k < p.mass.size(); ++k) {
      if (p.is_wall(k) || p.material_id[k] != static_cast<int>(m)) continue;
      if (summed[k] > 0.0 && std::isfinite(summed[k])) ratios.push_back(target[k] / summed[k]);
    }
    if (ratios.empty()) continue;
    const auto middle = ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2);
    std::nth_element(ratios.begin(), middle, ratios.end());
    factors[m] = *middle;
  }
  return factors;
}

/// m_i <- f_(material of i) m_i for every particle, walls included (they share their liquid's material).
template <int Dim>
void scale_masses(ParticleSet<Dim>& p, const std::vector<double>& factors) {
  for (std::size_t k = 0; k < p.mass.size(); ++k)
    p.mass[k] *= factors[static_cast<std::size_t>(p.material_id[k])];
}

}  // namespace spsph::liquid_start
