// The kernel's size_extrapolation rules (population/mill_files.h) against their definitions, the
// refusal with its message, and the trusted range of the shipped kernels against the range their
// files state (computed there by the kernel builder, kernels/analysis.cc).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "core/error.h"
#include "core/h5.h"
#include "population/mill_files.h"
#include "population/spectrum_rates.h"

namespace clinker::population {
namespace {

// A rising nip law: the fit of the 192-case default kernel of 2026-12-13..24 (e50 ~ d^0.93,
// trusted 15-163 um; data/kernels/README.md, "Earlier default"; today's has d^0.94, 14-160 um).
BreakageProbability rising_weibull(const std::string& rule) {
  BreakageProbability w;
  w.form = "weibull";
  w.parameter_names = {"e50_ref", "d_ref", "size_exponent", "modulus"};
  w.parameters = {2.16e4, 49.3e-6, -0.93, 8.2};
  w.trusted_min = 15e-6, w.trusted_max = 163e-6;
  w.size_extrapolation = rule;
  return w;
}

double law_e50(const BreakageProbability& w, double d) {
  const auto& p = w.parameters;
  return p[0] * std::pow(d / p[1], -p[2]);
}

// Beyond the trusted edge e50 = e50(edge) edge / d: x W_m,min constant (Vogel & Peukert).
// Relative 1e-13: a handful of roundings of pow and one division.
TEST(SizeExtrapolation, VogelPeukertIsInverseSizeFromTheTrustedEdge) {
  const auto w = rising_weibull("vogel_peukert");
  const double hi = w.trusted_max, lo = w.trusted_min;
  for (double d : {hi * 1.001, 2e-3, 25e-3}) {
    const double expected = law_e50(w, hi) * hi / d;
    EXPECT_NEAR(w.median_energy_with(w.parameters, d), expected, 1e-13 * expected) << d;
    // P = 1/2 at that e50: the probability follows the same e50(d).
    EXPECT_NEAR(w.probability(d, expected), 0.5, 1e-13) << d;
  }
  for (double d : {lo / 1.001, 5e-6, 1e-6}) {
    const double expected = law_e50(w, lo) * lo / d;
    EXPECT_NEAR(w.median_energy_with(w.parameters, d), expected, 1e-13 * expected) << d;
  }
  // Continuous at the edges, and the law itself inside.
  EXPECT_NEAR(w.median_energy_with(w.parameters, hi * (1 + 1e-8)), law_e50(w, hi),
              1e-7 * law_e50(w, hi));
  for (double d : {lo, 30e-6, 80e-6, hi}) {
    EXPECT_EQ(w.median_energy_with(w.parameters, d), law_e50(w, d));
  }
  // The law would have said 6.8e5 J/kg at 2 mm (these rounded parameters); the rule 5.4e3.
  EXPECT_GT(law_e50(w, 2e-3), 100 * w.median_energy_with(w.parameters, 2e-3));
}

TEST(SizeExtrapolation, HoldIsFlatBeyondTheEdges) {
  const auto w = rising_weibull("hold");
  for (double d : {200e-6, 2e-3, 25e-3}) {
    EXPECT_EQ(w.median_energy_with(w.parameters, d), law_e50(w, w.trusted_max)) << d;
    EXPECT_EQ(w.probability(d, 3e4), w.probability(w.trusted_max, 3e4)) << d;
  }
  EXPECT_EQ(w.median_energy_with(w.parameters, 1e-6), law_e50(w, w.trusted_min));
}

// "law" is the behaviour before the option: the fitted form at every size, to the bit.
TEST(SizeExtrapolation, LawReproducesTheFittedFormEverywhere) {
  const auto w = rising_weibull("law");
  const auto& p = w.parameters;
  for (double d : {1e-6, 49.3e-6, 2e-3, 25e-3}) {
    EXPECT_EQ(w.median_energy_with(p, d), p[0] * std::pow(d / p[1], -p[2]));
    for (double e : {1e3, 3e4, 1e6}) {
      const double e50 = p[0] * std::pow(d / p[1], -p[2]);
      EXPECT_EQ(w.probability(d, e), 1 - std::exp(-std::log(2.0) * std::pow(e / e50, p[3])));
    }
  }
  // 6.76e5 with these rounded parameters (6.7e5 with the file's, data/kernels/README.md).
  EXPECT_NEAR(law_e50(w, 2e-3), 6.76e5, 0.01e5);
}

TEST(SizeExtrapolation, RefuseThrowsWithTheSizeAndTheRange) {
  const auto w = rising_weibull("refuse");
  EXPECT_EQ(w.probability(80e-6, 3e4), rising_weibull("law").probability(80e-6, 3e4));
  try {
    w.probability(2e-3, 1e4);
    ADD_FAILURE() << "no error beyond the trusted sizes";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("2000 um"), std::string::npos) << m;
    EXPECT_NE(m.find("15 to 163 um"), std::string::npos) << m;
  }
  // At set-up: the grid's breaking classes, the kernel file and the key are named.
  KernelFile k;
  k.path = "some/kernel.h5";
  k.sizes = {30e-6, 50e-6, 80e-6};
  k.probability = w;
  const auto grid = SizeGrid::geometric(2e-3, 1e-6);
  try {
    kernel_extrapolation(grid, k, "batch", "breakage.size_extrapolation");
    ADD_FAILURE() << "no error at set-up";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    for (const char* part :
         {"breakage.size_extrapolation", "some/kernel.h5", "15 to 163 um", "30 to 80 um"}) {
      EXPECT_NE(m.find(part), std::string::npos) << part << " not in: " << m;
    }
  }
  // Inside the trusted sizes the same grid is accepted.
  const auto inside = SizeGrid::geometric(160e-6, 15e-6);
  const auto x = kernel_extrapolation(inside, k, "batch", "breakage.size_extrapolation");
  EXPECT_EQ(x.below + x.above, 0u);
}

// The classes the rule applied to are the classes beyond the trusted sizes, and say so.
TEST(SizeExtrapolation, ReportCountsTheClassesBeyondTheTrustedSizes) {
  KernelFile k;
  k.path = "dense.h5";
  k.sizes = {30e-6, 50e-6, 80e-6};
  k.probability = rising_weibull("vogel_peukert");
  const auto grid = SizeGrid::geometric(25e-3, 1e-6);
  const auto x = kernel_extrapolation(grid, k, "chamber1", "k");
  std::size_t below = 0, above = 0;
  for (std::size_t j = 0; j + 1 < grid.size(); ++j) {
    const double d = grid.representative(j);
    below += d<15e-6, above += d> 163e-6;
    EXPECT_EQ(x.side[j], d < 15e-6 ? -1 : d > 163e-6 ? 1 : 0) << d;
  }
  EXPECT_EQ(x.below, below);
  EXPECT_EQ(x.above, above);
  EXPECT_GT(below, 0u);
  EXPECT_GT(above, 0u);
  EXPECT_LT(x.above_min, x.above_max);
  EXPECT_GT(x.above_min, 163e-6);
  const std::string t = x.text();
  EXPECT_NE(t.find("vogel_peukert"), std::string::npos) << t;
  EXPECT_NE(t.find("classes above"), std::string::npos) << t;
}

// A Vogel-Peukert law is 1/d already: its own rule leaves it as it is (to the bit); "hold"
// flattens it.
TEST(SizeExtrapolation, VogelPeukertLawIsLeftAsItIs) {
  BreakageProbability v;
  v.form = "vogel_peukert";
  v.parameters = {0.462, 0.146};
  v.trusted_min = 3e-6, v.trusted_max = 800e-6;
  BreakageProbability law = v;
  law.size_extrapolation = "law";
  for (double d : {1e-6, 100e-6, 2e-3, 25e-3}) {
    for (double e : {10.0, 1e3, 1e5}) EXPECT_EQ(v.probability(d, e), law.probability(d, e));
    EXPECT_EQ(v.median_energy_with(v.parameters, d), law.median_energy_with(law.parameters, d));
  }
  v.size_extrapolation = "hold";
  EXPECT_EQ(v.median_energy_with(v.parameters, 2e-3),
            law.median_energy_with(law.parameters, 800e-6));
}

// A table has no law: its trusted sizes are its simulated ones, and beyond them
// P(d, e) = P(edge, e d / edge) (e50 ~ 1/d from the edge).
TEST(SizeExtrapolation, TableTakesInverseSizeBeyondItsSizes) {
  BreakageProbability t;
  t.form = "table";
  t.table_sizes = {1e-4, 1e-3};
  t.table_energies = {10.0, 1000.0};
  t.table = {0.1, 0.5, 0.3, 0.9};
  set_trusted_range(t, t.table_sizes);
  EXPECT_EQ(t.trusted_min, 1e-4);
  EXPECT_EQ(t.trusted_max, 1e-3);
  EXPECT_NEAR(t.probability(2e-3, 100.0), t.probability(1e-3, 200.0), 1e-15);
  EXPECT_NEAR(t.probability(5e-5, 100.0), t.probability(1e-4, 50.0), 1e-15);
  t.size_extrapolation = "hold";
  EXPECT_EQ(t.probability(2e-3, 100.0), t.probability(1e-3, 100.0));
}

std::filesystem::path shipped(const std::string& name) {
  return std::filesystem::path(CLINKER_TEST_DATA_DIR) / "kernels" / name;
}

// The reader recomputes the trusted range of /kernel's law by the builder's rule (analytic
// rather than numerical gradient): it must agree with /fits/nip/size_scaling_selected, whose law
// is the same fit in both shipped files. Relative 1e-9: the same 10^0.01 steps from the same
// sizes; a disagreement in the gradient would move an end by a whole step (2.3 %).
TEST(SizeExtrapolation, TrustedRangeOfTheShippedKernelsIsTheFilesOwn) {
  for (const char* name : {"clinker_coarse72.h5", "clinker_default.h5"}) {
    const auto k = read_kernel_file(shipped(name));
    h5::Reader r(shipped(name), "clinker.kernel", 1);
    const auto range = r.read("/fits/nip/size_scaling_selected/trusted_sizes", "m");
    EXPECT_NEAR(k.probability.trusted_min, range[0], 1e-9 * range[0]) << name;
    EXPECT_NEAR(k.probability.trusted_max, range[1], 1e-9 * range[1]) << name;
    EXPECT_EQ(k.probability.size_extrapolation, "vogel_peukert");
  }
}

}  // namespace
}  // namespace clinker::population
