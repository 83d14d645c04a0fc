// A small hydrostatic water column in a walled tank (fluid and fixed wall particles), for wall tests.
#pragma once

#include <cmath>

#include "core/box.hpp"
#include "core/config.hpp"
#include "core/particles.hpp"

namespace spsph::testing_support {

struct Column {
  int nx = 10;           // fluid particles across
  int ny = 20;           // fluid particles up
  int layers = 3;        // wall layers (cover the kernel support 2.3 dx at eta = 1.2348)
  double dx = 0.01;      // lattice spacing [m]
  double rho0 = 1000.0;  // [kg/m^3]
  double g = 9.81;       // [m/s^2], along -y
  double eta = 1.2348;
  [[nodiscard]] double width() const { return nx * dx; }
  [[nodiscard]] double height() const { return ny * dx; }
  /// Tait c0 = sqrt(200 g H) (docs/method.md, reference values)
  [[nodiscard]] double c0() const { return std::sqrt(200.0 * g * height()); }
  [[nodiscard]] double stiffness() const { return rho0 * c0() * c0() / 7.0; }

  [[nodiscard]] Material water() const {
    Material m;
    m.name = "water";
    m.eos = "tait";
    m.parameters = {{"rho0", rho0}, {"c0", c0()}, {"gamma", 7.0}};
    return m;
  }

  /// Open box with the walls inside and headroom above the fluid.
  [[nodiscard]] Box<2> box() const {
    Box<2> b;
    b.lower = Vec<2>(-(layers + 1) * dx, -(layers + 1) * dx);
    b.size = Vec<2>(width() + 2.0 * (layers + 1) * dx, 2.0 * height() + (layers + 1) * dx);
    return b;
  }

  /// Fluid at the hydrostatic Tait density rho(P = rho0 g (H - y)) (mass rho dx^2), then walls at rho0:
  /// the floor under the whole tank and the side walls up to twice the fluid height.
  [[nodiscard]] ParticleSet<2> particles() const {
    ParticleSet<2> p;
    std::vector<Vec<2>> fluid;
    std::vector<Vec<2>> wall;
    for (int i = -layers; i < nx + layers; ++i) {
      for (int j = -layers; j < 2 * ny; ++j) {
        const Vec<2> r((i + 0.5) * dx, (j + 0.5) * dx);
        const bool inside = i >= 0 && i < nx && j >= 0;
        if (inside && j < ny) fluid.push_back(r);
        if (!inside) wall.push_back(r);
      }
    }
    p.resize(static_cast<Index>(fluid.size() + wall.size()));
    const double cell = dx * dx;
    for (std::size_t k = 0; k < fluid.size() + wall.size(); ++k) {
      const bool is_wall = k >= fluid.size();
      const Vec<2> r = is_wall ? wall[k - fluid.size()] : fluid[k];
      double rho = rho0;
      if (!is_wall) rho = rho0 * std::pow(rho0 * g * (height() - r[1]) / stiffness() + 1.0, 1.0 / 7.0);
      p.position[k] = r;
      p.mass[k] = rho * cell;
      p.density[k] = rho;
      p.pseudo_density[k] = rho;
      p.pseudo_mass[k] = cell;
      p.internal_energy[k] = 0.0;
      p.smoothing_length[k] = eta * dx;
      p.particle_id[k] = static_cast<std::int64_t>(k);
      p.particle_kind[k] = is_wall ? wall_particle : fluid_particle;
    }
    return p;
  }

  [[nodiscard]] RunConfig config(const std::string& slip) const {
    RunConfig c;
    c.materials = {water()};
    c.gravity_y = -g;
    c.viscosity_alpha = 0.1;
    c.wall_slip = slip;
    c.method = "wcsph";
    c.kernel = "wendland_c2";
    return c;
  }
};

}  // namespace spsph::testing_support
