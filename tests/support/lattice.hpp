// Small particle sets for tests: periodic lattices with optional seeded jitter.
#pragma once

#include <cmath>
#include <random>

#include "core/box.hpp"
#include "core/particles.hpp"

namespace spsph::testing_support {

/// n^Dim particles on a square/cubic lattice in the periodic unit box [0, 1)^Dim, displaced by
/// jitter * spacing * U(-1, 1) per axis; density rho, internal energy u, Z = cell volume, h = eta dx.
template <int Dim>
ParticleSet<Dim> lattice(int n, double rho, double u, double jitter = 0.0, unsigned seed = 1,
                         double eta = 1.2348) {
  ParticleSet<Dim> p;
  Index total = 1;
  for (int a = 0; a < Dim; ++a) total *= n;
  p.resize(total);
  const double dx = 1.0 / n;
  const double cell_volume = std::pow(dx, Dim);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (Index k = 0; k < total; ++k) {
    Index rest = k;
    auto s = static_cast<std::size_t>(k);
    for (int a = 0; a < Dim; ++a) {
      const Index c = rest % n;
      rest /= n;
      double x = (static_cast<double>(c) + 0.5) * dx + jitter * dx * uniform(rng);
      x -= std::floor(x);
      p.position[s][a] = x;
    }
    p.mass[s] = rho * cell_volume;
    p.internal_energy[s] = u;
    p.smoothing_length[s] = eta * dx;
    p.pseudo_mass[s] = cell_volume;
    p.particle_id[s] = k;
  }
  return p;
}

template <int Dim>
Box<Dim> periodic_unit_box() {
  Box<Dim> box;
  box.lower.setZero();
  box.size.setOnes();
  box.periodic.fill(true);
  return box;
}

}  // namespace spsph::testing_support
