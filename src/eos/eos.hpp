// Equations of state behind one interface: P(rho, u) and c(rho, u), chosen per material by name.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <variant>
#include <vector>

#include "core/config.hpp"
#include "core/errors.hpp"

namespace spsph {

/// Ideal gas.
struct IdealGas {
  static constexpr const char* name = "ideal_gas";
  double gamma = 5.0 / 3.0;
  /// P = (gamma - 1) rho u
  [[nodiscard]] double pressure(double rho, double u) const { return (gamma - 1.0) * rho * u; }
  /// c^2 = gamma P / rho = gamma (gamma - 1) u
  [[nodiscard]] double sound_speed(double /*rho*/, double u) const {
    return std::sqrt(gamma * (gamma - 1.0) * u);
  }
};

/// Stiffened gas (liquids as a stiffened ideal gas); p_inf = 0 is the ideal gas.
struct StiffenedGas {
  static constexpr const char* name = "stiffened_gas";
  double gamma = 7.0;
  double p_inf = 0.0;
  /// P = (gamma - 1) rho u - gamma p_inf   (Harlow & Amsden 1971, Los Alamos report LA-4700)
  [[nodiscard]] double pressure(double rho, double u) const {
    return (gamma - 1.0) * rho * u - gamma * p_inf;
  }
  /// c^2 = gamma (P + p_inf) / rho = gamma (gamma - 1) u; floored at 0 where u < 0
  [[nodiscard]] double sound_speed(double /*rho*/, double u) const {
    return std::sqrt(std::max(gamma * (gamma - 1.0) * u, 0.0));
  }
};

using Eos = std::variant<IdealGas, StiffenedGas>;

/// The names accepted for /Materials/<id> eos, for error messages.
inline std::string eos_names() { return "ideal_gas, stiffened_gas"; }

/// Builds the EoS of a material; unknown names and bad parameters throw InputError.
inline Eos make_eos(const Material& material) {
  auto param = [&](const std::string& key, double fallback) {
    auto it = material.parameters.find(key);
    return it == material.parameters.end() ? fallback : it->second;
  };
  if (material.eos == IdealGas::name) {
    const double gamma = param("gamma", 5.0 / 3.0);
    if (!(gamma > 1.0)) {
      throw InputError("material '" + material.name + "': ideal_gas gamma must be > 1, got " +
                       std::to_string(gamma));
    }
    return IdealGas{gamma};
  }
  if (material.eos == StiffenedGas::name) {
    const double gamma = param("gamma", 7.0);
    const double p_inf = param("p_inf", 0.0);
    if (!(gamma > 1.0) || !(p_inf >= 0.0)) {
      throw InputError("material '" + material.name +
                       "': stiffened_gas needs gamma > 1 and p_inf >= 0, got gamma = " +
                       std::to_string(gamma) + ", p_inf = " + std::to_string(p_inf));
    }
    return StiffenedGas{gamma, p_inf};
  }
  throw InputError("material '" + material.name + "': unknown eos '" + material.eos +
                   "' (valid: " + eos_names() + ")");
}

/// One EoS per material id.
class EosTable {
 public:
  explicit EosTable(const std::vector<Material>& materials) {
    for (const auto& m : materials) table_.push_back(make_eos(m));
  }
  [[nodiscard]] double pressure(int material, double rho, double u) const {
    return std::visit([&](const auto& e) { return e.pressure(rho, u); },
                      table_[static_cast<std::size_t>(material)]);
  }
  [[nodiscard]] double sound_speed(int material, double rho, double u) const {
    return std::visit([&](const auto& e) { return e.sound_speed(rho, u); },
                      table_[static_cast<std::size_t>(material)]);
  }
  /// True when P = (gamma - 1) rho u exactly, so that DISPH can use its pressure-energy form.
  [[nodiscard]] bool is_ideal_gas(int material) const {
    return std::holds_alternative<IdealGas>(table_[static_cast<std::size_t>(material)]);
  }
  [[nodiscard]] double ideal_gamma(int material) const {
    return std::get<IdealGas>(table_[static_cast<std::size_t>(material)]).gamma;
  }
  [[nodiscard]] std::size_t size() const { return table_.size(); }

 private:
  std::vector<Eos> table_;
};

}  // namespace spsph
