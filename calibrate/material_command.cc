// `clinker calibrate material calib.toml -o calibrated.toml`: fits the beam Young's modulus and
// diameter of each phase to target E and nu with the static virtual uniaxial test, writes a
// calibrated materials file (TOML, format clinker.materials) and an HDF5 file with the fit
// (format clinker.material_calibration). docs/calibration.md describes the method and config.
#include <fmt/format.h>

#include <toml++/toml.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>

#include <omp.h>

#include "calibrate/elastic.h"
#include "calibrate/strength.h"
#include "cli/command.h"
#include "core/check.h"
#include "core/config.h"
#include "core/error.h"
#include "core/h5.h"
#include "core/materials.h"
#include "core/mpi_session.h"
#include "core/output_path.h"
#include "core/units.h"

namespace clinker::cli {
namespace {

using calibrate::BeamParameter;
using calibrate::ElasticFit;
using calibrate::FreeParameter;
using calibrate::Property;
using calibrate::Target;
using config::Range;

struct Options {
  ConfigOptions config;
  std::string config_path;
  std::string output = "calibrated_materials.toml";
};

struct TargetSetting {
  double weight = 1;
  std::optional<double> tolerance;
};

struct Settings {
  std::string preset, materials_path, optimizer, microstructure;
  std::vector<std::string> phases;
  int replicas = 2;
  uint64_t seed = 1;
  std::vector<double> box;
  std::optional<double> grain_mean_diameter, grain_spread;
  double strain = 1e-4;
  calibrate::OptimizerOptions fit;
  bool multiphase_check = true;
  std::string multiphase_crystalline, multiphase_amorphous;
  // E^b, D^b, nu^b (calibrate::BeamParameter). nu^b is held by default: with the two elastic
  // targets E and nu, D^b already controls nu (docs/calibration.md, "Beam Poisson ratio").
  // nu^b's default bounds are our choice: positive (the scaled variables and the d ln p
  // sensitivities need nu^b > 0) and below 0.5, where G^b = E^b / (2 (1 + nu^b)) stays finite.
  std::array<bool, 3> free{true, true, false};
  std::array<double, 3> lower{20e9, 1e-6, 0.01}, upper{2000e9, 5e-6, 0.49};
  std::array<std::optional<double>, 3> start;
  std::array<TargetSetting, 2> target;
  std::array<bool, 2> use_target{true, true};

  // Strength (docs/calibration.md, "Strength"): on when targets.ultimate_strength is used.
  bool strength = false;
  TargetSetting strength_target;
  // Free thresholds: by default θ_th only (our choice: in compression with the tensile strain
  // measure the bending term of Eq. (1) breaks the beams; see the docs' sensitivity figures).
  // The Weibull shape k is held unless freed with a strength_scatter target.
  std::array<bool, 3> threshold_free{false, true, false};
  std::array<double, 3> threshold_lower{1e-3, 0.1 * std::numbers::pi / 180, 1.0};
  std::array<double, 3> threshold_upper{0.5, 45 * std::numbers::pi / 180, 50.0};
  std::array<std::optional<double>, 3> threshold_start;
  std::string strength_optimizer = "nlopt_bobyqa";
  calibrate::OptimizerOptions strength_fit;
  std::string ratio_basis;  // targets.strength_ratio.basis: "" (off), cleavage_energy, griffith
  // targets.fracture_energy_ratio: W_f(first phase) / W_f(phase) for every later phase.
  bool fracture_ratio = false;
  std::optional<double> fracture_ratio_value, fracture_ratio_tolerance;
  double fracture_ratio_weight = 1;
  // targets.strength_scatter: the coefficient of variation of sigma_max across replicas.
  bool scatter = false;
  double scatter_value = 0, scatter_weight = 1;
  std::optional<double> scatter_tolerance;
  int threads = 0;                 // calibration.threads: across replicas; 0: OpenMP's default
  std::vector<std::string> notes;  // printed at the start of a run
  // [strength_test]
  std::vector<double> strength_box;
  int strength_replicas = 0;
  fracture::PlatenTestOptions compression, tension;
  bool tension_test = true;
};

std::filesystem::path resolve(const std::filesystem::path& dir, const std::string& p) {
  std::filesystem::path path(p);
  return path.is_relative() ? (dir / path).lexically_normal() : path;
}

// Whether threshold parameter i (strain, bending, Weibull shape) is free for a phase: with a
// fracture-energy ratio the first phase holds eps_th (a ratio fixes no absolute level: the
// first phase is its reference).
bool threshold_is_free(const Settings& s, int i, bool first_phase) {
  if (i == 0 && s.fracture_ratio && first_phase) return false;
  return s.threshold_free[i];
}

std::string free_names(const Settings& s, bool first_phase) {
  std::string out;
  for (int i = 0; i < 3; ++i) {
    if (!threshold_is_free(s, i, first_phase)) continue;
    if (!out.empty()) out += ", ";
    out += calibrate::kThresholdNames[i];
  }
  return out;
}

Settings read_settings(config::Document& doc, const std::filesystem::path& dir) {
  Settings s;
  auto root = doc.root();
  auto c = root.section("calibration");
  static constexpr std::string_view kPresets[] = {"paper_table_a2", "md_table_a1"};
  s.preset = c.string("preset", "paper_table_a2", kPresets);
  s.materials_path = c.contains("materials")
                         ? resolve(dir, c.string("materials")).string()
                         : (data_dir() / "materials/clinker_phases.toml").string();
  std::vector<std::string_view> names;
  for (const auto& e : calibrate::optimizers()) names.push_back(e.name);
  s.optimizer = c.string("optimizer", "ceres_lm", names);
  s.replicas = static_cast<int>(c.integer("replicas", Range::between(1, 64), 2));
  s.fit.max_evaluations = static_cast<int>(c.integer("max_evaluations", Range::at_least(1), 60));
  s.fit.max_seconds = c.quantity("max_time", "s", Range::non_negative(), 0.0);
  s.fit.relative_tolerance = c.quantity("relative_tolerance", "", Range::positive(), 1e-6);
  // Central differences of relative step 1e-4: the static solve is exact to ~1e-10, so the
  // difference error is far below the step; the targets' tolerances are 1e-1 relative.
  s.fit.finite_difference_step = 1e-4;
  s.multiphase_check = c.boolean("multiphase_check", true);
  // Threads across replicas; 0: OpenMP's default (OMP_NUM_THREADS, else the cores).
  // Under mpirun with N ranks the default is OpenMP's divided by N (at least 1).
  s.threads = static_cast<int>(c.integer("threads", Range::between(0, 1024), 0));
  if (c.contains("phases")) {
    auto list = c.string("phases");
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ',')) {
      auto b = item.find_first_not_of(' '), e = item.find_last_not_of(' ');
      if (b != std::string::npos) s.phases.push_back(item.substr(b, e - b + 1));
    }
  } else {
    s.phases = {"C3S", "C3A"};
  }
  if (s.phases.empty()) c.reject("phases", "must name at least one phase");

  auto sample = root.section("sample");
  static constexpr std::string_view kMicro[] = {"monocrystal", "polycrystal"};
  s.microstructure = sample.string("microstructure", "polycrystal", kMicro);
  s.box = sample.quantity_list("box", "um", Range::positive());
  if (s.box.size() != 3) sample.reject("box", "must hold three edge lengths");
  s.seed = static_cast<uint64_t>(sample.integer("seed", Range::non_negative(), 1));
  s.strain = sample.quantity("strain", "", {0.0, 1e-2, false, true}, 1e-4);
  if (auto g = root.optional_section("grains")) {
    if (s.microstructure == "monocrystal")
      g->reject("mean_diameter", "grains apply to polycrystals");
    s.grain_mean_diameter = g->optional_quantity("mean_diameter", "um", Range::positive());
    s.grain_spread = g->optional_quantity("spread", "", Range::non_negative());
  }
  s.multiphase_crystalline = sample.string("multiphase_crystalline", "C3S");
  s.multiphase_amorphous = sample.string("multiphase_amorphous", "C3A");

  if (auto p = root.optional_section("parameters")) {
    for (int i = 0; i < 3; ++i) {
      auto q = p->optional_section(calibrate::kParameterNames[i]);
      if (!q) continue;
      const std::string unit(calibrate::kParameterUnits[i]);
      const Range range = i == 2 ? Range{0.0, 0.5, false, false} : Range::positive();
      s.free[i] = q->boolean("free", true);
      s.lower[i] = q->quantity("lower", unit, range, s.lower[i]);
      s.upper[i] = q->quantity("upper", unit, range, s.upper[i]);
      s.start[i] = q->optional_quantity("start", unit, range);
      if (!(s.lower[i] < s.upper[i])) {
        q->reject("upper", fmt::format("must exceed lower = {} (bounds crossed)",
                                       units::format_in(s.lower[i], unit)));
      }
      if (s.start[i] && (*s.start[i] < s.lower[i] || *s.start[i] > s.upper[i])) {
        q->reject("start", "must lie within [lower, upper]");
      }
    }
    for (int i = 0; i < 3; ++i) {
      auto q = p->optional_section(calibrate::kThresholdNames[i]);
      if (!q) continue;
      const std::string unit = i == 1 ? "deg" : "";
      s.threshold_free[i] = q->boolean("free", s.threshold_free[i]);
      s.threshold_lower[i] = q->quantity("lower", unit, Range::positive(), s.threshold_lower[i]);
      s.threshold_upper[i] = q->quantity("upper", unit, Range::positive(), s.threshold_upper[i]);
      s.threshold_start[i] = q->optional_quantity("start", unit, Range::positive());
      if (!(s.threshold_lower[i] < s.threshold_upper[i])) {
        q->reject("upper", "must exceed lower (bounds crossed)");
      }
      if (s.threshold_start[i] && (*s.threshold_start[i] < s.threshold_lower[i] ||
                                   *s.threshold_start[i] > s.threshold_upper[i])) {
        q->reject("start", "must lie within [lower, upper]");
      }
    }
  }
  {
    // [strength_test] is optional: every key has a default.
    auto q = root.optional_section("strength_test");
    auto num = [&](std::string_view key, std::string_view unit, const Range& range,
                   double fallback) {
      return q ? q->quantity(key, unit, range, fallback) : fallback;
    };
    auto integer = [&](std::string_view key, const Range& range, int64_t fallback) {
      return q ? q->integer(key, range, fallback) : fallback;
    };
    std::vector<std::string_view> optimizer_names;
    for (const auto& e : calibrate::optimizers()) optimizer_names.push_back(e.name);
    s.strength_optimizer =
        q ? q->string("optimizer", "nlopt_bobyqa", optimizer_names) : std::string("nlopt_bobyqa");
    s.strength_fit.max_evaluations =
        static_cast<int>(integer("max_evaluations", Range::at_least(1), 20));
    s.strength_fit.max_seconds = num("max_time", "s", Range::non_negative(), 0.0);
    // 1e-3 of the scaled threshold: the strength is piecewise constant below that.
    s.strength_fit.relative_tolerance = num("relative_tolerance", "", Range::positive(), 1e-3);
    s.strength_fit.finite_difference_step = 0.05;  // ceres_lm only: steps across the jumps
    s.strength_box =
        q && q->contains("box") ? q->quantity_list("box", "um", Range::positive()) : s.box;
    if (s.strength_box.size() != 3) q->reject("box", "must hold three edge lengths");
    s.strength_replicas = static_cast<int>(integer("replicas", Range::between(1, 64), s.replicas));
    auto& compression = s.compression;
    compression.loading = fracture::PlatenLoading::kCompressionWalls;
    compression.strain_rate = -num("strain_rate", "1/s", Range::positive(), 4e4);
    compression.dt = num("dt", "s", Range::non_negative(), 0.0);  // 0: automatic (platens.h)
    compression.local_damping = num("local_damping", "", {0.0, 1.0, true, false}, 0.7);
    compression.max_strain = num("max_strain", "", Range::positive(), 0.2);
    compression.stop_fraction = num("stop_fraction", "", {0.0, 1.0, true, false}, 0.8);
    s.tension_test = q ? q->boolean("tension", true) : true;
    s.tension = compression;
    s.tension.loading = fracture::PlatenLoading::kGlued;
    s.tension.fixed_lateral = true;
    s.tension.strain_rate = num("tension_strain_rate", "1/s", Range::positive(), 4e4);
    s.tension.stop_fraction = 0.02;  // to separation: the whole work of fracture
  }
  if (auto t = root.optional_section("targets")) {
    if (auto q = t->optional_section("fracture_energy_ratio")) {
      // W_f(first phase) / W_f(phase): the cleavage-energy ratio of Table A1 unless a value
      // (e.g. the atomistic stage's) is given.
      s.fracture_ratio = q->boolean("use", true);
      s.fracture_ratio_value = q->optional_quantity("value", "", Range::positive());
      s.fracture_ratio_tolerance = q->optional_quantity("tolerance", "", Range::positive());
      s.fracture_ratio_weight = q->quantity("weight", "", Range::positive(), 1.0);
    }
    if (auto q = t->optional_section("strength_scatter")) {
      s.scatter = q->boolean("use", true);
      if (s.scatter) {
        if (!q->contains("value")) {
          q->reject("value",
                    "must be given: no preset has a strength scatter (Table A2 gives none)");
        }
        s.scatter_value = q->quantity("value", "", Range::positive(), 0.0);
        s.scatter_tolerance = q->optional_quantity("tolerance", "", Range::positive());
        s.scatter_weight = q->quantity("weight", "", Range::positive(), 1.0);
      }
    }
    if (auto q = t->optional_section("ultimate_strength")) {
      s.strength = q->boolean("use", true);
      s.strength_target.weight = q->quantity("weight", "", Range::positive(), 1.0);
      s.strength_target.tolerance = q->optional_quantity("tolerance", "GPa", Range::positive());
    }
    if (auto q = t->optional_section("strength_ratio")) {
      static constexpr std::string_view kBasis[] = {"cleavage_energy", "griffith"};
      if (q->boolean("use", true)) s.ratio_basis = q->string("basis", "cleavage_energy", kBasis);
      if (!s.ratio_basis.empty() && !s.strength) {
        q->reject("use", "a strength ratio needs targets.ultimate_strength");
      }
    }
    for (int k = 0; k < 2; ++k) {
      auto q = t->optional_section(calibrate::kPropertyNames[k]);
      if (!q) continue;
      const std::string unit = k == 0 ? "GPa" : "";
      s.use_target[k] = q->boolean("use", true);
      s.target[k].weight = q->quantity("weight", "", Range::positive(), 1.0);
      s.target[k].tolerance = q->optional_quantity("tolerance", unit, Range::positive());
    }
  }
  if (s.strength && s.preset == "md_table_a1") {
    throw ConfigError(fmt::format(
        "{}: targets.ultimate_strength: preset md_table_a1 has no strength (Table A1 gives "
        "none); use paper_table_a2",
        doc.source_name()));
  }
  if (s.scatter && !s.strength) {
    throw ConfigError(fmt::format(
        "{}: targets.strength_scatter: needs targets.ultimate_strength (the strength fit)",
        doc.source_name()));
  }
  // The ratio is off, with a notice, where it cannot apply (so that one config serves a
  // one-phase or elastic-only run too).
  if (s.fracture_ratio && (!s.strength || s.phases.size() < 2)) {
    s.fracture_ratio = false;
    // eps_th was freed for the ratio: compression alone cannot identify it, so hold it.
    const bool held = s.threshold_free[0];
    s.threshold_free[0] = false;
    s.notes.push_back(
        fmt::format("targets.fracture_energy_ratio is off in this run: it needs {}{}",
                    !s.strength ? "the strength fit (targets.ultimate_strength)" : "two phases",
                    held ? "; parameters.strain_threshold is held" : ""));
  }
  if (s.fracture_ratio && !s.threshold_free[0]) {
    throw ConfigError(fmt::format(
        "{}: targets.fracture_energy_ratio needs parameters.strain_threshold.free = true: "
        "compression cannot identify eps_th, the ratio of the works of fracture does (the first "
        "phase holds its eps_th, the reference of the ratio)",
        doc.source_name()));
  }
  if (s.fracture_ratio && !s.tension_test) {
    throw ConfigError(fmt::format(
        "{}: targets.fracture_energy_ratio needs strength_test.tension = true (the work of "
        "fracture is measured in tension)",
        doc.source_name()));
  }
  if (s.scatter && s.strength_replicas < 3) {
    throw ConfigError(fmt::format(
        "{}: targets.strength_scatter needs strength_test.replicas >= 3 (it is {}): the scatter "
        "is the replicas' standard deviation",
        doc.source_name(), s.strength_replicas));
  }
  if (s.strength) {
    // No more free strength parameters than strength targets, phase by phase.
    for (std::size_t k = 0; k < std::min<std::size_t>(2, s.phases.size()); ++k) {
      const bool first = k == 0;
      int n_free = 0;
      for (int i = 0; i < 3; ++i) n_free += threshold_is_free(s, i, first);
      const int n_targets = 1 + (s.fracture_ratio && !first) + s.scatter;
      if (n_free > n_targets) {
        throw ConfigError(
            fmt::format("{}: phase {}: {} free strength parameters ({}) but {} strength target(s) "
                        "(ultimate_strength{}{}): hold parameters (parameters.<name>.free = false)",
                        doc.source_name(), s.phases[k], n_free, free_names(s, first), n_targets,
                        s.fracture_ratio && !first ? ", fracture_energy_ratio" : "",
                        s.scatter ? ", strength_scatter" : ""));
      }
    }
  }
  int n_free = s.free[0] + s.free[1] + s.free[2], n_targets = s.use_target[0] + s.use_target[1];
  if (n_free == 0) throw ConfigError(fmt::format("{}: no free parameter", doc.source_name()));
  if (n_free > n_targets) {
    throw ConfigError(fmt::format(
        "{}: {} free parameters but {} targets: fix parameters (parameters.<name>.free = false) "
        "until there are no more free parameters than targets",
        doc.source_name(), n_free, n_targets));
  }
  return s;
}

// Targets of one phase from the preset. Our choice where the source gives no uncertainty:
// tolerance 0.02 on nu (Table A2 prints nu without error; 0.02 is about 3 times the replica
// scatter of nu we measure on 40 um boxes, 0.006-0.008, so the tolerance is not below the
// sample noise, and it is 10-20 % of the targets).
std::vector<Target> preset_targets(const Settings& s, const Materials& m, const Phase& p) {
  std::vector<Target> t;
  auto add = [&](Property prop, double value, std::optional<double> error, std::string source) {
    const int k = static_cast<int>(prop);
    if (!s.use_target[k]) return;
    double tol = s.target[k].tolerance             ? *s.target[k].tolerance
                 : error                           ? *error
                 : prop == Property::kPoissonRatio ? 0.02
                                                   : 0.1 * value;
    t.push_back({prop, value, tol, s.target[k].weight, std::move(source)});
  };
  if (s.preset == "paper_table_a2") {
    if (!p.dem_macro) {
      throw ConfigError(fmt::format("{}: phase {} has no [phases.{}.dem_macro] (Table A2 targets)",
                                    m.path, p.id, p.id));
    }
    const auto& d = *p.dem_macro;
    add(Property::kYoungsModulus, d.youngs_modulus.value, d.youngs_modulus.error,
        "Table A2 macroscopic E");
    add(Property::kPoissonRatio, d.poisson_ratio, std::nullopt, "Table A2 macroscopic nu");
  } else {
    if (!p.md) {
      throw ConfigError(
          fmt::format("{}: phase {} has no [phases.{}.md] (Table A1 targets)", m.path, p.id, p.id));
    }
    const auto& md = *p.md;
    if (md.youngs_modulus) {
      add(Property::kYoungsModulus, md.youngs_modulus->value, md.youngs_modulus->error,
          "Table A1 E");
    } else if (md.youngs_modulus_x && md.youngs_modulus_y && md.youngs_modulus_z) {
      // Anisotropic: the mean of the three directional moduli (our choice: the samples are
      // polycrystals of randomly oriented grains); tolerance the standard deviation of the
      // three, since the directional mean is not a rigorous isotropic average.
      double a = md.youngs_modulus_x->value, b = md.youngs_modulus_y->value,
             c = md.youngs_modulus_z->value;
      double mean = (a + b + c) / 3;
      double sd = std::sqrt(
          ((a - mean) * (a - mean) + (b - mean) * (b - mean) + (c - mean) * (c - mean)) / 2);
      add(Property::kYoungsModulus, mean, sd, "Table A1 mean of E_x, E_y, E_z");
    } else {
      throw ConfigError(fmt::format("{}: phase {} has no MD Young's modulus", m.path, p.id));
    }
    if (!md.poisson_ratio) {
      throw ConfigError(fmt::format("{}: phase {} has no MD Poisson ratio", m.path, p.id));
    }
    add(Property::kPoissonRatio, md.poisson_ratio->value, md.poisson_ratio->error, "Table A1 nu");
  }
  return t;
}

std::string toml_quote(const std::string& text) {
  std::ostringstream out;
  out << toml::value<std::string>(text);
  return out.str();
}

std::string um_list(const std::vector<double>& v) {
  return fmt::format("[\"{:.9g} um\", \"{:.9g} um\", \"{:.9g} um\"]", v[0] * 1e6, v[1] * 1e6,
                     v[2] * 1e6);
}

// Builder options through the builder's own config reader, so its defaults and checks apply.
fracture::BuildOptions builder_options(const Settings& s, const std::string& materials,
                                       const std::string& microstructure,
                                       const std::string& crystalline, const std::string& amorphous,
                                       uint64_t seed, const std::vector<double>* box = nullptr) {
  std::string text = fmt::format(
      "[sample]\nmicrostructure = \"{}\"\nshape = \"box\"\nbox = {}\nseed = {}\n"
      "materials = {}\ncrystalline_phase = \"{}\"\namorphous_phase = \"{}\"\n",
      microstructure, um_list(box ? *box : s.box), seed, toml_quote(materials), crystalline,
      amorphous);
  if (microstructure != "monocrystal" && (s.grain_mean_diameter || s.grain_spread)) {
    text += "[grains]\n";
    if (s.grain_mean_diameter)
      text += fmt::format("mean_diameter = \"{:.9g} um\"\n", *s.grain_mean_diameter * 1e6);
    if (s.grain_spread) text += fmt::format("spread = {:.9g}\n", *s.grain_spread);
  }
  auto doc = config::Document::from_string(text, "calibration sample");
  auto o = fracture::read_build_options(doc);
  doc.finish();
  return o;
}

struct PhaseResult {
  std::string phase;
  ElasticFit fit;
  double beam_poisson_ratio = 0;     // nu^b of the materials file (the start or fixed value)
  std::array<double, 2> nu_range{};  // nu at the upper and lower bound of D^b
  std::array<double, 2> d_bounds{};
  std::size_t elements = 0;
  double build_seconds = 0, fit_seconds = 0;
  int solves = 0;
};

struct StrengthResult {
  std::string phase;
  calibrate::StrengthFit fit;
  calibrate::TensionState tension;
  bool has_tension = false;
  double static_youngs_modulus = 0, static_poisson_ratio = 0;  // static test, strength boxes
  double weibull_shape = 0;
  std::size_t elements = 0;
  double build_seconds = 0, fit_seconds = 0;
  int tests = 0;
};

double to_deg(double rad) { return rad * 180 / std::numbers::pi; }

std::string fmt_value(Property p, double v) {
  return p == Property::kYoungsModulus ? fmt::format("{:.1f} GPa", v / 1e9)
                                       : fmt::format("{:.3f}", v);
}

// The calibrated materials file: the input with each phase's beam E and D replaced.
std::string calibrated_toml(const std::string& materials_path, const std::vector<PhaseResult>& r,
                            const std::vector<StrengthResult>& sr, const std::string& config_name,
                            const Settings& s) {
  toml::table tbl;
  try {
    tbl = toml::parse_file(materials_path);
  } catch (const toml::parse_error& e) {
    throw FileError(fmt::format("{}: {}", materials_path, e.description()));
  }
  auto* sources = tbl["sources"].as_table();
  if (sources == nullptr) {
    tbl.insert("sources", toml::table{});
    sources = tbl["sources"].as_table();
  }
  sources->insert_or_assign(
      "clinker_calibration",
      fmt::format("clinker calibrate material {} (preset {}, {} {}x{}x{} um boxes, {} replicas, "
                  "optimizer {}): beam E and D fitted to the static virtual uniaxial test{}",
                  config_name, s.preset, s.microstructure, s.box[0] * 1e6, s.box[1] * 1e6,
                  s.box[2] * 1e6, s.replicas, s.optimizer,
                  sr.empty()
                      ? std::string()
                      : fmt::format("; Eq. (1) thresholds fitted to sigma_max of the "
                                    "quasi-static compression test ({:.4g}x{:.4g}x{:.4g} um boxes, "
                                    "{} replicas, {:g} 1/s, optimizer {})",
                                    s.strength_box[0] * 1e6, s.strength_box[1] * 1e6,
                                    s.strength_box[2] * 1e6, s.strength_replicas,
                                    -s.compression.strain_rate, s.strength_optimizer)));
  for (const auto& p : r) {
    auto* dem = tbl["phases"][p.phase]["dem"].as_table();
    if (dem == nullptr) {
      throw ConfigError(
          fmt::format("{}: no [phases.{}.dem] to calibrate", materials_path, p.phase));
    }
    dem->insert_or_assign("source", "clinker_calibration");
    dem->insert_or_assign("beam_youngs_modulus",
                          fmt::format("{:.6g} GPa", p.fit.beam_youngs_modulus / 1e9));
    dem->insert_or_assign("beam_diameter", fmt::format("{:.6g} um", p.fit.beam_diameter * 1e6));
    // Always written: the samples were calibrated with this nu^b, whichever default gave it.
    // Six significant digits, like the values above (a string: toml++ would print 17 digits).
    dem->insert_or_assign("beam_poisson_ratio", fmt::format("{:.6g}", p.fit.beam_poisson_ratio));
  }
  for (const auto& p : sr) {
    auto* dem = tbl["phases"][p.phase]["dem"].as_table();
    CLINKER_CHECK(dem != nullptr);
    dem->insert_or_assign("strain_threshold", p.fit.strain_threshold);
    dem->insert_or_assign("bending_threshold",
                          fmt::format("{:.6g} deg", to_deg(p.fit.bending_threshold)));
    dem->insert_or_assign("weibull_shape", p.fit.weibull_shape);
  }
  std::ostringstream out;
  out << "# Calibrated by `clinker calibrate material` from " << materials_path << "\n"
      << "# (see [sources].clinker_calibration). Only beam_youngs_modulus, beam_diameter and\n"
      << "# beam_poisson_ratio (written even when held) of the calibrated phases differ from the\n"
      << "# input"
      << (sr.empty() ? "; strength parameters are unchanged.\n\n"
                     : ", and strain_threshold, bending_threshold and weibull_shape\n# of the "
                       "phases whose strength was calibrated (held ones keep their values).\n\n")
      << tbl << "\n";
  return out.str();
}

// The strength target of one phase: Table A2's sigma_max, or (with a strength ratio, for every
// phase after the first) the first phase's achieved strength divided by the ratio of the
// cleavage energies (or its square root): then the ratio wins over the phase's own sigma_max.
calibrate::StrengthTarget strength_target(const Settings& s, const Materials& m, const Phase& p,
                                          const std::vector<StrengthResult>& done) {
  if (!p.dem_macro || !(p.dem_macro->ultimate_strength > 0)) {
    throw ConfigError(
        fmt::format("{}: phase {} has no [phases.{}.dem_macro] ultimate_strength (Table A2 target)",
                    m.path, p.id, p.id));
  }
  calibrate::StrengthTarget t;
  t.value = p.dem_macro->ultimate_strength;
  t.source = "Table A2 macroscopic sigma_max";
  // Our choice where Table A2 gives no error: 5 % of the target (the residual aim).
  double relative = s.strength_target.tolerance ? *s.strength_target.tolerance / t.value : 0.05;
  if (!s.ratio_basis.empty() && !done.empty()) {
    const Phase* first = m.phase(done.front().phase);
    if (!first || !first->md || !first->md->cleavage_energy || !p.md || !p.md->cleavage_energy) {
      throw ConfigError(fmt::format(
          "{}: targets.strength_ratio needs the cleavage energies of {} and {} (Table A1)", m.path,
          done.front().phase, p.id));
    }
    double ratio = first->md->cleavage_energy->value / p.md->cleavage_energy->value;
    if (s.ratio_basis == "griffith") ratio = std::sqrt(ratio);
    t.value = done.front().fit.achieved.strength / ratio;
    t.source = fmt::format("{} sigma_max / {:.4f} (ratio of the Table A1 cleavage energies{})",
                           done.front().phase, ratio,
                           s.ratio_basis == "griffith" ? ", square root (Griffith)" : "");
  }
  t.tolerance = relative * t.value;
  t.weight = s.strength_target.weight;
  return t;
}

// The target ratio R = W_f(first) / W_f(phase) and its tolerance: the given value, or the ratio
// of the Table A1 cleavage energies (fracture energy 2 gamma: the 2 cancels) with the tolerance
// propagated from their errors, R sqrt((d1/g1)^2 + (d2/g2)^2).
std::array<double, 2> fracture_ratio(const Settings& s, const Materials& m,
                                     const std::string& first, const std::string& phase,
                                     std::string* source) {
  double value = 0, tol = 0;
  if (s.fracture_ratio_value) {
    value = *s.fracture_ratio_value;
    if (source) *source = "targets.fracture_energy_ratio.value";
  } else {
    const Phase* a = m.phase(first);
    const Phase* b = m.phase(phase);
    if (!a || !a->md || !a->md->cleavage_energy || !b || !b->md || !b->md->cleavage_energy) {
      throw ConfigError(fmt::format(
          "{}: targets.fracture_energy_ratio needs the cleavage energies of {} and {} (Table "
          "A1), or targets.fracture_energy_ratio.value",
          m.path, first, phase));
    }
    const auto& ga = *a->md->cleavage_energy;
    const auto& gb = *b->md->cleavage_energy;
    value = ga.value / gb.value;
    const double ea = ga.error.value_or(0) / ga.value, eb = gb.error.value_or(0) / gb.value;
    tol = value * std::sqrt(ea * ea + eb * eb);
    if (source) {
      *source = fmt::format("{} W_f / {:.4f} (Table A1 cleavage energies {:.0f} / {:.0f} mJ/m^2)",
                            first, value, ga.value * 1e3, gb.value * 1e3);
    }
  }
  if (s.fracture_ratio_tolerance) tol = *s.fracture_ratio_tolerance;
  if (!(tol > 0)) tol = 0.05 * value;  // our choice when no error is known: 5 %
  return {value, tol};
}

// The work-of-fracture target of a later phase: the first phase's achieved W_f over the ratio.
calibrate::StrengthTarget fracture_target(const Settings& s, const Materials& m, const Phase& phase,
                                          const std::vector<StrengthResult>& done) {
  const StrengthResult& first = done.front();
  CLINKER_CHECK(first.has_tension);
  calibrate::StrengthTarget t;
  t.property = calibrate::StrengthProperty::kWorkOfFracture;
  const auto [ratio, tol] = fracture_ratio(s, m, first.phase, phase.id, &t.source);
  t.value = first.tension.work_of_fracture / ratio;
  t.tolerance = t.value * tol / ratio;
  t.weight = s.fracture_ratio_weight;
  return t;
}

StrengthResult calibrate_strength(const Settings& s, const Materials& m, const Phase& phase,
                                  const PhaseResult& elastic,
                                  const std::vector<StrengthResult>& done) {
  StrengthResult r;
  r.phase = phase.id;
  r.weibull_shape = phase.dem->weibull_shape;
  const bool first = done.empty();
  std::vector<calibrate::StrengthTarget> targets{strength_target(s, m, phase, done)};
  if (s.fracture_ratio && !first) targets.push_back(fracture_target(s, m, phase, done));
  if (s.scatter) {
    calibrate::StrengthTarget t;
    t.property = calibrate::StrengthProperty::kStrengthScatter;
    t.value = s.scatter_value;
    // Our choice without a given tolerance: the standard error of a sample coefficient of
    // variation from n normal replicas, CV / sqrt(2 (n - 1)): a closer match is noise.
    t.tolerance =
        s.scatter_tolerance.value_or(s.scatter_value / std::sqrt(2.0 * (s.strength_replicas - 1)));
    t.weight = s.scatter_weight;
    t.source = "targets.strength_scatter.value";
    targets.push_back(t);
  }
  const calibrate::StrengthTarget& target = targets.front();
  std::vector<fracture::BuildOptions> opts;
  for (int k = 0; k < s.strength_replicas; ++k) {
    opts.push_back(builder_options(s, s.materials_path, s.microstructure, phase.id, phase.id,
                                   s.seed + k, &s.strength_box));
  }
  calibrate::StrengthModel model(opts, s.compression, elastic.fit.beam_youngs_modulus,
                                 elastic.fit.beam_diameter, elastic.fit.beam_poisson_ratio);
  model.set_threads(s.threads);
  model.set_tension_options(s.tension);
  r.elements = model.sample(0).element_count();
  r.build_seconds = model.build_seconds();
  r.static_youngs_modulus = model.static_youngs_modulus();
  r.static_poisson_ratio = model.static_poisson_ratio();
  calibrate::ThresholdPoint fixed{phase.dem->strain_threshold, phase.dem->bending_threshold,
                                  phase.dem->weibull_shape};
  std::vector<calibrate::ThresholdParameterSpec> free;
  for (int i = 0; i < 3; ++i) {
    double start = s.threshold_start[i].value_or(fixed[i]);
    if (threshold_is_free(s, i, first)) {
      start = std::clamp(start, s.threshold_lower[i], s.threshold_upper[i]);
      free.push_back({static_cast<calibrate::ThresholdParameter>(i), start, s.threshold_lower[i],
                      s.threshold_upper[i]});
    }
    fixed[i] = start;
  }
  std::cout << fmt::format(
      "\n{} strength: {} elements per sample ({:.0f}x{:.0f}x{:.0f} um), {} replica(s), "
      "compression between walls at {:g} 1/s, local damping {:g}, E^b = {:.4g} GPa, D^b = {:.4g} "
      "um; target sigma_max = {:.3f} ± {:.3f} GPa ({})\n",
      phase.id, r.elements, s.strength_box[0] * 1e6, s.strength_box[1] * 1e6,
      s.strength_box[2] * 1e6, model.replicas(), -s.compression.strain_rate,
      s.compression.local_damping, elastic.fit.beam_youngs_modulus / 1e9,
      elastic.fit.beam_diameter * 1e6, target.value / 1e9, target.tolerance / 1e9, target.source);
  for (std::size_t i = 1; i < targets.size(); ++i) {
    const auto& t = targets[i];
    std::cout << fmt::format("  target {} = {:.5g} ± {:.3g} ({})\n",
                             calibrate::kStrengthPropertyNames[int(t.property)], t.value,
                             t.tolerance, t.source);
  }
  std::cout << fmt::format("  free: {}\n",
                           free_names(s, first).empty() ? "none" : free_names(s, first));
  const auto t0 = std::chrono::steady_clock::now();
  r.fit = calibrate::fit_thresholds(model, targets, free, fixed,
                                    calibrate::find_optimizer(s.strength_optimizer), s.strength_fit,
                                    true);
  r.weibull_shape = r.fit.weibull_shape;
  r.fit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.fit.has_tension) {
    r.tension = r.fit.tension;
    r.has_tension = true;
  } else if (s.tension_test) {
    r.tension = model.tension(
        {r.fit.strain_threshold, r.fit.bending_threshold, r.fit.weibull_shape}, s.tension);
    r.has_tension = true;
  }
  // Tests run by every rank together (each rank ran its share; the centres on all).
  r.tests = s.strength_fit.mpi != nullptr ? s.strength_fit.mpi->sum(model.tests_run())
                                          : model.tests_run();
  std::cout << fmt::format("  {}: {} ({}), {} virtual tests, {:.1f} s per test, fit {:.1f} s\n",
                           r.fit.summary.optimizer.empty() ? "none" : r.fit.summary.optimizer,
                           r.fit.summary.termination, r.fit.summary.message, r.tests,
                           model.test_seconds() / std::max(1, model.tests_run()), r.fit_seconds);
  return r;
}

void write_atomically(const std::filesystem::path& path, const std::string& text) {
  auto tmp = path;
  tmp += ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw FileError(fmt::format("{}: cannot write", tmp.string()));
    f << text;
    if (!f) throw FileError(fmt::format("{}: write failed", tmp.string()));
  }
  std::filesystem::rename(tmp, path);
}

// Silences std::cout on ranks other than 0 for its lifetime (rank 0 alone prints).
class QuietRank {
 public:
  explicit QuietRank(const MpiSession& mpi) : quiet_(mpi.rank() != 0) {
    if (quiet_) std::cout.setstate(std::ios::badbit);
  }
  ~QuietRank() {
    if (quiet_) std::cout.clear();
  }
  QuietRank(const QuietRank&) = delete;
  QuietRank& operator=(const QuietRank&) = delete;

 private:
  bool quiet_;
};

void run(const Options& o) {
  const auto t0 = std::chrono::steady_clock::now();
  // Under mpirun every rank runs the same fits on the same samples; simultaneous evaluations
  // (the ceres_lm Jacobian, the sensitivity matrices) are shared among the ranks
  // (calibrate/parallel.h). Rank 0 alone prints and writes.
  MpiSession mpi;
  QuietRank quiet(mpi);
  auto doc = config::Document::from_file(o.config_path);
  for (const auto& a : o.config.overrides) doc.apply_override(a);
  const auto dir = std::filesystem::path(o.config_path).parent_path();
  Settings s = read_settings(doc, dir);
  doc.finish();
  if (s.threads == 0) s.threads = std::max(1, omp_get_max_threads() / mpi.size());
  s.fit.mpi = &mpi;
  s.strength_fit.mpi = &mpi;
  if (o.config.print_config) {
    std::cout << doc.resolved_toml() << '\n';
    return;
  }
  const std::filesystem::path out_toml(o.output);
  std::filesystem::path out_h5 = out_toml;
  out_h5.replace_extension(".h5");
  // Every rank checks (so that every rank stops on a bad path), rank 0 alone writes.
  check_output_directory(out_toml);
  Materials m = load_materials(s.materials_path);
  const auto& optimizer = calibrate::find_optimizer(s.optimizer);

  std::cout << fmt::format(
      "clinker calibrate material: preset {}, targets from {}\n  samples: {} boxes "
      "{:.0f}x{:.0f}x{:.0f} um, {} replica(s) (seeds {}..{}), strain {:g}; optimizer {}; {} "
      "thread(s) across replicas{}\n",
      s.preset, s.materials_path, s.microstructure, s.box[0] * 1e6, s.box[1] * 1e6, s.box[2] * 1e6,
      s.replicas, s.seed, s.seed + s.replicas - 1, s.strain, s.optimizer, s.threads,
      mpi.size() > 1
          ? fmt::format("; {} MPI ranks share simultaneous evaluations (ceres_lm Jacobians, "
                        "sensitivities)",
                        mpi.size())
          : std::string());
  for (const auto& n : s.notes) std::cout << "  note: " << n << '\n';

  std::vector<PhaseResult> results;
  std::vector<StrengthResult> strength;
  fracture::UniaxialTestOptions test;
  test.strain = s.strain;
  for (const auto& id : s.phases) {
    const Phase* phase = m.phase(id);
    if (phase == nullptr || !phase->dem) {
      throw ConfigError(fmt::format("{}: calibration.phases: {} has no [phases.{}.dem] in {}",
                                    o.config_path, id, id, s.materials_path));
    }
    PhaseResult pr;
    pr.phase = id;
    auto targets = preset_targets(s, m, *phase);
    std::vector<fracture::BuildOptions> opts;
    for (int r = 0; r < s.replicas; ++r) {
      opts.push_back(builder_options(s, s.materials_path, s.microstructure, id, id, s.seed + r));
    }
    pr.beam_poisson_ratio = opts[0].beam_classes[0].poisson_ratio;
    calibrate::ElasticModel model(opts, test, pr.beam_poisson_ratio);
    model.set_threads(s.threads);
    pr.elements = model.sample(0).element_count();
    pr.build_seconds = model.build_seconds();
    calibrate::BeamValues fixed{phase->dem->beam_youngs_modulus, phase->dem->beam_diameter,
                                pr.beam_poisson_ratio};
    std::vector<FreeParameter> free;
    for (int i = 0; i < 3; ++i) {
      double start = s.start[i].value_or(fixed[i]);
      if (s.free[i]) {
        start = std::clamp(start, s.lower[i], s.upper[i]);
        free.push_back({static_cast<BeamParameter>(i), start, s.lower[i], s.upper[i]});
      }
      fixed[i] = start;
    }
    std::cout << fmt::format(
        "\n{}: {} elements per sample, beam nu^b = {:.3g} ({}), {} free "
        "parameter(s), {} target(s)\n",
        id, pr.elements, fixed[2], s.free[2] ? "start" : "fixed", free.size(), targets.size());
    const auto tf = std::chrono::steady_clock::now();
    pr.fit = calibrate::fit_elastic(model, targets, free, fixed, optimizer, s.fit, true);
    // nu reachable by D^b within its bounds (nu does not depend on E^b: K scales with it).
    pr.d_bounds = {s.lower[1], s.upper[1]};
    const double e_b = pr.fit.beam_youngs_modulus, nu_b = pr.fit.beam_poisson_ratio;
    pr.nu_range = {model.evaluate(e_b, s.upper[1], nu_b).poisson_ratio,
                   model.evaluate(e_b, s.lower[1], nu_b).poisson_ratio};
    pr.fit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tf).count();
    pr.solves = model.solves();
    std::cout << fmt::format(
        "  {}: {} ({}), {} evaluations, {} solves of {} samples, build {:.1f} s, fit {:.1f} s\n",
        pr.fit.summary.optimizer, pr.fit.summary.termination, pr.fit.summary.message,
        model.evaluations(), model.solves(), model.replicas(), pr.build_seconds, pr.fit_seconds);

    if (s.strength) {
      strength.push_back(calibrate_strength(s, m, *phase, pr, strength));
    }
    results.push_back(std::move(pr));
  }
  // The fits are done (the last collective step); the report, the multi-phase check and the
  // files are rank 0's.
  if (mpi.rank() != 0) return;

  // The calibrated file, first as .tmp: the multi-phase check builds from it.
  const std::string toml_text =
      calibrated_toml(s.materials_path, results, strength,
                      std::filesystem::path(o.config_path).filename().string(), s);
  auto toml_tmp = out_toml;
  toml_tmp += ".tmp";
  write_atomically(toml_tmp, toml_text);
  load_materials(toml_tmp);  // it must read back

  // Report.
  bool all_pass = true;
  std::cout
      << "\nCalibrated beam parameters (± from the LM covariance where the method gives it):\n";
  for (const auto& p : results) {
    const auto& f = p.fit;
    auto se = [&](BeamParameter b) -> std::string {
      for (std::size_t i = 0; i < f.free.size(); ++i) {
        if (f.free[i].parameter == b) {
          if (f.summary.standard_errors.empty()) return " (free)";
          if (!std::isfinite(f.summary.standard_errors[i])) return " (free, no standard error)";
          const double v = calibrate::in_display_unit(b, f.summary.standard_errors[i]);
          const std::string_view unit = calibrate::kParameterUnits[static_cast<int>(b)];
          return fmt::format(" ± {:.3g}{}{} (free)", v, unit.empty() ? "" : " ", unit);
        }
      }
      return " (fixed)";
    };
    std::cout << fmt::format(
        "  {:<5} E^b = {:.4g} GPa{}   D^b = {:.4g} um{}   nu^b = {:.4g}{}\n", p.phase,
        f.beam_youngs_modulus / 1e9, se(BeamParameter::kYoungsModulus), f.beam_diameter * 1e6,
        se(BeamParameter::kDiameter), f.beam_poisson_ratio, se(BeamParameter::kPoissonRatio));
  }
  std::cout << fmt::format("\n  {:<5} {:<15} {:>12} {:>12} {:>18} {:>9} {:>7}  {}\n", "phase",
                           "property", "target", "tolerance", "achieved ± sd", "error", "pass",
                           "source");
  for (const auto& p : results) {
    for (std::size_t k = 0; k < p.fit.targets.size(); ++k) {
      const auto& t = p.fit.targets[k];
      double a = p.fit.achieved.mean(t.property), sd = p.fit.achieved.sd(t.property);
      bool ok = p.fit.pass[k];
      all_pass = all_pass && ok;
      std::cout << fmt::format(
          "  {:<5} {:<15} {:>12} {:>12} {:>18} {:>8.2f}% {:>7}  {}\n", p.phase,
          calibrate::kPropertyNames[static_cast<int>(t.property)], fmt_value(t.property, t.value),
          fmt_value(t.property, t.tolerance),
          fmt_value(t.property, a) + " ± " +
              (t.property == Property::kYoungsModulus ? fmt::format("{:.1f}", sd / 1e9)
                                                      : fmt::format("{:.3f}", sd)),
          100 * (a - t.value) / t.value, ok ? "yes" : "NO", t.source);
    }
  }
  std::cout << "\n  Reachable nu (beam lattice, D^b within its bounds at the calibrated nu^b; "
               "E^b does not change nu):\n";
  for (const auto& p : results) {
    std::cout << fmt::format("  {:<5} nu in [{:.3f}, {:.3f}] for D^b in [{:.3g}, {:.3g}] um\n",
                             p.phase, p.nu_range[0], p.nu_range[1], p.d_bounds[1] * 1e6,
                             p.d_bounds[0] * 1e6);
  }
  std::cout << "\n  Sensitivities d ln(property) / d ln(parameter) and conditioning:\n";
  for (const auto& p : results) {
    for (std::size_t k = 0; k < p.fit.targets.size(); ++k) {
      std::string row =
          fmt::format("  {:<5} {:<15}", p.phase,
                      calibrate::kPropertyNames[static_cast<int>(p.fit.targets[k].property)]);
      for (std::size_t i = 0; i < p.fit.free.size(); ++i) {
        row += fmt::format("  d/d ln {} = {:+.4g}",
                           calibrate::kParameterNames[static_cast<int>(p.fit.free[i].parameter)],
                           p.fit.sensitivity[k][i]);
      }
      std::cout << row << '\n';
    }
    // A free parameter that moves no target: the fit cannot identify it (nu^b with
    // Euler-Bernoulli beams acts through the torsion term only; docs/calibration.md). The bound
    // 0.01 is our choice: a 1 % change of the parameter then moves no target by 0.01 %, far
    // below any tolerance a target file gives.
    for (std::size_t i = 0; i < p.fit.free.size(); ++i) {
      double largest = 0;
      for (const auto& row : p.fit.sensitivity) largest = std::max(largest, std::abs(row[i]));
      if (largest < 1e-2) {
        const auto name = calibrate::kParameterNames[static_cast<int>(p.fit.free[i].parameter)];
        std::cout << fmt::format(
            "  {:<5} warning: {} barely moves any target (largest |d ln A / d ln p| = {:.2g}): "
            "these targets do not identify it; hold it (parameters.{}.free = false)\n",
            p.phase, name, largest, name);
      }
    }
    std::string sv;
    for (double v : p.fit.singular_values) sv += fmt::format(" {:.3g}", v);
    double cond = p.fit.singular_values.back() > 0
                      ? p.fit.singular_values.front() / p.fit.singular_values.back()
                      : INFINITY;
    std::cout << fmt::format(
        "  {:<5} singular values of the scaled Jacobian:{} (condition {:.3g})\n", p.phase, sv,
        cond);
  }

  // Multi-phase check: the polycrystal_amorphous sample built from the calibrated file.
  std::vector<double> mp_e, mp_nu;
  double voigt = 0, reuss = 0;
  std::string mp_note;
  if (s.multiphase_check) {
    const Phase* cr = m.phase(s.multiphase_crystalline);
    const Phase* am = m.phase(s.multiphase_amorphous);
    auto achieved_e = [&](const std::string& id) -> std::optional<double> {
      for (const auto& p : results)
        if (p.phase == id) return p.fit.achieved.youngs_modulus;
      return std::nullopt;
    };
    auto ec = achieved_e(s.multiphase_crystalline), ea = achieved_e(s.multiphase_amorphous);
    if (cr && am && ec && ea) {
      for (int r = 0; r < s.replicas; ++r) {
        auto opt = builder_options(s, toml_tmp.string(), "polycrystal_amorphous",
                                   s.multiphase_crystalline, s.multiphase_amorphous, s.seed + r);
        auto sample = fracture::build_sample(opt);
        auto res = fracture::uniaxial_test(sample, test);
        mp_e.push_back(res.youngs_modulus);
        mp_nu.push_back(res.poisson_ratio);
      }
      double fa = am->dem_macro ? am->dem_macro->volume_fraction : 0.22;
      voigt = (1 - fa) * *ec + fa * *ea;
      reuss = 1 / ((1 - fa) / *ec + fa / *ea);
      double me = 0, mn = 0;
      for (double v : mp_e) me += v / static_cast<double>(mp_e.size());
      for (double v : mp_nu) mn += v / static_cast<double>(mp_nu.size());
      std::cout << fmt::format(
          "\n  Multi-phase check ({} with {} {:.0f} %, calibrated beams, same boxes): E = {:.1f} "
          "GPa, nu = {:.3f}; single-phase results give Reuss-Voigt [{:.1f}, {:.1f}] GPa "
          "({:+.1f} % from Voigt).\n  The interface beams (harmonic-mean E, the smaller D) and "
          "the amorphous packing are not calibrated, so a difference is expected.\n",
          s.multiphase_crystalline, s.multiphase_amorphous, 100 * fa, me / 1e9, mn, reuss / 1e9,
          voigt / 1e9, 100 * (me - voigt) / voigt);
    } else {
      mp_note = "skipped: both multiphase phases must be calibrated in this run";
      std::cout << "\n  Multi-phase check " << mp_note << '\n';
    }
  }

  // Strength and fracture energy.
  std::vector<double> mp_strength;
  if (strength.empty()) {
    std::cout << "\n  NOT calibrated: ultimate strength and fracture energy (no strength "
                 "target);\n  the thresholds eps_th, theta_th and the "
                 "Weibull k stay at the input file's values.\n";
  } else {
    std::cout
        << "\n  Strength parameters (eps_th, theta_th: Weibull means; * free, the others held "
           "at the input file's values):\n";
    for (const auto& p : strength) {
      const auto& f = p.fit;
      auto mark = [&](calibrate::ThresholdParameter t) {
        for (const auto& x : f.free)
          if (x.parameter == t) return "*";
        return " ";
      };
      std::cout << fmt::format(
          "  {:<5} eps_th = {:.5g}{}   theta_th = {:.5g} deg{}   k = {:.4g}{}\n", p.phase,
          f.strain_threshold, mark(calibrate::ThresholdParameter::kStrainThreshold),
          to_deg(f.bending_threshold), mark(calibrate::ThresholdParameter::kBendingThreshold),
          f.weibull_shape, mark(calibrate::ThresholdParameter::kWeibullShape));
    }
    std::cout << fmt::format("\n  {:<5} {:<18} {:>12} {:>11} {:>22} {:>8} {:>5}  {}\n", "phase",
                             "property", "target", "tolerance", "achieved ± sd", "error", "pass",
                             "source");
    auto num = [](calibrate::StrengthProperty q, double v) {
      switch (q) {
        case calibrate::StrengthProperty::kUltimateStrength:
          return fmt::format("{:.3f}", v / 1e9);
        case calibrate::StrengthProperty::kWorkOfFracture:
          return fmt::format("{:.1f}", v);
        default:
          return fmt::format("{:.4f}", v);
      }
    };
    auto show = [&](calibrate::StrengthProperty q, double v) {
      const char* unit = q == calibrate::StrengthProperty::kUltimateStrength ? " GPa"
                         : q == calibrate::StrengthProperty::kWorkOfFracture ? " J/m^2"
                                                                             : "";
      return num(q, v) + unit;
    };
    for (const auto& p : strength) {
      const auto& f = p.fit;
      all_pass = all_pass && f.pass;
      for (std::size_t i = 0; i < f.targets.size(); ++i) {
        const auto& t = f.targets[i];
        const auto q = t.property;
        std::cout << fmt::format(
            "  {:<5} {:<18} {:>12} {:>11} {:>22} {:>7.2f}% {:>5}  {}\n", p.phase,
            calibrate::kStrengthPropertyNames[int(q)], show(q, t.value), show(q, t.tolerance),
            show(q, f.values[i]) + " ± " + num(q, f.value_sd[i]),
            100 * (f.values[i] - t.value) / t.value, f.passes[i] ? "yes" : "NO", t.source);
      }
    }
    std::cout
        << "\n  Sensitivities d ln(property) / d ln(parameter) (central differences, step ±5 %) "
           "and conditioning:\n";
    for (const auto& p : strength) {
      const auto& f = p.fit;
      for (std::size_t i = 0; i < f.jacobian.size(); ++i) {
        std::string row =
            fmt::format("  {:<5} {:<18}", p.phase,
                        calibrate::kStrengthPropertyNames[int(f.targets[i].property)]);
        for (std::size_t j = 0; j < f.free.size(); ++j) {
          row +=
              fmt::format("  d/d ln {} = {:+.3f}",
                          calibrate::kThresholdNames[int(f.free[j].parameter)], f.jacobian[i][j]);
        }
        std::cout << row << '\n';
      }
      if (!f.singular_values.empty()) {
        std::string sv;
        for (double v : f.singular_values) sv += fmt::format(" {:.3g}", v);
        const double cond = f.singular_values.back() > 0
                                ? f.singular_values.front() / f.singular_values.back()
                                : INFINITY;
        std::cout << fmt::format(
            "  {:<5} singular values of the scaled Jacobian d r / d ln p:{} (condition {:.3g})\n",
            p.phase, sv, cond);
      }
    }
    std::cout << "\n  Dynamic elastic check (E, nu of the compression test's initial slope against "
                 "the static test\n  of the same boxes; wall friction and the rough end faces make "
                 "them differ, by 4-10 %: docs/calibration.md):\n";
    for (const auto& p : strength) {
      const auto& f = p.fit;
      std::cout << fmt::format(
          "  {:<5} E {:.1f} GPa (static {:.1f}), nu {:.3f} (static {:.3f}); peak strain {:.4f}; "
          "{:.1f} s per test\n",
          p.phase, f.achieved.youngs_modulus / 1e9, p.static_youngs_modulus / 1e9,
          f.achieved.poisson_ratio, p.static_poisson_ratio, f.achieved.peak_strain,
          f.achieved.seconds_per_test);
    }
    bool any_tension = false;
    for (const auto& p : strength) any_tension = any_tension || p.has_tension;
    if (any_tension) {
      std::cout << fmt::format(
          "\n  Tension (glued rigid platens, {:g} 1/s, to separation) at the calibrated "
          "thresholds:\n  {:<5} {:>22} {:>26} {:>28}\n",
          s.tension.strain_rate, "phase", "sigma_t ± sd [GPa]", "work of fracture [J/m^2]",
          "broken-beam energy [J/m^2]");
      for (const auto& p : strength) {
        if (!p.has_tension) continue;
        const auto& t = p.tension;
        std::cout << fmt::format(
            "  {:<5} {:>22} {:>26} {:>28}\n", p.phase,
            fmt::format("{:.3f} ± {:.3f}", t.strength / 1e9, t.strength_sd / 1e9),
            fmt::format("{:.4g} ± {:.2g}", t.work_of_fracture, t.work_of_fracture_sd),
            fmt::format("{:.4g} ± {:.2g}", t.broken_energy, t.broken_energy_sd));
      }
    }
    // Multi-phase strength: the polycrystal_amorphous sample from the calibrated file.
    if (s.multiphase_check) {
      bool both = false, one = false;
      for (const auto& p : strength) {
        one = one || p.phase == s.multiphase_crystalline;
        both = both || p.phase == s.multiphase_amorphous;
      }
      if (one && both) {
        for (int r = 0; r < s.strength_replicas; ++r) {
          auto opt = builder_options(s, toml_tmp.string(), "polycrystal_amorphous",
                                     s.multiphase_crystalline, s.multiphase_amorphous, s.seed + r,
                                     &s.strength_box);
          auto res = fracture::run_platen_test(fracture::build_sample(opt), s.compression);
          mp_strength.push_back(res.peak_stress);
        }
        double mean = 0, sd = 0;
        for (double v : mp_strength) mean += v / double(mp_strength.size());
        for (double v : mp_strength) sd += (v - mean) * (v - mean);
        sd = mp_strength.size() > 1 ? std::sqrt(sd / double(mp_strength.size() - 1)) : 0;
        std::cout << fmt::format(
            "\n  Multi-phase strength ({} with {} amorphous, calibrated file, same boxes): "
            "sigma_max = {:.3f} ± {:.3f} GPa ({} replicas); reported, not fitted.\n",
            s.multiphase_crystalline, s.multiphase_amorphous, mean / 1e9, sd / 1e9,
            mp_strength.size());
      }
    }
  }
  const Phase* c3s = m.phase("C3S");
  const Phase* c3a = m.phase("C3A");
  if (c3s && c3a && c3s->dem_macro && c3a->dem_macro && c3s->md && c3a->md &&
      c3s->md->cleavage_energy && c3a->md->cleavage_energy) {
    double g = c3s->md->cleavage_energy->value / c3a->md->cleavage_energy->value;
    double sr = c3s->dem_macro->ultimate_strength / c3a->dem_macro->ultimate_strength;
    std::cout << fmt::format(
        "  Conflict in the targets (reported, not resolved): strength ratio C3S/C3A {:.2f} "
        "(Table A2) against\n  the cleavage-energy ratio {:.3f} (Table A1), or {:.3f} for "
        "Griffith's sqrt.\n",
        sr, g, std::sqrt(g));
    const StrengthResult *a = nullptr, *b = nullptr;
    for (const auto& p : strength) {
      if (p.phase == "C3S") a = &p;
      if (p.phase == "C3A") b = &p;
    }
    // Griffith, sigma = sqrt(E G / (pi a)) at one flaw size a: the fracture-energy ratio that
    // Table A2's strengths and moduli imply, G_1 / G_2 = (sigma_1 / sigma_2)^2 E_2 / E_1.
    const double e_ratio =
        c3a->dem_macro->youngs_modulus.value / c3s->dem_macro->youngs_modulus.value;
    std::cout << fmt::format(
        "  By Griffith (one flaw size) Table A2's strengths and moduli imply a fracture-energy "
        "ratio\n  (sigma_C3S/sigma_C3A)^2 E_C3A/E_C3S = {:.3f}, against the cleavage-energy ratio "
        "{:.3f}.\n",
        sr * sr * e_ratio, g);
    if (a && b) {
      std::cout << fmt::format("  Achieved: strength ratio {:.3f}",
                               a->fit.achieved.strength / b->fit.achieved.strength);
      if (a->has_tension && b->has_tension) {
        // Standard error of a ratio of replica means.
        const auto& ta = a->tension;
        const auto& tb = b->tension;
        const double na = double(ta.tests.size()), nb = double(tb.tests.size());
        const double ratio = ta.work_of_fracture / tb.work_of_fracture;
        const double se =
            ratio * std::hypot(ta.work_of_fracture_sd / (std::sqrt(na) * ta.work_of_fracture),
                               tb.work_of_fracture_sd / (std::sqrt(nb) * tb.work_of_fracture));
        std::cout << fmt::format(
            "; work-of-fracture ratio {:.3f} ± {:.3f} (replica standard error), broken-beam "
            "energy ratio {:.3f}, against the cleavage-energy ratio {:.3f} ({})",
            ratio, se, ta.broken_energy / tb.broken_energy, g,
            s.fracture_ratio ? "fitted: targets.fracture_energy_ratio"
                             : "reported, not fitted: set targets.fracture_energy_ratio");
      }
      std::cout << ".\n";
    }
  }

  // HDF5 with the fit, then both files into place.
  h5::Meta meta;
  meta.format = "clinker.material_calibration";
  meta.config = doc.resolved_toml();
  meta.seed = s.seed;
  meta.citations = {std::string(optimizer.citation),
                    "R. K. Mishra et al., En route to a multi-model scheme for clinker comminution "
                    "with chemical grinding aids (targets, Tables A1 and A2)"};
  h5::Writer w(out_h5, meta);
  w.write_strings("/calibration/phases", s.phases);
  w.write_strings("/calibration/materials_toml", std::vector<std::string>{toml_text});
  for (const auto& p : results) {
    const auto& f = p.fit;
    const std::string g = "/calibration/" + p.phase;
    w.write(g + "/beam_youngs_modulus", std::vector<double>{f.beam_youngs_modulus}, "Pa");
    w.write(g + "/beam_diameter", std::vector<double>{f.beam_diameter}, "m");
    w.write(g + "/beam_poisson_ratio", std::vector<double>{f.beam_poisson_ratio}, "1");
    std::vector<std::string> pn, pu;
    std::vector<double> pv;
    for (std::size_t i = 0; i < f.free.size(); ++i) {
      pn.emplace_back(calibrate::kParameterNames[static_cast<int>(f.free[i].parameter)]);
      pu.emplace_back(calibrate::kParameterSiUnits[static_cast<int>(f.free[i].parameter)]);
      pv.push_back(f.summary.parameters[i]);
    }
    w.write_strings(g + "/fit/parameter_names", pn);
    w.write_strings(g + "/fit/parameter_units", pu);
    w.write(g + "/fit/parameters", pv, "1");
    w.attribute(g + "/fit/parameters", "note", "in the units of /fit/parameter_units (SI)");
    if (!f.summary.standard_errors.empty())
      w.write(g + "/fit/standard_errors", f.summary.standard_errors, "1");
    w.write(g + "/fit/residuals", f.summary.residuals, "1");
    w.write(g + "/fit/singular_values", f.singular_values, "1");
    std::vector<double> sens;
    for (const auto& row : f.sensitivity) sens.insert(sens.end(), row.begin(), row.end());
    w.write(g + "/fit/sensitivity", sens, "1", {f.sensitivity.size(), f.free.size()});
    w.attribute(g + "/fit", "optimizer", f.summary.optimizer);
    w.attribute(g + "/fit", "termination", f.summary.termination);
    w.attribute(g + "/fit", "message", f.summary.message);
    w.attribute(g + "/fit", "iterations", static_cast<double>(f.summary.iterations));
    w.attribute(g + "/fit", "evaluations", static_cast<double>(f.summary.evaluations));
    w.attribute(g + "/fit", "seconds", f.summary.seconds);
    w.attribute(g + "/fit", "cost", f.summary.cost);
    std::vector<std::string> tn, ts;
    std::vector<double> tv, tt, tw, ta, tsd;
    std::vector<int64_t> tp;
    for (std::size_t k = 0; k < f.targets.size(); ++k) {
      const auto& t = f.targets[k];
      tn.emplace_back(calibrate::kPropertyNames[static_cast<int>(t.property)]);
      ts.push_back(t.source);
      tv.push_back(t.value);
      tt.push_back(t.tolerance);
      tw.push_back(t.weight);
      ta.push_back(f.achieved.mean(t.property));
      tsd.push_back(f.achieved.sd(t.property));
      tp.push_back(f.pass[k] ? 1 : 0);
    }
    w.write_strings(g + "/targets/property", tn);
    w.write_strings(g + "/targets/source", ts);
    w.write(g + "/targets/value", tv, "1");
    w.attribute(g + "/targets/value", "note", "E in Pa, nu dimensionless (as /targets/property)");
    w.write(g + "/targets/tolerance", tt, "1");
    w.write(g + "/targets/weight", tw, "1");
    w.write(g + "/targets/achieved", ta, "1");
    w.write(g + "/targets/achieved_sd", tsd, "1");
    w.write(g + "/targets/pass", tp, "1");
    w.write(g + "/replicas/youngs_modulus", f.achieved.youngs_modulus_replicas, "Pa");
    w.write(g + "/replicas/poisson_ratio", f.achieved.poisson_ratio_replicas, "1");
    w.write(g + "/reachable_poisson_ratio", std::vector<double>{p.nu_range[0], p.nu_range[1]}, "1");
    std::vector<double> hist;
    for (const auto& st : f.history) {
      hist.push_back(st.iteration);
      hist.insert(hist.end(), st.parameters.begin(), st.parameters.end());
      hist.push_back(st.cost);
      hist.push_back(st.seconds);
    }
    w.write(g + "/history", hist, "1", {f.history.size(), f.free.size() + 3});
    w.attribute(g + "/history", "columns",
                "iteration, free parameters (SI, as /fit/parameter_names), cost, elapsed s");
  }
  if (!mp_e.empty()) {
    w.write("/calibration/multiphase/youngs_modulus", mp_e, "Pa");
    w.write("/calibration/multiphase/poisson_ratio", mp_nu, "1");
    w.write("/calibration/multiphase/reuss_voigt", std::vector<double>{reuss, voigt}, "Pa");
  }
  for (const auto& p : strength) {
    const auto& f = p.fit;
    const std::string g = "/calibration/" + p.phase + "/strength";
    w.write(g + "/strain_threshold", std::vector<double>{f.strain_threshold}, "1");
    w.write(g + "/bending_threshold", std::vector<double>{f.bending_threshold}, "rad");
    w.write(g + "/weibull_shape", std::vector<double>{p.weibull_shape}, "1");
    std::vector<std::string> pn;
    for (const auto& x : f.free) pn.emplace_back(calibrate::kThresholdNames[int(x.parameter)]);
    w.write_strings(g + "/fit/parameter_names", pn);
    w.write(g + "/fit/parameters", f.summary.parameters, "1");
    w.attribute(g + "/fit/parameters", "note", "SI: strain threshold 1, bending threshold rad");
    std::vector<double> jac;
    for (const auto& row : f.jacobian) jac.insert(jac.end(), row.begin(), row.end());
    w.write(g + "/fit/sensitivity", jac, "1", {f.jacobian.size(), f.free.size()});
    w.attribute(g + "/fit/sensitivity", "note",
                "d ln(target property) / d ln(free parameter): rows /targets/property, columns "
                "/fit/parameter_names");
    w.write(g + "/fit/singular_values", f.singular_values, "1");
    w.attribute(g + "/fit", "optimizer", f.summary.optimizer);
    w.attribute(g + "/fit", "termination", f.summary.termination);
    w.attribute(g + "/fit", "message", f.summary.message);
    w.attribute(g + "/fit", "evaluations", static_cast<double>(f.summary.evaluations));
    w.attribute(g + "/fit", "seconds", p.fit_seconds);
    w.attribute(g + "/fit", "virtual_tests", static_cast<double>(p.tests));
    w.write(g + "/target/value", std::vector<double>{f.target.value}, "Pa");
    w.write(g + "/target/tolerance", std::vector<double>{f.target.tolerance}, "Pa");
    w.write(g + "/target/weight", std::vector<double>{f.target.weight}, "1");
    w.write_strings(g + "/target/source", std::vector<std::string>{f.target.source});
    w.write(g + "/target/achieved", std::vector<double>{f.achieved.strength}, "Pa");
    w.write(g + "/target/achieved_sd", std::vector<double>{f.achieved.strength_sd}, "Pa");
    w.write(g + "/target/pass", std::vector<int64_t>{f.passes.empty() || f.passes[0] ? 1 : 0}, "1");
    {
      std::vector<std::string> tn, ts;
      std::vector<double> tv, tt, tw, ta, tsd;
      std::vector<int64_t> tp;
      for (std::size_t i = 0; i < f.targets.size(); ++i) {
        tn.emplace_back(calibrate::kStrengthPropertyNames[int(f.targets[i].property)]);
        ts.push_back(f.targets[i].source);
        tv.push_back(f.targets[i].value);
        tt.push_back(f.targets[i].tolerance);
        tw.push_back(f.targets[i].weight);
        ta.push_back(f.values[i]);
        tsd.push_back(f.value_sd[i]);
        tp.push_back(f.passes[i] ? 1 : 0);
      }
      w.write_strings(g + "/targets/property", tn);
      w.write_strings(g + "/targets/source", ts);
      w.write(g + "/targets/value", tv, "1");
      w.attribute(g + "/targets/value", "note",
                  "SI per /targets/property: ultimate_strength Pa, work_of_fracture J/m^2, "
                  "strength_scatter 1 (sd / mean across replicas)");
      w.write(g + "/targets/tolerance", tt, "1");
      w.write(g + "/targets/weight", tw, "1");
      w.write(g + "/targets/achieved", ta, "1");
      w.write(g + "/targets/achieved_sd", tsd, "1");
      w.write(g + "/targets/pass", tp, "1");
    }
    w.write(g + "/replicas/ultimate_strength", f.achieved.strength_replicas, "Pa");
    std::vector<double> de, dn, sec;
    for (const auto& t : f.achieved.tests) {
      de.push_back(t.youngs_modulus);
      dn.push_back(t.poisson_ratio);
      sec.push_back(t.seconds);
    }
    w.write(g + "/replicas/dynamic_youngs_modulus", de, "Pa");
    w.write(g + "/replicas/dynamic_poisson_ratio", dn, "1");
    w.write(g + "/replicas/seconds", sec, "s");
    w.write(g + "/static_youngs_modulus", std::vector<double>{p.static_youngs_modulus}, "Pa");
    w.write(g + "/static_poisson_ratio", std::vector<double>{p.static_poisson_ratio}, "1");
    for (std::size_t k = 0; k < f.achieved.tests.size(); ++k) {
      std::vector<double> curve;
      for (const auto& pt : f.achieved.tests[k].curve) {
        curve.insert(curve.end(),
                     {pt.time, pt.strain, pt.stress, pt.lateral_strain, double(pt.broken)});
      }
      const std::string name = fmt::format("{}/curves/compression_{}", g, k);
      w.write(name, curve, "1", {f.achieved.tests[k].curve.size(), 5});
      w.attribute(name, "columns",
                  "time s, strain 1 (> 0 tension), stress Pa, lateral strain 1, "
                  "broken beams");
    }
    if (p.has_tension) {
      std::vector<double> st, wf, gb;
      for (const auto& t : p.tension.tests) {
        st.push_back(t.peak_stress);
        wf.push_back(t.work_of_fracture);
        gb.push_back(t.broken_energy_per_area);
      }
      w.write(g + "/tension/strength", st, "Pa");
      w.write(g + "/tension/work_of_fracture", wf, "J/m^2");
      w.write(g + "/tension/broken_energy_per_area", gb, "J/m^2");
    }
    std::vector<double> hist;
    for (const auto& st : f.history) {
      hist.push_back(st.iteration);
      hist.insert(hist.end(), st.parameters.begin(), st.parameters.end());
      hist.insert(hist.end(), st.values.begin(), st.values.end());
      hist.push_back(st.cost);
      hist.push_back(st.seconds);
    }
    w.write(g + "/history", hist, "1", {f.history.size(), f.free.size() + f.targets.size() + 3});
    w.attribute(g + "/history", "columns",
                "iteration, free parameters (SI, /fit/parameter_names), target properties (SI, "
                "/targets/property), cost, elapsed s");
  }
  if (!mp_strength.empty()) {
    w.write("/calibration/multiphase/ultimate_strength", mp_strength, "Pa");
  }
  if (strength.empty()) {
    w.write_strings("/calibration/not_calibrated",
                    std::vector<std::string>{"ultimate_strength: no target given",
                                             "fracture_energy: no target given"});
  }
  w.commit();
  std::filesystem::rename(toml_tmp, out_toml);
  std::cout << fmt::format(
      "\n  wrote {} and {} ({:.1f} s)\n", out_toml.string(), out_h5.string(),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  bool converged = true;
  for (const auto& p : results) converged = converged && p.fit.summary.termination != "failure";
  for (const auto& p : strength) converged = converged && p.fit.summary.termination != "failure";
  if (!all_pass || !converged) {
    throw FitFailedError(fmt::format(
        "clinker calibrate material: the fit did not reach every tolerance (see the table); {} "
        "holds the best point found",
        out_toml.string()));
  }
}

}  // namespace

void attach_calibrate_material(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.add_option("config", o->config_path, "Calibration config (TOML)")->required();
  app.add_option("-o,--output", o->output,
                 "Calibrated materials file (TOML); the fit goes to the same name with .h5")
      ->capture_default_str();
  add_config_options(app, o->config);
  app.callback([o] { run(*o); });
}

}  // namespace clinker::cli
