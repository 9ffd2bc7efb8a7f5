// Grinding-aid molecules on mineral surfaces at 0 K or NVT: adsorption energies (adsorb) and the
// agglomeration energy with molecules between the faces (agglomerate, surface = grinding_aid).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "md/molecule.h"
#include "md/packmol.h"
#include "md/slab_pair.h"
#include "md/workflows.h"

namespace clinker::md {
namespace {

namespace fs = std::filesystem;
constexpr double kEv = 1.602176634e-19;
constexpr double kAngstrom = 1e-10;
constexpr double kAvogadro = 6.02214076e23;
// Atoms within this height of the extreme one form an outermost atomic layer (as agglomerate).
constexpr double kLayerTolerance = 0.1e-10;
// Packmol's usual tolerance between atoms of different molecules (its documentation).
constexpr double kPackTolerance = 2.0e-10;
// Lowest place of a film atom above the outermost surface atom at the start: about a hydrogen
// bond O...H plus an O-H bond (our choice; the minimiser finds the adsorbed geometry).
constexpr double kFilmGap = 2.5e-10;
// Gap between the top of the molecules and the upper slab at the start of the contact
// minimisation: our choice, inside the attractive range so the minimiser closes it.
constexpr double kContactGap = 2.0e-10;

Molecule build_molecule(const MoleculeSpec& spec, const MolecularForceField& ff,
                        const fs::path& work_dir) {
  Molecule m = !spec.smiles.empty() ? molecule_from_smiles(spec.smiles, spec.id, work_dir)
               : !spec.file.empty() ? read_mol2(spec.file, spec.id)
                                    : shipped_molecule(spec.id);
  type_molecule(m, ff);
  double q = 0;
  for (double c : m.charge) q += c;
  if (std::abs(q) > 1e-9) {
    throw ConfigError(
        fmt::format("molecule {}: its charges sum to {:.6f} e, "
                    "not 0 (an ion or a missing H?)",
                    m.name, q));
  }
  return m;
}

double min_z(const Molecule& m) {
  double z = 1e300;
  for (const auto& p : m.position) z = std::min(z, p.z());
  return z;
}
double max_z(const Molecule& m) {
  double z = -1e300;
  for (const auto& p : m.position) z = std::max(z, p.z());
  return z;
}

// The deck header for a mixed data file: a slab system (boundary p p f, Ewald with the slab
// correction, real-space Coulomb exact as in deck_header) or, `isolated`, one molecule alone in
// open boundaries with its Coulomb sum direct (isolated_mixed_commands).
std::string mixed_header(const MdSetup& setup, const MolecularForceField& organic,
                         const std::string& data_file, double isolated_diameter = 0) {
  const bool isolated = isolated_diameter > 0;
  std::string out = "units metal\natom_style full\n";
  out += isolated ? "boundary s s s\n" : "boundary p p f\n";
  out += fmt::format("read_data {}\n", data_file);
  if (isolated) {
    // Every intramolecular pair inside the Coulomb cutoff: the diameter plus one pair cutoff
    // (our margin; no vibration stretches a molecule by 10 A).
    out += isolated_mixed_commands(setup.ff, organic, isolated_diameter + setup.ff.cutoff);
  } else {
    out += mixed_commands(setup.ff, organic, setup.kspace, true);
    out += "pair_modify table 0\n";  // as deck_header (md/setup.h)
  }
  out += "neighbor 2.0 bin\nneigh_modify delay 0 every 1 check yes\n";
  out += "thermo_style custom step pe press\nthermo 100\nmin_style cg\n";
  return out;
}

Crystal oriented_cell(const MdSetup& setup, const RelaxResult& relaxed,
                      const std::array<int, 3>& hkl, const std::array<int, 2>& lateral) {
  Crystal unit = *setup.unit;
  unit.cell = relaxed.cell;
  for (int k = 0; k < 3; ++k) unit.cell.row(k) /= setup.supercell[static_cast<size_t>(k)];
  Crystal oriented = rectangular_surface_cell(orient_for_plane(unit, hkl));
  return supercell(oriented, {lateral[0], lateral[1], 1});
}

std::vector<int> layer_ids(const Crystal& c, bool top) {
  double extreme = top ? -1e300 : 1e300;
  for (const auto& s : c.sites) {
    const double z = c.cartesian(s).z();
    extreme = top ? std::max(extreme, z) : std::min(extreme, z);
  }
  std::vector<int> ids;
  for (size_t i = 0; i < c.sites.size(); ++i) {
    if (std::abs(c.cartesian(c.sites[i]).z() - extreme) < kLayerTolerance) {
      ids.push_back(static_cast<int>(i) + 1);
    }
  }
  return ids;
}

std::string group_ids(const std::string& name, const std::vector<int>& ids) {
  std::string out = "group " + name + " id";
  for (int id : ids) out += fmt::format(" {}", id);
  return out + "\n";
}

void require_crystal(const MdSetup& setup, const std::string& workflow) {
  if (!setup.unit) {
    throw NotImplementedError(fmt::format(
        "clinker md {}: slabs are built from a crystal ([structure] with lattice and sites or a "
        "CIF); a LAMMPS data file is not supported",
        workflow));
  }
}

}  // namespace

double molecule_diameter(const Molecule& m) {
  double d = 0;
  for (const auto& p : m.position) {
    for (const auto& q : m.position) d = std::max(d, (p - q).norm());
  }
  return d;
}

AdsorbResult run_adsorb(const MdSetup& setup, const RelaxOptions& relax,
                        const AdsorbOptions& options) {
  require_crystal(setup, "adsorb");
  const MolecularForceField organic = load_molecular_forcefield(options.molecule.forcefield);
  mixed_commands(setup.ff, organic, setup.kspace, true);  // refuses a non-LJ mineral early
  Molecule mol = build_molecule(options.molecule, organic, setup.work_dir);
  AdsorbResult r;
  r.options = options;
  r.molecule = mol.name;
  r.molar_mass = mol.molar_mass(organic);
  r.relax = run_relax(setup, relax);
  Crystal cell = oriented_cell(setup, r.relax, options.hkl, options.lateral);
  r.area = cell.ab_area();
  Crystal slab_cell = slab(cell, options.layers, options.vacuum, options.cut);
  const std::vector<int> bottom = layer_ids(slab_cell, false);
  double top = -1e300;
  for (const auto& s : slab_cell.sites) top = std::max(top, slab_cell.cartesian(s).z());
  const double lx = slab_cell.cell(0, 0), ly = slab_cell.cell(1, 1);
  const double room = slab_cell.cell(2, 2) - top;
  if (max_z(mol) - min_z(mol) + options.height + 5e-10 > room) {
    throw ConfigError(fmt::format(
        "adsorb: the vacuum above the slab ({:.1f} A) is too small for the molecule ({:.1f} A "
        "tall) at height {:.1f} A; raise [adsorb] vacuum",
        room / kAngstrom, (max_z(mol) - min_z(mol)) / kAngstrom, options.height / kAngstrom));
  }

  std::string deck = fmt::format(
      "# clinker md adsorb: {} on the ({} {} {}) face of {}; E_ads = E(slab+mol) - E(slab) - "
      "E(mol)\n",
      mol.name, options.hkl[0], options.hkl[1], options.hkl[2], setup.phase);
  const NvtProtocol nvt{options.temperature, options.timestep, options.equilibration,
                        options.block,       options.blocks,   options.seed};
  int case_index = 0;
  const double diameter = molecule_diameter(mol);
  auto add_case = [&](const std::string& label, const MixedSystem& system, bool fix_bottom) {
    const std::string file = fmt::format("adsorb_{}.data", label);
    write_mixed_data(setup.work_dir / file, system, setup.ff, organic,
                     fmt::format("{} {} {}", setup.phase, mol.name, label));
    deck += fmt::format("\n# {}\nclear\n", label);
    deck += mixed_header(setup, organic, file, fix_bottom ? 0.0 : diameter);
    if (fix_bottom) {
      deck += group_ids("bottom", bottom) + "fix hold bottom setforce 0.0 0.0 0.0\n";
      deck += "group mobile subtract all bottom\n" + symmetry_breaking_kick("mobile");
    } else {
      deck += symmetry_breaking_kick("all");
    }
    deck += minimize_state(setup.minimizer);
    deck += "print \"CLINKER energy $(pe)\"\n";
    if (options.temperature > 0) {
      // The fixed bottom layer takes 3 degrees of freedom per atom and, as it exerts forces,
      // no momentum is conserved. The molecule alone (no images, no external field) starts with
      // zero momentum and angular momentum and keeps them: 6, so the thermostat heats only its
      // 3N - 6 vibrations, whose potential energy is the one E(molecule) needs.
      deck += fix_bottom ? nvt_blocks(nvt, case_index, "velocity bottom set 0.0 0.0 0.0\n",
                                      3 * static_cast<long>(bottom.size()))
                         : nvt_blocks(nvt, case_index, "", 6, true);
    }
    ++case_index;
  };
  fs::create_directories(setup.work_dir);
  add_case("slab", {slab_cell, {}}, true);
  {
    // The molecule alone: isolated, in open boundaries (mixed_header). The data file keeps the
    // slab's box, which the shrink-wrapped boundaries replace by the molecule's own.
    Crystal box = slab_cell;
    box.sites.clear();
    Molecule m = mol;
    translate(m, Eigen::Vector3d(lx / 2, ly / 2, top + options.height + 5e-10) - m.centre());
    add_case("molecule", {box, {m}}, false);
  }
  int index = 0;
  for (int ia = 0; ia < options.sites[0]; ++ia) {
    for (int ib = 0; ib < options.sites[1]; ++ib) {
      for (int o = 0; o < options.orientations; ++o) {
        for (int flip = 0; flip < 2; ++flip) {
          Molecule m = mol;
          const double angle = std::numbers::pi * o / options.orientations;
          rotate(m, angle, flip ? std::numbers::pi : 0.0, 0.0);
          const double sa = double(ia) / options.sites[0], sb = double(ib) / options.sites[1];
          const Eigen::Vector3d target(sa * lx, sb * ly, 0.0);
          Eigen::Vector3d shift = target - m.centre();
          shift.z() = top + options.height - min_z(m);
          translate(m, shift);
          r.site_a.push_back(sa);
          r.site_b.push_back(sb);
          r.angle.push_back(angle);
          r.flipped.push_back(flip);
          add_case(fmt::format("place_{}", index++), {slab_cell, {m}}, true);
        }
      }
    }
  }
  LammpsResult out = run_lammps({"adsorb", setup.work_dir, deck}, setup.lammps);
  r.relax.lammps.add(out);
  r.wall_seconds = r.relax.wall_seconds + out.wall_seconds;
  auto e = out.all("energy");
  if (e.size() != 2 + r.site_a.size()) {
    throw MdError(fmt::format("{}: incomplete adsorb output", out.log_path.string()));
  }
  std::vector<double> error(e.size(), 0.0);  // eV
  if (options.temperature > 0) {
    auto blocks = out.all("block");
    const size_t nb = static_cast<size_t>(options.blocks);
    if (blocks.size() != nb * e.size()) {
      throw MdError(fmt::format("{}: incomplete NVT block output", out.log_path.string()));
    }
    for (size_t i = 0; i < e.size(); ++i) {
      const BlockAverage avg = block_average(
          std::vector<double>(blocks.begin() + static_cast<std::ptrdiff_t>(i * nb),
                              blocks.begin() + static_cast<std::ptrdiff_t>((i + 1) * nb)));
      e[i] = avg.mean;
      error[i] = avg.error;
    }
  }
  r.slab_energy = e[0] * kEv;
  r.molecule_energy = e[1] * kEv;
  r.slab_energy_error = error[0] * kEv;
  r.molecule_energy_error = error[1] * kEv;
  for (size_t i = 2; i < e.size(); ++i) {
    r.complex_energy.push_back(e[i] * kEv);
    r.adsorption.push_back(e[i] * kEv - r.slab_energy - r.molecule_energy);
    r.adsorption_error.push_back(
        std::sqrt(error[i] * error[i] + error[0] * error[0] + error[1] * error[1]) * kEv);
  }
  return r;
}

AgglomerateResult run_agglomerate_grinding_aid(const MdSetup& setup, const RelaxOptions& relax,
                                               const AgglomerateOptions& options) {
  require_crystal(setup, "agglomerate");
  const MolecularForceField organic = load_molecular_forcefield(options.molecule.forcefield);
  mixed_commands(setup.ff, organic, setup.kspace, true);
  Molecule mol = build_molecule(options.molecule, organic, setup.work_dir);
  AgglomerateResult r;
  r.options = options;
  r.molar_mass = mol.molar_mass(organic);
  r.relax = run_relax(setup, relax);
  Crystal cell = oriented_cell(setup, r.relax, options.hkl, options.lateral);
  r.area = cell.ab_area();
  const double per_molecule = r.molar_mass / kAvogadro;  // kg
  const double wanted = options.dosage * r.area / per_molecule;
  r.molecules = static_cast<int>(std::lround(wanted));
  const double lx = cell.cell(0, 0), ly = cell.cell(1, 1);
  if (r.molecules < 1) {
    throw ConfigError(fmt::format(
        "agglomerate: a dosage of {:.4g} mg/m^2 of {} on the {:.1f} A^2 surface cell is {:.2f} "
        "molecules; raise [agglomerate] lateral (or the dosage) so that it is at least 1",
        options.dosage * 1e6, mol.name, r.area / (kAngstrom * kAngstrom), wanted));
  }
  r.dosage_placed = r.molecules * per_molecule / r.area;
  // The film: Packmol places the molecules (random orientations, no overlap) in a layer above
  // the lower face, `kFilmGap` above its outermost atom, as thick as the molecules at
  // `film_density` would be but at least one molecular diameter. Packmol 20.14 has no periodic
  // boundaries, so the layer is kept half a tolerance inside each lateral face (images then keep
  // the tolerance) and must be wider than one molecule.
  double diameter = 0;
  for (size_t i = 0; i < mol.size(); ++i) {
    for (size_t j = i + 1; j < mol.size(); ++j) {
      diameter = std::max(diameter, (mol.position[i] - mol.position[j]).norm());
    }
  }
  if (std::min(lx, ly) < diameter + kPackTolerance) {
    throw ConfigError(fmt::format(
        "agglomerate: the {:.1f} x {:.1f} A surface cell is narrower than one {} molecule "
        "({:.1f} A across) plus the {:.0f} A packing tolerance; raise [agglomerate] lateral",
        lx / kAngstrom, ly / kAngstrom, mol.name, diameter / kAngstrom,
        kPackTolerance / kAngstrom));
  }
  const double thickness =
      std::max(diameter, r.molecules * per_molecule / (r.area * options.film_density));
  PackRegion region;
  region.lo = Eigen::Vector3d(kPackTolerance / 2, kPackTolerance / 2, kFilmGap);
  region.hi =
      Eigen::Vector3d(lx - kPackTolerance / 2, ly - kPackTolerance / 2, kFilmGap + thickness);
  fs::create_directories(setup.work_dir);
  // Packed once, relative to the face; every registry gets the same film.
  const std::vector<Molecule> film_molecules = pack_molecules(
      mol, r.molecules, region, kPackTolerance, options.seed, setup.work_dir, "agglomerate_film");
  auto place = [&](const SlabPair& pair) {
    double top = -1e300;
    for (int id : pair.lower) {
      top = std::max(top, pair.cell.cartesian(pair.cell.sites[static_cast<size_t>(id - 1)]).z());
    }
    std::vector<Molecule> placed = film_molecules;
    for (auto& m : placed) translate(m, Eigen::Vector3d(0, 0, top));
    return placed;
  };
  double film_top = 0;
  for (const auto& m : film_molecules) film_top = std::max(film_top, max_z(m));
  const double film = film_top + kContactGap;

  std::string deck = fmt::format(
      "# clinker md agglomerate with {} {} molecules ({:.4g} mg/m^2) between ({} {} {}) faces: W "
      "= (E_apart - E_contact) / A\n",
      r.molecules, mol.name, r.dosage_placed * 1e6, options.hkl[0], options.hkl[1], options.hkl[2]);
  int case_index = 0;
  auto add_case = [&](const std::string& label, double sa, double sb, double gap) {
    SlabPair pair = slab_pair(cell, options.layers, sa, sb, gap, options.vacuum, options.cut);
    MixedSystem system{pair.cell, place(pair)};
    const std::string file = fmt::format("agglomerate_{}.data", label);
    write_mixed_data(setup.work_dir / file, system, setup.ff, organic,
                     fmt::format("{} slab pair with {} {}", setup.phase, mol.name, label));
    deck += fmt::format("\n# {}: shift ({}, {}), gap {:.4g} A\nclear\n", label, sa, sb,
                        gap / kAngstrom);
    deck += mixed_header(setup, organic, file);
    deck += pinned_block(pair.pinned);
    deck += "group free subtract all pinned\n" + symmetry_breaking_kick("free");
    deck += minimize_state(setup.minimizer);
    deck += "print \"CLINKER energy $(pe)\"\n";
    if (options.temperature > 0) deck += thermal_block(options, case_index, pair.pinned.size());
    ++case_index;
  };
  add_case("apart", 0, 0, film + options.separation);
  for (int i = 0; i < options.registry[0]; ++i) {
    for (int j = 0; j < options.registry[1]; ++j) {
      const double sa = double(i) / options.registry[0], sb = double(j) / options.registry[1];
      r.shift_a.push_back(sa);
      r.shift_b.push_back(sb);
      add_case(fmt::format("shift_{}_{}", i, j), sa, sb, film);
    }
  }
  LammpsResult out = run_lammps({"agglomerate", setup.work_dir, deck}, setup.lammps);
  r.relax.lammps.add(out);
  r.wall_seconds = r.relax.wall_seconds + out.wall_seconds;
  read_agglomerate_energies(out, options, r);
  return r;
}

}  // namespace clinker::md
