// The dry, 0 K agglomeration workflow (md/workflows.h).
#include <fmt/format.h>

#include <cmath>

#include "core/check.h"
#include "core/error.h"
#include "md/slab_pair.h"
#include "md/workflows.h"

namespace clinker::md {
namespace {

constexpr double kEv = 1.602176634e-19;
constexpr double kAngstrom = 1e-10;
// Atoms within this height of the outermost one form the outermost atomic layer (our choice:
// well below any interlayer spacing, well above minimiser noise in the unrelaxed start).
constexpr double kLayerTolerance = 0.1e-10;

}  // namespace

SlabPair slab_pair(const Crystal& unit, int n, double sa, double sb, double gap, double vacuum,
                   double cut) {
  std::vector<Eigen::Vector3d> r;
  std::vector<std::string> species;
  const Eigen::Vector3d a = unit.cell.row(0), b = unit.cell.row(1);
  for (int k = 0; k < 2 * n; ++k) {
    for (const auto& s : unit.sites) {
      double fz = s.frac.z() - cut;
      fz -= std::floor(fz);
      if (fz >= 1.0) fz = 0;
      Eigen::Vector3d p = unit.cell.transpose() * Eigen::Vector3d(s.frac.x(), s.frac.y(), fz + k);
      if (k >= n) p += sa * a + sb * b + Eigen::Vector3d(0, 0, gap);
      r.push_back(p + Eigen::Vector3d(0, 0, vacuum / 2));
      species.push_back(s.species);
    }
  }
  SlabPair pair;
  pair.cell.periodic_z = false;
  pair.cell.cell = unit.cell;
  pair.cell.cell.row(2) = Eigen::RowVector3d(0, 0, 2 * n * unit.cell(2, 2) + gap + vacuum);
  const Eigen::Matrix3d to_frac = pair.cell.cell.transpose().inverse();
  double zmin = 1e300, zmax = -1e300;
  for (const auto& p : r) {
    zmin = std::min(zmin, p.z());
    zmax = std::max(zmax, p.z());
  }
  for (size_t i = 0; i < r.size(); ++i) {
    pair.cell.sites.push_back({species[i], to_frac * r[i]});
    if (r[i].z() < zmin + kLayerTolerance || r[i].z() > zmax - kLayerTolerance) {
      pair.pinned.push_back(static_cast<int>(i) + 1);
    }
    if (i < r.size() / 2) pair.lower.push_back(static_cast<int>(i) + 1);
  }
  return pair;
}

std::string pinned_block(const std::vector<int>& ids) {
  std::string out = "group pinned id";
  for (int id : ids) out += fmt::format(" {}", id);
  // Lateral forces of the outermost layers zeroed: they keep the registry, move along z.
  return out + "\nfix pin pinned setforce 0.0 0.0 NULL\n";
}

std::string nvt_blocks(const NvtProtocol& p, int case_index, const std::string& held,
                       long removed_dof, bool zero_rotation) {
  const double dt_ps = p.timestep * 1e12;
  const auto steps = [&](double t) {
    return std::max<int64_t>(1, static_cast<int64_t>(std::llround(t / p.timestep)));
  };
  const int64_t block = steps(p.block), equilibration = steps(p.equilibration);
  std::string out = fmt::format("timestep {:.6g}\n", dt_ps);
  out += fmt::format("velocity all create {:.6g} {} mom yes rot {} dist gaussian\n", p.temperature,
                     p.seed + static_cast<uint64_t>(case_index), zero_rotation ? "yes" : "no");
  out += held;
  // Damping time 100 steps: the LAMMPS documentation's recommendation for Nose-Hoover. The fix
  // creates the temperature compute md_temp; its degrees of freedom are 3N - removed_dof.
  out += fmt::format("fix md all nvt temp {0:.6g} {0:.6g} {1:.6g}\n", p.temperature, 100 * dt_ps);
  out += fmt::format("compute_modify md_temp extra/dof {}\n", removed_dof);
  out += fmt::format("run {}\nreset_timestep 0\nvariable epot equal pe\n", equilibration);
  out += fmt::format("fix blocks all ave/time 1 {0} {0} v_epot\n", block);
  for (int b = 0; b < p.blocks; ++b) {
    out += fmt::format("run {}\nprint \"CLINKER block $(f_blocks)\"\n", block);
  }
  return out;
}

// NVT at options.temperature after the minimisation, printing the block means of E_pot.
std::string thermal_block(const AgglomerateOptions& o, int case_index, size_t pinned) {
  const NvtProtocol p{o.temperature, o.timestep, o.equilibration, o.block, o.blocks, o.seed};
  return nvt_blocks(p, case_index, "velocity pinned set 0.0 0.0 NULL\n",
                    2 * static_cast<long>(pinned) + 1);
}

// surface = "hydroxylated" is accepted when both cleaved faces end in hydroxyl H: the
// outermost atomic layer of each face consists of atoms of a species bonded in the force field
// with a mass below 2 g/mol. A hydroxylation step for other faces is not built.
static void require_hydroxyl_faces(const SlabPair& pair, const ForceField& ff) {
  for (int id : pair.pinned) {
    const std::string& sp = pair.cell.sites[static_cast<size_t>(id - 1)].species;
    bool hydroxyl_h = false;
    for (const auto& b : ff.bonds) {
      hydroxyl_h = hydroxyl_h ||
                   ((b.first == sp || b.second == sp) && ff.species_named(sp).molar_mass < 2e-3);
    }
    if (!hydroxyl_h) {
      throw ConfigError(fmt::format(
          "clinker md agglomerate: surface = \"hydroxylated\": the cleaved faces end in {} "
          "atoms, not hydroxyl H; give [agglomerate.hydroxylation] (cations, oxygens, "
          "hydroxyl species, coverage) to dissociate water onto them (docs/atomistic.md). Faces "
          "that are hydroxyl-terminated as cleaved (e.g. portlandite (001) with ClayFF) need "
          "none.",
          sp));
    }
  }
}

BlockAverage block_average(const std::vector<double>& block_means) {
  CLINKER_CHECK(block_means.size() >= 2);
  const double n = static_cast<double>(block_means.size());
  BlockAverage a;
  for (double v : block_means) a.mean += v / n;
  double var = 0;
  for (double v : block_means) var += (v - a.mean) * (v - a.mean) / (n - 1);
  a.error = std::sqrt(var / n);
  return a;
}

// Replaces the minimised energies e (eV, apart first) by their NVT block means and fills
// r.apart_energy_error and r.released_error (J/m^2); at 0 K only sets zero errors.
static void thermal_energies(const LammpsResult& out, const AgglomerateOptions& options,
                             std::vector<double>& e, AgglomerateResult& r) {
  if (options.temperature > 0) {
    auto blocks = out.all("block");
    const size_t nb = static_cast<size_t>(options.blocks);
    if (blocks.size() != nb * e.size()) {
      throw MdError(fmt::format("{}: incomplete NVT block output", out.log_path.string()));
    }
    for (size_t i = 0; i < e.size(); ++i) {
      std::vector<double> means(blocks.begin() + static_cast<std::ptrdiff_t>(i * nb),
                                blocks.begin() + static_cast<std::ptrdiff_t>((i + 1) * nb));
      BlockAverage avg = block_average(means);
      e[i] = avg.mean;
      if (i == 0) {
        r.apart_energy_error = avg.error * kEv;
      } else {
        r.released_error.push_back(std::hypot(r.apart_energy_error, avg.error * kEv) / r.area);
      }
    }
  } else {
    r.released_error.assign(e.size() - 1, 0.0);
  }
}

void read_agglomerate_energies(const LammpsResult& out, const AgglomerateOptions& options,
                               AgglomerateResult& r) {
  auto e = out.all("energy");
  if (e.size() != 1 + r.shift_a.size()) {
    throw MdError(fmt::format("{}: incomplete agglomerate output", out.log_path.string()));
  }
  thermal_energies(out, options, e, r);
  r.apart_energy = e[0] * kEv;
  for (size_t i = 1; i < e.size(); ++i) {
    r.contact_energy.push_back(e[i] * kEv);
    r.released.push_back((r.apart_energy - e[i] * kEv) / r.area);
  }
}

AgglomerateResult run_agglomerate(const MdSetup& setup, const RelaxOptions& relax,
                                  const AgglomerateOptions& options) {
  if (!setup.unit) {
    throw NotImplementedError(
        "clinker md agglomerate: slabs are built from a crystal ([structure] with lattice and "
        "sites); a structure given as a LAMMPS data file is not supported");
  }
  if (options.surface == "grinding_aid") {
    return run_agglomerate_grinding_aid(setup, relax, options);
  }
  AgglomerateResult r;
  r.options = options;
  r.relax = run_relax(setup, relax);
  Crystal unit = *setup.unit;
  unit.cell = r.relax.cell;
  for (int k = 0; k < 3; ++k) unit.cell.row(k) /= setup.supercell[static_cast<size_t>(k)];
  Crystal oriented = rectangular_surface_cell(orient_for_plane(unit, options.hkl));
  oriented = supercell(oriented, {options.lateral[0], options.lateral[1], 1});
  r.area = oriented.ab_area();

  std::string deck = fmt::format(
      "# clinker md agglomerate (dry, 0 K), ({} {} {}): W = (E_apart - E_contact) / A\n",
      options.hkl[0], options.hkl[1], options.hkl[2]);
  int case_index = 0;
  // Hydroxylation step: the OH layers need room between the faces at the start.
  double d_mo = 0, extra_gap = 0;
  if (options.surface == "hydroxylated" && options.hydroxylation) {
    d_mo =
        shortest_distance(oriented, options.hydroxylation->cations, options.hydroxylation->oxygens);
    extra_gap = 2 * (d_mo + hydroxyl_bond_length(setup.ff, *options.hydroxylation));
  }
  auto add_case = [&](const std::string& label, double sa, double sb, double gap) {
    SlabPair pair =
        slab_pair(oriented, options.layers, sa, sb, gap + extra_gap, options.vacuum, options.cut);
    if (options.surface == "hydroxylated") {
      if (options.hydroxylation) {
        HydroxylationCount n = hydroxylate(pair, setup.ff, *options.hydroxylation, d_mo);
        r.waters_per_face = n.waters_lower;
      } else {
        require_hydroxyl_faces(pair, setup.ff);
      }
    }
    const std::string file = fmt::format("agglomerate_{}.data", label);
    write_lammps_data(setup.work_dir / file, pair.cell, setup.ff,
                      fmt::format("{} slab pair {}", setup.phase, label));
    deck += fmt::format("\n# {}: shift ({}, {}), gap {:.4g} A\nclear\n", label, sa, sb,
                        gap / kAngstrom);
    deck += deck_header(setup, file, true);
    deck += pinned_block(pair.pinned);
    if (setup.ff.has_bonds()) {
      deck += "group free subtract all pinned\n" + symmetry_breaking_kick("free");
    }
    deck += minimize_state(setup.minimizer);
    deck += "print \"CLINKER energy $(pe)\"\n";
    if (options.temperature > 0) deck += thermal_block(options, case_index, pair.pinned.size());
    ++case_index;
  };
  add_case("apart", 0, 0, options.separation);
  for (int i = 0; i < options.registry[0]; ++i) {
    for (int j = 0; j < options.registry[1]; ++j) {
      const double sa = double(i) / options.registry[0], sb = double(j) / options.registry[1];
      r.shift_a.push_back(sa);
      r.shift_b.push_back(sb);
      add_case(fmt::format("shift_{}_{}", i, j), sa, sb, 0.0);
    }
  }
  LammpsResult out = run_lammps({"agglomerate", setup.work_dir, deck}, setup.lammps);
  r.relax.lammps.add(out);
  r.wall_seconds = r.relax.wall_seconds + out.wall_seconds;
  read_agglomerate_energies(out, options, r);
  return r;
}

}  // namespace clinker::md
