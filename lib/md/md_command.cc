// `clinker md <workflow> config.toml -o result.h5`: the atomistic stage on LAMMPS.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <iostream>
#include <numbers>

#include "cli/command.h"
#include "core/config.h"
#include "core/error.h"
#include "core/output_path.h"
#include "md/results.h"
#include "md/workflows.h"

namespace clinker::cli {
namespace {

namespace fs = std::filesystem;
using config::Range;
using config::Section;

struct MdOptions {
  ConfigOptions config;
  std::string config_path;
  std::string output;
  std::string into;
};

md::RelaxOptions read_relax(Section root) {
  md::RelaxOptions r;
  if (auto s = root.optional_section("relax")) {
    static constexpr std::string_view kBox[] = {"iso", "aniso", "tri"};
    r.box = s->string("box", "aniso", kBox);
    r.cycles = static_cast<int>(s->integer("cycles", Range::between(1, 20), 3));
  }
  return r;
}

md::ElasticOptions read_elastic(Section root) {
  md::ElasticOptions e;
  if (auto s = root.optional_section("elastic")) {
    // 1e-3: linear response to a fraction of a percent, yet stresses ~1e3 times the minimiser
    // and Ewald noise (our choice; docs/atomistic.md).
    e.strain = s->quantity("strain", "", Range{0.0, 0.05, false, true}, 1e-3);
  }
  return e;
}

// Two counts along the surface cell's a and b: repeats [na, nb] or grid sizes [ma, mb].
std::array<int, 2> count_pair(const Section& s, std::string_view key, std::array<int, 2> fallback,
                              std::string_view what) {
  const auto v = md::whole_numbers(s, key, Range::at_least(1),
                                   {double(fallback[0]), double(fallback[1])}, 2, what);
  return {v[0], v[1]};
}

std::array<int, 3> read_hkl(const Section& s) {
  const auto v =
      md::whole_numbers(s, "hkl", Range::any(), {0, 0, 1}, 3, "three Miller indices [h, k, l]");
  return {v[0], v[1], v[2]};
}

md::CleaveOptions read_cleave(Section root) {
  md::CleaveOptions c;
  if (auto s = root.optional_section("cleave")) {
    c.hkl = read_hkl(*s);
    c.layers = md::whole_numbers(*s, "layers", Range::at_least(1), {1, 2, 3, 4}, 0,
                                 "unit cells along the normal");
    c.vacuum =
        s->quantity_list("vacuum", "Angstrom", Range::positive(), std::vector<double>{15e-10});
    c.lateral = count_pair(*s, "lateral", {1, 1}, "two repeats [na, nb]");
    c.cut = s->quantity("cut", "", Range{0.0, 1.0, true, false}, 0.0);
  }
  return c;
}

md::MoleculeSpec read_molecule(const Section& s, const fs::path& config_dir) {
  md::MoleculeSpec m;
  m.id = s.string("molecule");
  m.smiles = s.string("smiles", std::string());
  if (auto f = s.optional_string("molecule_file")) {
    m.file = fs::path(*f).is_absolute() ? fs::path(*f) : config_dir / *f;
  }
  m.forcefield = s.string("molecular_forcefield", "cvff_aliphatic");
  return m;
}

md::AdsorbOptions read_adsorb(Section root, const fs::path& config_dir, bool required) {
  md::AdsorbOptions a;
  auto s = root.optional_section("adsorb");
  if (!s) {
    if (required) root.reject("adsorb", "clinker md adsorb needs an [adsorb] table with molecule");
    return a;
  }
  a.molecule = read_molecule(*s, config_dir);
  a.hkl = read_hkl(*s);
  a.layers = static_cast<int>(s->integer("layers", Range::at_least(1), 2));
  a.lateral = count_pair(*s, "lateral", {2, 2}, "two repeats [na, nb]");
  a.sites = count_pair(*s, "sites", {2, 2}, "two grid sizes [ma, mb]");
  a.orientations = static_cast<int>(s->integer("orientations", Range::between(1, 12), 1));
  // 2.5 A: about a hydrogen-bond O...H distance plus an O-H bond (our choice); the minimiser
  // finds the adsorbed geometry from there.
  a.height = s->quantity("height", "Angstrom", Range::positive(), 2.5e-10);
  a.vacuum = s->quantity("vacuum", "Angstrom", Range::positive(), 30e-10);
  a.cut = s->quantity("cut", "", Range{0.0, 1.0, true, false}, 0.0);
  // NVT at a temperature: the defaults of [agglomerate]; 1 fs is also about 1/9 of the O-H
  // stretch period (9 fs at 3600 cm^-1), short enough for velocity Verlet without constraints.
  a.temperature = s->quantity("temperature", "K", Range::non_negative(), 0.0);
  a.timestep = s->quantity("timestep", "s", Range{0.0, 5e-15, false, true}, 1e-15);
  a.equilibration = s->quantity("equilibration", "s", Range::non_negative(), 2e-12);
  a.block = s->quantity("block", "s", Range::positive(), 2e-12);
  a.blocks = static_cast<int>(s->integer("blocks", Range::between(2, 1000), 5));
  a.seed = static_cast<uint64_t>(s->integer("seed", Range::between(1, 900000000), 12345));
  return a;
}

struct AgglomerateConfig {
  md::AgglomerateOptions options;
  std::string surface = "dry";
  double temperature = 0;  // K
};

AgglomerateConfig read_agglomerate(Section root, const fs::path& config_dir) {
  AgglomerateConfig config;
  md::AgglomerateOptions& a = config.options;
  if (auto s = root.optional_section("agglomerate")) {
    static constexpr std::string_view kSurfaces[] = {"dry", "hydroxylated", "grinding_aid"};
    config.surface = s->string("surface", "dry", kSurfaces);
    a.surface = config.surface;
    if (config.surface == "grinding_aid") {
      a.molecule = read_molecule(*s, config_dir);
      a.dosage = s->quantity("dosage", "mg/m^2", Range::positive());
      a.film_density =
          s->quantity("film_density", "kg/m^3", Range{100.0, 3000.0, true, true}, 1000.0);
    }
    if (auto h = s->optional_section("hydroxylation")) {
      md::HydroxylationSpec spec;
      spec.cations = h->string_list("cations");
      spec.oxygens = h->string_list("oxygens");
      spec.hydroxyl_oxygen = h->string("hydroxyl_oxygen", "oh");
      spec.hydroxyl_hydrogen = h->string("hydroxyl_hydrogen", "ho");
      spec.protonated_oxygen = h->string("protonated_oxygen", "oh");
      spec.coverage = h->quantity("coverage", "", Range{0.0, 1.0, false, true}, 1.0);
      if (config.surface != "hydroxylated") {
        h->reject("cations", "[agglomerate.hydroxylation] needs surface = \"hydroxylated\"");
      }
      a.hydroxylation = spec;
    }
    config.temperature = s->quantity("temperature", "K", Range::non_negative(), 0.0);
    a.hkl = read_hkl(*s);
    a.layers = static_cast<int>(s->integer("layers", Range::at_least(1), 2));
    a.registry = count_pair(*s, "registry", {4, 4}, "two grid sizes [ma, mb]");
    a.lateral = count_pair(*s, "lateral", {1, 1}, "two repeats [na, nb]");
    a.vacuum = s->quantity("vacuum", "Angstrom", Range::positive(), 15e-10);
    // 15 A apart: the Coulomb interaction of neutral non-polar faces decays as exp(-|G| z)
    // (|G| = 2 pi sqrt(2) / a for rocksalt (100): e^-27 at 15 A) and the pairs are cut at 10 A.
    a.separation = s->quantity("separation", "Angstrom", Range::positive(), 15e-10);
    a.cut = s->quantity("cut", "", Range{0.0, 1.0, true, false}, 0.0);
    a.temperature = config.temperature;
    // 1 fs: about 1/50 of the O vibration period in oxides (our choice); blocks of 2 ps are
    // long against the ~0.1 ps correlation time of the potential energy of a solid.
    a.timestep = s->quantity("timestep", "s", Range{0.0, 5e-15, false, true}, 1e-15);
    a.equilibration = s->quantity("equilibration", "s", Range::non_negative(), 2e-12);
    a.block = s->quantity("block", "s", Range::positive(), 2e-12);
    a.blocks = static_cast<int>(s->integer("blocks", Range::between(2, 1000), 5));
    a.seed = static_cast<uint64_t>(s->integer("seed", Range::between(1, 900000000), 12345));
  }
  return config;
}

md::LiquidOptions read_liquid(Section root, const fs::path& config_dir) {
  md::LiquidOptions l;
  Section s = root.section("liquid");
  l.molecule = read_molecule(s, config_dir);
  l.molecules = static_cast<int>(s.integer("molecules", Range::between(2, 100000), 64));
  l.temperature = s.quantity("temperature", "K", Range::positive(), 298.15);
  l.pressure = s.quantity("pressure", "Pa", Range::non_negative(), 101325.0);
  // 1100 kg/m^3: still packable by Packmol at 2 A tolerance and below glycerine's and TEA's
  // liquid densities; the barostat compresses the box (our choice: the viscous polyols densify
  // slowly from a looser start, measured here).
  l.initial_density =
      s.quantity("initial_density", "kg/m^3", Range{100.0, 3000.0, true, true}, 1100.0);
  // 9 A with the analytic LJ tail: the long-range dispersion is in the tail term, so the density
  // hardly depends on the cutoff; PPPM 1e-4 is the usual accuracy for liquids (our choices,
  // for runs that fit this machine).
  l.cutoff = s.quantity("cutoff", "Angstrom", Range::positive(), 9e-10);
  l.kspace_accuracy = s.quantity("kspace_accuracy", "", Range{0.0, 1e-2, false, true}, 1e-4);
  l.shake = s.boolean("shake", true);
  l.timestep = s.quantity("timestep", "s", Range{0.0, 2e-15, false, true}, 2e-15);
  l.equilibration = s.quantity("equilibration", "s", Range::non_negative(), 40e-12);
  l.block = s.quantity("block", "s", Range::positive(), 10e-12);
  l.blocks = static_cast<int>(s.integer("blocks", Range::between(2, 1000), 4));
  l.seed = static_cast<uint64_t>(s.integer("seed", Range::between(1, 900000000), 12345));
  // Anneal (hold hot, then cool linearly) before the equilibration, so that a viscous liquid
  // leaves its Packmol packing: standard practice for glass-forming liquids. Off by default; the
  // demos use 450 K for 50 + 50 ps (glycerine came out 1.2 % denser with it, docs/atomistic.md).
  l.anneal_temperature = s.quantity("anneal_temperature", "K", Range::non_negative(), 0.0);
  l.anneal_hold = s.quantity("anneal_hold", "s", Range::non_negative(), 50e-12);
  l.anneal_cooling = s.quantity("anneal_cooling", "s", Range::non_negative(), 50e-12);
  if (l.anneal_temperature > 0 && l.anneal_temperature <= l.temperature) {
    s.reject("anneal_temperature", "must be 0 K (no anneal) or above [liquid] temperature");
  }
  return l;
}

md::LammpsOptions read_lammps_only(Section root) {
  md::LammpsOptions l;
  if (auto s = root.optional_section("lammps")) {
    l.ranks = static_cast<int>(s->integer("ranks", Range::between(1, 4096), 1));
    l.timeout = std::chrono::seconds(
        static_cast<int64_t>(s->quantity("timeout", "s", Range::positive(), 600.0)));
    if (auto exe = s->optional_string("executable")) l.executable = *exe;
  }
  return l;
}

// `clinker md liquid`: a molecular liquid only ([liquid], [lammps]); no crystal, no mineral.
void run_liquid_workflow(const MdOptions& o) {
  auto doc = config::Document::from_file(o.config_path);
  for (const auto& s : o.config.overrides) doc.apply_override(s);
  Section root = doc.root();
  const fs::path config_dir = fs::absolute(o.config_path).parent_path();
  md::LiquidOptions liquid = read_liquid(root, config_dir);
  md::LammpsOptions lammps = read_lammps_only(root);
  doc.finish();
  if (o.config.print_config) {
    std::cout << doc.resolved_toml();
    return;
  }
  if (o.output.empty()) throw ConfigError("clinker md: -o result.h5 is required");
  check_output_directory(o.output);  // before LAMMPS runs; its work directory goes beside it
  const fs::path out = fs::absolute(o.output);
  const fs::path work = md::work_dir_for(out);
  spdlog::info("clinker md liquid: {} molecules of {}, decks and logs in {}", liquid.molecules,
               liquid.molecule.id, work.string());
  auto r = md::run_liquid(liquid, lammps, work);
  for (size_t i = 0; i < r.block_density.size(); ++i) {
    spdlog::info("block {}: density {:.1f} kg/m^3", i + 1, r.block_density[i]);
  }
  spdlog::info("{} liquid at {} K: density {:.1f} ± {:.1f} kg/m^3 ({} atoms, {:.0f} s)", r.molecule,
               liquid.temperature, r.density.mean, r.density.error, r.atoms, r.wall_seconds);
  md::write_liquid(out, doc.resolved_toml(), r);
  spdlog::info("wrote {}", out.string());
}

void run_workflow(const std::string& workflow, const MdOptions& o) {
  if (workflow == "liquid") return run_liquid_workflow(o);
  auto doc = config::Document::from_file(o.config_path);
  for (const auto& s : o.config.overrides) doc.apply_override(s);
  Section root = doc.root();
  const fs::path config_dir = fs::absolute(o.config_path).parent_path();
  md::MdSetup setup = md::read_setup(root, config_dir);
  // Every workflow table is read (so a config may carry all of them); only one runs.
  md::RelaxOptions relax = read_relax(root);
  md::ElasticOptions elastic = read_elastic(root);
  md::CleaveOptions cleave = read_cleave(root);
  AgglomerateConfig agglomerate = read_agglomerate(root, config_dir);
  md::AdsorbOptions adsorb = read_adsorb(root, config_dir, workflow == "adsorb");
  doc.finish();
  if (o.config.print_config) {
    std::cout << doc.resolved_toml();
    return;
  }
  if (o.output.empty()) throw ConfigError("clinker md: -o result.h5 is required");
  check_output_directory(o.output);  // before LAMMPS runs; its work directory goes beside it
  const fs::path out = fs::absolute(o.output);
  setup.work_dir = md::work_dir_for(out);
  const std::string config = doc.resolved_toml();
  const fs::path into = o.into.empty() ? fs::path() : fs::absolute(o.into);
  spdlog::info("clinker md {}: {} with {}, decks and logs in {}", workflow, setup.phase,
               setup.ff.id, setup.work_dir.string());
  for (const auto& c : setup.ff.citations()) spdlog::info("force field: {}", c);

  md::ResultFiles files;
  if (workflow == "relax") {
    auto r = md::run_relax(setup, relax);
    spdlog::info(
        "relaxed: a = {:.6f} A, b = {:.6f} A, c = {:.6f} A, density {:.1f} kg/m^3, "
        "E = {:.6f} eV/atom ({:.1f} s)",
        r.lattice[0] * 1e10, r.lattice[1] * 1e10, r.lattice[2] * 1e10, r.density,
        r.energy_per_atom / 1.602176634e-19, r.wall_seconds);
    files = md::write_relax(out, setup, config, r, into);
  } else if (workflow == "elastic") {
    auto r = md::run_elastic(setup, relax, elastic);
    const auto& c = r.tensor.c;
    spdlog::info(
        "C11 C22 C33 = {:.2f} {:.2f} {:.2f} GPa; C12 C13 C23 = {:.2f} {:.2f} {:.2f} GPa; "
        "C44 C55 C66 = {:.2f} {:.2f} {:.2f} GPa",
        c(0, 0) / 1e9, c(1, 1) / 1e9, c(2, 2) / 1e9, c(0, 1) / 1e9, c(0, 2) / 1e9, c(1, 2) / 1e9,
        c(3, 3) / 1e9, c(4, 4) / 1e9, c(5, 5) / 1e9);
    const auto& m = r.moduli;
    spdlog::info(
        "VRH: K = {:.2f} GPa, G = {:.2f} GPa, E = {:.2f} GPa, nu = {:.4f}; E_x E_y E_z "
        "= {:.2f} {:.2f} {:.2f} GPa ({:.1f} s)",
        m.bulk_hill / 1e9, m.shear_hill / 1e9, m.youngs_hill / 1e9, m.poisson_hill,
        m.youngs_x / 1e9, m.youngs_y / 1e9, m.youngs_z / 1e9, r.wall_seconds);
    files = md::write_elastic(out, setup, config, r, into);
  } else if (workflow == "cleave") {
    auto r = md::run_cleave(setup, relax, cleave);
    for (size_t i = 0; i < r.layers.size(); ++i) {
      spdlog::info(
          "{} cells ({:.2f} A), vacuum {:.1f} A: surface energy {:.1f} mJ/m^2 "
          "unrelaxed, {:.1f} mJ/m^2 relaxed",
          r.layers[i], r.thickness[i] * 1e10, r.vacuum[i] * 1e10, r.unrelaxed[i] * 1e3,
          r.relaxed[i] * 1e3);
    }
    files = md::write_cleave(out, setup, config, r, into);
  } else if (workflow == "agglomerate") {
    auto r = md::run_agglomerate(setup, relax, agglomerate.options);
    for (size_t i = 0; i < r.released.size(); ++i) {
      spdlog::info("registry ({:.3f}, {:.3f}): energy released {:.1f} ± {:.1f} mJ/m^2",
                   r.shift_a[i], r.shift_b[i], r.released[i] * 1e3, r.released_error[i] * 1e3);
    }
    files = md::write_agglomerate(out, setup, config, r, into);
  } else if (workflow == "adsorb") {
    auto r = md::run_adsorb(setup, relax, adsorb);
    constexpr double kJPerMol = 1e3 / 6.02214076e23;
    for (size_t i = 0; i < r.adsorption.size(); ++i) {
      spdlog::info(
          "site ({:.3f}, {:.3f}), rotation {:.0f} deg{}: adsorption energy {:.2f} ± {:.2f} "
          "kJ/mol",
          r.site_a[i], r.site_b[i], r.angle[i] * 180 / std::numbers::pi,
          r.flipped[i] ? ", flipped" : "", r.adsorption[i] / kJPerMol,
          r.adsorption_error[i] / kJPerMol);
    }
    files = md::write_adsorb(out, setup, config, r, into);
  }
  spdlog::info("wrote {} and {}", files.h5.string(),
               into.empty() ? files.materials.string() : into.string() + " (merged)");
}

void add_workflow(CLI::App& md, const std::string& name, const std::string& summary,
                  std::shared_ptr<MdOptions> options) {
  CLI::App* sub = md.add_subcommand(name, summary);
  sub->add_option("config", options->config_path, "Workflow config (TOML)")->required();
  sub->add_option("-o,--output", options->output,
                  "Result HDF5 file; a materials file <stem>.materials.toml and the LAMMPS "
                  "decks and logs in <stem>.lammps/ are written beside it");
  sub->add_option("--into", options->into,
                  "Merge the results into this materials file (created if missing) instead of "
                  "writing <stem>.materials.toml; one file can collect relax, elastic and cleave");
  add_config_options(*sub, options->config);
  sub->callback([name, options] { run_workflow(name, *options); });
}

}  // namespace

void attach_md(CLI::App& app) {
  app.require_subcommand(1);
  auto options = std::make_shared<MdOptions>();
  add_workflow(app, "relax", "Box relaxation: lattice parameters and density (0 K)", options);
  add_workflow(app, "elastic",
               "Elastic tensor from +- finite strains; K, E_x/E_y/E_z, nu (Voigt-Reuss-Hill)",
               options);
  add_workflow(app, "cleave",
               "Cleavage energy (E_slab - E_bulk)/(2A) of an (hkl) plane vs slab thickness",
               options);
  add_workflow(app, "agglomerate",
               "Energy released when cleaved surfaces rejoin, over lateral registries (dry or "
               "hydroxyl-terminated faces at 0 K or NVT; with grinding-aid molecules at 0 K)",
               options);
  add_workflow(app, "adsorb",
               "Adsorption energy of a grinding-aid molecule on a cleaved face (0 K)", options);
  add_workflow(app, "liquid",
               "NPT density of a pure molecular liquid (validates the organic force field)",
               options);
}

}  // namespace clinker::cli
