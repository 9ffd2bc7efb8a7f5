// The shared part of every `clinker md` config: structure, force field, LAMMPS and minimiser
// settings. Each workflow reads its own table ([relax], [elastic], [cleave]) on top.
//
//   [structure]                      # a crystal ...
//   phase = "CaO"                    # id under [phases] in the materials file written
//   a = "4.81 Angstrom"  b = ...  c = ...  alpha = "90 deg"  beta = ...  gamma = ...
//   supercell = [2, 2, 2]
//   [structure.sites.Ca1]  species = "Ca"  frac = [0, 0, 0]
//   ...                              # ... or a CIF file (md/cif.h) ...
//   cif = "CaO.cif"   [structure.cif_species] Ca = "cah"   # optional renaming
//   ...                              # ... or a LAMMPS data file (types in force-field order)
//   data_file = "cell.data"
//   [forcefield]  name = "cao_lewis_catlow_rigid_ion"     # or path = "my_ff.toml"
//   [lammps]  ranks = 1  timeout = "600 s"  kspace = "ewald"  kspace_accuracy = 1e-8
//   [minimize]  energy_tolerance = 1e-14  force_tolerance = "1e-10 eV/Angstrom"  max_iterations
//
// Units: SI.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/config.h"
#include "md/crystal.h"
#include "md/forcefield.h"
#include "md/lammps_job.h"

namespace clinker::md {

struct Minimizer {
  double energy_tolerance = 1e-14;  // relative, LAMMPS etol
  double force_tolerance = 1e-10;   // eV/Å in the deck (stored in N)
  int max_iterations = 20000;
};

struct MdSetup {
  std::string phase;
  ForceField ff;
  std::optional<Crystal> unit;      // a crystal, or ...
  std::filesystem::path data_file;  // ... a LAMMPS data file (absolute path)
  std::array<int, 3> supercell{1, 1, 1};
  Kspace kspace;
  LammpsOptions lammps;
  Minimizer minimizer;
  std::filesystem::path work_dir;  // where decks, data files and logs are kept
};

// Reads [structure], [forcefield], [lammps], [minimize]. Relative paths are taken relative to
// `config_dir`. Throws ConfigError / FileError.
MdSetup read_setup(config::Section root, const std::filesystem::path& config_dir);

// A list of whole numbers of an md config (Miller indices, supercell and surface repeats, layer
// counts, grid sizes), `count` of them unless 0; `what` names them in the error ("must be
// <what>", "must be whole numbers: <what>"). The config's numbers are read as reals, and a
// fraction cut to an int would run another cell than the one asked for, so it is refused.
std::vector<int> whole_numbers(const config::Section& s, std::string_view key,
                               const config::Range& range, std::vector<double> fallback,
                               std::size_t count, std::string_view what);

// The top of every deck: units, boundary, the data file, force field (real-space Coulomb computed
// exactly, not from LAMMPS's interpolation table: pair_modify table 0, see minimize_state),
// minimiser style.
std::string deck_header(const MdSetup& setup, const std::string& data_file, bool slab);
// "minimize etol ftol maxiter maxeval".
std::string minimize_command(const Minimizer& m);
// The minimisation of one state, so that it ends on its tolerance and pe is the model's energy:
// minimize_command with the short-range pair terms shifted to zero at the cutoff
// (pair_modify shift yes), then unshifted and re-evaluated (run 0). The shift leaves every force
// as it is, so the minimum found is that of the unshifted model; what it removes is the energy
// step of each pair crossing the cutoff (up to 3e-5 eV for a ClayFF O-O pair at 10 A), which
// in a line search is noise far above the 1e-8 eV LAMMPS resolves (its EMACH) and stopped
// every adsorb minimisation on "linesearch alpha is zero" (docs/atomistic.md, "Minimisation").
std::string minimize_state(const Minimizer& m);

}  // namespace clinker::md
