// Equations of state against hand-computed values, and their errors.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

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

TEST(Eos, TaitByHand) {
  const EosTable table({material("tait", {{"rho0", 1000.0}, {"c0", 20.0}, {"gamma", 7.0}})});
  // B = 1000 * 400 / 7 = 57142.857...; P(1010) = B (1.01^7 - 1) = B * 0.0721353521... = 4122.0201204006
  EXPECT_NEAR(table.pressure(0, 1010.0, 0.0), 4122.020120400574, 1e-12 * 4122.0);
  EXPECT_DOUBLE_EQ(table.pressure(0, 1000.0, 123.0), 0.0);  // rest density, any u: barotropic
  // c = c0 (rho/rho0)^3 = 20 * 1.030301 = 20.60602
  EXPECT_NEAR(table.sound_speed(0, 1010.0, 0.0), 20.60602, 1e-13 * 20.6);
  EXPECT_TRUE(table.is_barotropic(0));
  EXPECT_FALSE(table.is_ideal_gas(0));
  const EosTable background({material("tait", {{"rho0", 1.0}, {"c0", 1.0}, {"background_pressure", 2.0}})});
  EXPECT_DOUBLE_EQ(background.pressure(0, 1.0, 0.0), 2.0);
  EXPECT_THROW(EosTable({material("tait", {{"rho0", 1000.0}})}), InputError);  // no c0
  EXPECT_THROW(EosTable({material("tait", {{"rho0", -1.0}, {"c0", 1.0}})}), InputError);
}

Material granite(double p_min) {
  const Tillotson t = Tillotson::preset("granite");
  return material("tillotson", {{"rho0", t.rho0},
                                {"a", t.a},
                                {"b", t.b},
                                {"A", t.A},
                                {"B", t.B},
                                {"u0", t.u0},
                                {"u_iv", t.u_iv},
                                {"u_cv", t.u_cv},
                                {"alpha", t.alpha},
                                {"beta", t.beta},
                                {"p_min", p_min}});
}

// c^2 = dP/drho|_u + (P/rho^2) dP/du|_rho by central differences of the pressure law (step 1e-5 relative:
// truncation ~1e-10, round-off ~1e-11 of P / 1e-5, so 1e-6 relative is a safe bound).
double finite_difference_c2(const Tillotson& t, double rho, double u) {
  const double d_rho = 1e-5 * rho;
  const double d_u = 1e-5 * u;
  auto p = [&](double r, double e) { return t.unclamped(r, e).p; };
  const double dp_drho = (p(rho + d_rho, u) - p(rho - d_rho, u)) / (2.0 * d_rho);
  const double dp_du = (p(rho, u + d_u) - p(rho, u - d_u)) / (2.0 * d_u);
  return dp_drho + p(rho, u) / (rho * rho) * dp_du;
}

TEST(Eos, TillotsonGraniteByHandInEveryBranch) {
  const EosTable table({granite(0.0)});
  const Tillotson t = Tillotson::preset("granite");
  // Hand values with rho0 = 2680, a = 0.5, b = 1.3, A = B = 1.8e10, u0 = 1.6e7, u_iv = 3.5e6, u_cv = 1.8e7,
  // alpha = beta = 5. Relative tolerance 1e-12: a few operations of double round-off.
  // Compressed (rho = 3000 > rho0): eta = 1.119403, mu = 0.119403, w = 1.049878,
  // P_c = (0.5 + 1.3/w) 3e9 + A mu + B mu^2 = 7.620599157884626e9
  EXPECT_NEAR(table.pressure(0, 3000.0, 1e6), 7620599157.884626, 1e-12 * 7.6e9);
  // Expanded cold (rho = 2400 < rho0, u = 1e5 < u_iv): the compressed form in tension, P_c = -1.254529468e9,
  // clamped to p_min = 0
  EXPECT_NEAR(t.unclamped(2400.0, 1e5).p, -1254529468.009791, 1e-12 * 1.25e9);
  EXPECT_EQ(table.pressure(0, 2400.0, 1e5), 0.0);
  // Hybrid (u_iv < u = 1e7 < u_cv): P_c = 2.7850472010580997e10, P_e = 2.740056797826728e10,
  // P = (6.5e6 P_e + 8e6 P_c) / 1.45e7 = 2.7648790892647263e10
  EXPECT_NEAR(table.pressure(0, 2400.0, 1e7), 27648790892.647263, 1e-12 * 2.8e10);
  // Hot expanded (u = 3e7 > u_cv): eta = 0.820896, nu = 0.218182, w = 3.782438,
  // P_e = a rho u + [b rho u / w + A mu e^(-beta nu)] e^(-alpha nu^2) = 5.0025562951253e10
  EXPECT_NEAR(table.pressure(0, 2200.0, 3e7), 50025562951.2534, 1e-12 * 5e10);
  // Sound speed: analytic derivatives against finite differences in each branch, then the floor
  for (const auto& [rho, u] : {std::pair{3000.0, 1e6}, std::pair{2400.0, 1e7}, std::pair{2200.0, 3e7}}) {
    const double c2 = finite_difference_c2(t, rho, u);
    ASSERT_GT(c2, t.A / t.rho0) << rho << " " << u;  // above the floor, so the derivative is what is tested
    EXPECT_NEAR(std::pow(table.sound_speed(0, rho, u), 2), c2, 1e-6 * c2) << rho << " " << u;
  }
  // In tension the isentropic c^2 (4.56e6 by differences) is below the floor A/rho0 = 6.716e6 m^2/s^2
  EXPECT_LT(finite_difference_c2(t, 2400.0, 1e5), t.A / t.rho0);
  EXPECT_DOUBLE_EQ(table.sound_speed(0, 2400.0, 1e5), std::sqrt(t.A / t.rho0));
  // A negative p_min lets the tension through down to it
  const EosTable tension({granite(-1e9)});
  EXPECT_EQ(tension.pressure(0, 2400.0, 1e5), -1e9);
  EXPECT_FALSE(table.is_barotropic(0));
}

TEST(Eos, TillotsonPresetsMatchReferences) {
  // docs/method.md's table (SI), one column per preset spot-checked, and the u0 of iron (not the older 1000x
  // table)
  EXPECT_DOUBLE_EQ(Tillotson::preset("iron").u0, 9.5e6);
  EXPECT_DOUBLE_EQ(Tillotson::preset("basalt").u0, 4.87e8);
  EXPECT_DOUBLE_EQ(Tillotson::preset("water").alpha, 10.0);
  EXPECT_DOUBLE_EQ(Tillotson::preset("water").B, 1.325e10);
  EXPECT_DOUBLE_EQ(Tillotson::preset("granite").u_cv, 1.8e7);
  for (const char* name : {"iron", "granite", "basalt", "water"}) {
    // At rest (rho0, u = 0) the pressure is zero and c = sqrt(A / rho0) in every preset
    const Tillotson t = Tillotson::preset(name);
    EXPECT_EQ(t.pressure(t.rho0, 0.0), 0.0) << name;
    EXPECT_NEAR(t.sound_speed(t.rho0, 0.0), std::sqrt(t.A / t.rho0), 1e-12 * std::sqrt(t.A / t.rho0)) << name;
  }
  EXPECT_THROW(Tillotson::preset("cheese"), InputError);
  Material missing = granite(0.0);
  missing.parameters.erase("u_cv");
  EXPECT_THROW(EosTable({missing}), InputError);
  Material inverted = granite(0.0);
  inverted.parameters["u_cv"] = 1e6;  // below u_iv
  EXPECT_THROW(EosTable({inverted}), InputError);
}

TEST(Eos, UnknownNamesAndBadParametersAreInputErrors) {
  try {
    EosTable table({material("van_der_waals", {})});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("van_der_waals"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("ideal_gas, stiffened_gas, tait, tillotson"), std::string::npos);
  }
  EXPECT_THROW(EosTable({material("ideal_gas", {{"gamma", 1.0}})}), InputError);
  EXPECT_THROW(EosTable({material("stiffened_gas", {{"gamma", 7.0}, {"p_inf", -1.0}})}), InputError);
}

}  // namespace
}  // namespace spsph
