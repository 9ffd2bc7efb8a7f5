#include "md/setup.h"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <numbers>

#include "core/error.h"
#include "md/cif.h"

namespace clinker::md {
namespace {

namespace fs = std::filesystem;
using config::Range;
using config::Section;

constexpr double kEvPerAngstrom = 1.602176634e-19 / 1e-10;  // N

Crystal read_crystal(const Section& s) {
  const double deg = std::numbers::pi / 180;
  const double a = s.quantity("a", "Angstrom", Range::positive());
  const double b = s.quantity("b", "Angstrom", Range::positive(), a);
  const double c = s.quantity("c", "Angstrom", Range::positive(), a);
  const Range angle{0.0, std::numbers::pi, false, false};
  const double alpha = s.quantity("alpha", "deg", angle, 90 * deg);
  const double beta = s.quantity("beta", "deg", angle, 90 * deg);
  const double gamma = s.quantity("gamma", "deg", angle, 90 * deg);
  Crystal crystal;
  crystal.cell = cell_from_parameters(a, b, c, alpha, beta, gamma);
  Section sites = s.section("sites");
  for (const auto& label : sites.keys()) {
    Section site = sites.section(label);
    std::string species = site.string("species");
    auto frac = site.quantity_list("frac", "", Range::any());
    if (frac.size() != 3) site.reject("frac", "must be three fractional coordinates [x, y, z]");
    crystal.sites.push_back({species, Eigen::Vector3d(frac[0], frac[1], frac[2])});
  }
  if (crystal.sites.empty()) s.reject("sites", "must list at least one site");
  return crystal;
}

std::array<int, 3> read_supercell(const Section& s) {
  const auto n = whole_numbers(s, "supercell", Range::at_least(1), {1, 1, 1}, 3,
                               "three integers [na, nb, nc]");
  return {n[0], n[1], n[2]};
}

}  // namespace

std::vector<int> whole_numbers(const Section& s, std::string_view key, const Range& range,
                               std::vector<double> fallback, std::size_t count,
                               std::string_view what) {
  const auto v = s.quantity_list(key, "", range, std::move(fallback));
  if (count > 0 && v.size() != count) s.reject(key, fmt::format("must be {}", what));
  std::vector<int> out;
  for (double x : v) {
    if (x != std::round(x)) s.reject(key, fmt::format("must be whole numbers: {}", what));
    out.push_back(static_cast<int>(x));
  }
  return out;
}

MdSetup read_setup(Section root, const fs::path& config_dir) {
  MdSetup setup;
  Section ff = root.section("forcefield");
  auto ff_name = ff.optional_string("name");
  auto ff_path = ff.optional_string("path");
  if (ff_name.has_value() == ff_path.has_value()) {
    ff.reject("name", "give exactly one of forcefield.name (shipped) or forcefield.path (a file)");
  }
  setup.ff = load_forcefield(ff_name ? *ff_name : (config_dir / *ff_path).string());

  Section structure = root.section("structure");
  setup.phase = structure.string("phase");
  if (auto data = structure.optional_string("data_file")) {
    setup.data_file = fs::absolute(config_dir / *data);
    if (!fs::exists(setup.data_file)) {
      structure.reject("data_file", fmt::format("no such file {}", setup.data_file.string()));
    }
  } else if (auto cif = structure.optional_string("cif")) {
    std::map<std::string, std::string> rename;
    if (auto r = structure.optional_section("cif_species")) {
      for (const auto& key : r->keys()) rename[key] = r->string(key);
    }
    setup.unit = read_cif(config_dir / *cif, rename);
    for (const auto& site : setup.unit->sites) setup.ff.type_of(site.species);
  } else {
    setup.unit = read_crystal(structure);
    for (const auto& site : setup.unit->sites) setup.ff.type_of(site.species);
  }
  setup.supercell = read_supercell(structure);

  if (auto lammps = root.optional_section("lammps")) {
    setup.lammps.ranks = static_cast<int>(lammps->integer("ranks", Range::between(1, 4096), 1));
    setup.lammps.timeout = std::chrono::seconds(
        static_cast<int64_t>(lammps->quantity("timeout", "s", Range::positive(), 600.0)));
    static constexpr std::string_view kKspace[] = {"ewald", "pppm"};
    // Ewald: exact to its accuracy and fast for the small cells used here (our choice);
    // PPPM scales better for large cells.
    setup.kspace.style = lammps->string("kspace", "ewald", kKspace);
    setup.kspace.accuracy =
        lammps->quantity("kspace_accuracy", "", Range{0.0, 1e-3, false, true}, 1e-8);
    if (auto exe = lammps->optional_string("executable")) setup.lammps.executable = *exe;
  }
  if (auto m = root.optional_section("minimize")) {
    setup.minimizer.energy_tolerance =
        m->quantity("energy_tolerance", "", Range::non_negative(), 1e-14);
    setup.minimizer.force_tolerance =
        m->quantity("force_tolerance", "eV/Angstrom", Range::positive(), 1e-10 * kEvPerAngstrom);
    setup.minimizer.max_iterations =
        static_cast<int>(m->integer("max_iterations", Range::at_least(1), 20000));
  } else {
    setup.minimizer.force_tolerance = 1e-10 * kEvPerAngstrom;
  }
  return setup;
}

std::string minimize_command(const Minimizer& m) {
  return fmt::format("minimize {:.3g} {:.3g} {} {}\n", m.energy_tolerance,
                     m.force_tolerance / kEvPerAngstrom, m.max_iterations, 10 * m.max_iterations);
}

std::string minimize_state(const Minimizer& m) {
  return "pair_modify shift yes\n" + minimize_command(m) + "pair_modify shift no\nrun 0\n";
}

std::string deck_header(const MdSetup& setup, const std::string& data_file, bool slab) {
  std::string out;
  out += fmt::format("units metal\natom_style {}\n", setup.ff.atom_style());
  out += slab ? "boundary p p f\n" : "boundary p p p\n";
  out += "box tilt large\n";
  out += fmt::format("read_data {}\n", data_file);
  out += setup.ff.lammps_commands(setup.kspace, slab);
  // The default table (2^12 points) interpolates energy and force separately; its errors (1.1e-4 eV
  // in the 70-atom adsorb complex) are larger than the energy changes a converging line search
  // compares. Exact erfc costs nothing here: the pair terms are ~5 % of an Ewald step.
  out += "pair_modify table 0\n";
  out += "neighbor 2.0 bin\nneigh_modify delay 0 every 1 check yes\n";
  out += "thermo_style custom step pe press pxx pyy pzz pyz pxz pxy vol\nthermo 100\n";
  out += "min_style cg\n";
  return out;
}

}  // namespace clinker::md
