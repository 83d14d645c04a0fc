// Equations of state against hand-computed values, and their errors.
#include <gtest/gtest.h>

#include "eos/eos.hpp"

namespace spsph {
namespace {

Material material(const std::string& eos, std::map<std::string, double> parameters) {
  Material m;
  m.name = "test";
  m.eos = eos;
  m.parameters = std::move(parameters);
  return m;
}

TEST(Eos, IdealGasByHand) {
  const EosTable table({material("ideal_gas", {{"gamma", 1.4}})});
  // P = 0.4 * 2 * 3 = 2.4; c = sqrt(1.4 * 0.4 * 3) = sqrt(1.68): exact in binary to 1 ulp
  EXPECT_DOUBLE_EQ(table.pressure(0, 2.0, 3.0), 2.4);
  EXPECT_DOUBLE_EQ(table.sound_speed(0, 2.0, 3.0), std::sqrt(1.68));
  EXPECT_TRUE(table.is_ideal_gas(0));
  EXPECT_DOUBLE_EQ(table.ideal_gamma(0), 1.4);
}

TEST(Eos, StiffenedGasByHandInBothSigns) {
  const EosTable table({material("stiffened_gas", {{"gamma", 7.0}, {"p_inf", 100.0}})});
  // Compressed and hot: P = 6 * 1.5 * 100 - 700 = 200; cold: P = 6 * 1 * 10 - 700 = -640 (tension)
  EXPECT_DOUBLE_EQ(table.pressure(0, 1.5, 100.0), 200.0);
  EXPECT_DOUBLE_EQ(table.pressure(0, 1.0, 10.0), -640.0);
  // c^2 = gamma (P + p_inf) / rho = 7 * 300 / 1.5 = 1400 = gamma (gamma - 1) u
  EXPECT_DOUBLE_EQ(table.sound_speed(0, 1.5, 100.0), std::sqrt(4200.0));
  EXPECT_FALSE(table.is_ideal_gas(0));
}

TEST(Eos, UnknownNamesAndBadParametersAreInputErrors) {
  try {
    EosTable table({material("van_der_waals", {})});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("van_der_waals"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("ideal_gas, stiffened_gas"), std::string::npos);
  }
  EXPECT_THROW(EosTable({material("ideal_gas", {{"gamma", 1.0}})}), InputError);
  EXPECT_THROW(EosTable({material("stiffened_gas", {{"gamma", 7.0}, {"p_inf", -1.0}})}), InputError);
}

}  // namespace
}  // namespace spsph
