// Materials the tests build their runs from (the scene's [[material]] as the solver's config sees it).
#pragma once

#include <string>
#include <utility>

#include "core/config.hpp"

namespace spsph::testing_support {

/// Tait's liquid: P = B [(rho/rho0)^gamma - 1], B = rho0 c0^2 / gamma.
inline Material tait_material(std::string name, double rho0, double c0, double gamma = 7.0) {
  Material m;
  m.name = std::move(name);
  m.eos = "tait";
  m.parameters = {{"rho0", rho0}, {"c0", c0}, {"gamma", gamma}};
  return m;
}

/// An ideal gas, P = (gamma - 1) rho u.
inline Material ideal_gas_material(std::string name, double gamma) {
  Material m;
  m.name = std::move(name);
  m.eos = "ideal_gas";
  m.parameters = {{"gamma", gamma}};
  return m;
}

}  // namespace spsph::testing_support
