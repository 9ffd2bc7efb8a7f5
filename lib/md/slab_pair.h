// Internal to lib/md: the pair of slabs of the agglomerate workflows (agglomerate.cc, adsorb.cc).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "md/crystal.h"

namespace clinker::md {

struct SlabPair {
  Crystal cell;
  std::vector<int> pinned;  // 1-based atom ids of the two outermost atomic layers
  std::vector<int> lower;   // 1-based atom ids of the lower slab
};

// Two slabs of n cells: the lower one as cut from the bulk, the upper one the next n cells of
// the bulk, lifted by `gap` along z and shifted in the plane by (sa, sb) of the surface cell.
SlabPair slab_pair(const Crystal& unit, int n, double sa, double sb, double gap, double vacuum,
                   double cut);

// "group pinned id ..." and the setforce fix that holds the outermost layers laterally.
std::string pinned_block(const std::vector<int>& ids);

// The NVT protocol of agglomerate and adsorb at a temperature > 0 (times in s).
struct NvtProtocol {
  double temperature = 0, timestep = 1e-15, equilibration = 2e-12, block = 2e-12;
  int blocks = 5;
  uint64_t seed = 12345;
};

// NVT (Nose-Hoover, all atoms) after a minimisation: `held` (LAMMPS velocity commands, run after
// the velocities are drawn) zeroes the components the deck's setforce fixes hold, and
// `removed_dof` is the number of degrees of freedom those and the conserved momenta take from
// 3N, so that the thermostat's temperature counts only the ones that move (LAMMPS counts 3N - 3
// by default). `zero_rotation` also removes the total angular momentum (a free molecule).
// Equilibration, then blocks whose mean E_pot is printed as CLINKER block lines.
std::string nvt_blocks(const NvtProtocol& p, int case_index, const std::string& held,
                       long removed_dof, bool zero_rotation = false);

// Before each minimisation of a surface with bonds (hydroxyls, molecules): every atom of `group`
// moved by a uniform random vector of at most 0.02 A per component (LAMMPS displace_atoms
// random; LAMMPS seeds it per atom from its coordinates, so the kick is the same on any number
// of ranks). The ideal start of a hydroxylated face is a saddle: its O-H bonds stand exactly
// along the surface normal, the lateral forces on them vanish by symmetry, and the conjugate
// gradient minimiser never leaves it (measured on portlandite (001), ClayFF: the kicked slab
// minimises 0.103 eV lower, and a second kick of 0.05 A finds the same minimum within 3e-5 eV;
// docs/atomistic.md). 0.02 A and the seed are our choice: far above the minimiser's residual
// displacements, far below bond lengths.
inline std::string symmetry_breaking_kick(const std::string& group) {
  return "displace_atoms " + group + " random 0.02 0.02 0.02 4711 units box\n";
}

struct AgglomerateOptions;
struct AgglomerateResult;
struct LammpsResult;
// nvt_blocks for a slab pair whose `pinned` atoms (group "pinned") are held laterally: they
// remove 2 degrees of freedom each, and the total z momentum (zero) is conserved.
std::string thermal_block(const AgglomerateOptions& o, int case_index, size_t pinned);
// Reads the agglomerate deck's energies from its LAMMPS output, the pair apart first and then
// one per registry case (r.shift_a), into r: apart and contact energies (J), the energy released
// per area (J/m^2) and, above 0 K, their errors from the NVT block means (zero at 0 K).
// Throws MdError naming the log when the output is incomplete.
void read_agglomerate_energies(const LammpsResult& out, const AgglomerateOptions& options,
                               AgglomerateResult& r);

}  // namespace clinker::md
