// Impact of a bonded sample on a rigid plane target (issue 4, "Impact"; docs/fracture.md).
//
// The sample's elements become DEM spheres (mass from the sample, solid-sphere inertia), its
// beams a BondedBeams contributor. Elements that are not bonded interact by the Hertz–Mindlin
// contact with friction and constant dampers (Table A2: μ = 1, γ_n = 1e-7 N s/m, γ_t =
// 1e-8 N s/m); the target is a fixed plane below the sample with the same law. The whole
// sample moves towards the target at v = sqrt(2 E / M) (or a given speed), starting `gap`
// above it. The run stops when
//   (a) the impact is over: the sample's centre of mass no longer approaches the target
//       (v_cm · n_target >= 0) and the contacts hold less than 1e-3 of the impact energy, and
//   (b) no beam has broken for `quiet_time`,
// or at `time_limit`. Then fragments are the components over intact beams.
//
// Units: SI.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "fracture/bonded.h"
#include "fracture/fragments.h"
#include "fracture/power_law.h"
#include "fracture/sample.h"

namespace clinker::fracture {

struct ImpactOptions {
  double energy = 0;    // J, ½ M v²; used when velocity == 0
  double velocity = 0;  // m/s, > 0 overrides energy
  double dt = 1e-10;    // s, Table A2
  double time_limit = 2e-6;
  double quiet_time = 1e-7;      // s without a break, criterion (b); our choice (see docs)
  double check_interval = 1e-9;  // s between checks of the stop criterion
  double gap = 1e-7;             // m between the sample and the target at t = 0
  double skin = 1e-6;            // m, Verlet skin (0.2 D^p)
  int threads = 1;
  // Contacts. Element E and ν default to those of the sample's beams of each phase.
  double friction = 1.0;                  // Table A2
  double gamma_n = 1e-7, gamma_t = 1e-8;  // N s/m, Table A2
  double target_youngs_modulus = 210e9;   // Pa, structural steel (e.g. EN 10025 S235: 210 GPa)
  double target_poisson_ratio = 0.3;      // steel
  BondedOptions bonded;
  bool track_energy = true;
  // Called at every check with (time, broken beams so far).
  std::function<void(double, std::size_t)> progress;
  // Checkpoints every so many steps, and a restart from one (docs/fracture.md, "Checkpoints").
  // The identity should digest the sample and every option above that changes the result.
  dem::CheckpointSchedule checkpoint;
};

struct EnergyLedger {
  double impact = 0;             // ½ M v² at t = 0
  double kinetic = 0;            // now, translational + rotational of all elements
  double fragment_kinetic = 0;   // ½ Σ M_f v_cm,f² over fragments
  double beam_elastic = 0;       // in intact beams
  double contact_elastic = 0;    // in the normal springs of the contacts in force
  double normal_dissipated = 0;  // contact dampers
  double shear_dissipated = 0;   // tangential damper and friction (tangential springs included)
  double broken_beams = 0;       // elastic energy the beams held when they broke
  double wall_work = 0;
  // impact + wall_work - (kinetic + elastic + dissipated + broken), relative to impact.
  double relative_error() const;
};

struct ImpactResult {
  double velocity = 0, energy = 0, mass = 0;  // m/s, J, kg
  double duration = 0;                        // simulated, s
  int64_t steps = 0;
  int64_t restarted_from_step = -1;  // the checkpoint's step when continued from one
  std::string stop_reason;
  double seconds = 0, beam_seconds = 0;  // wall time, whole run and inside the beams
  Fragments fragments;
  std::vector<uint8_t> intact;  // per beam
  std::vector<BrokenBeam> broken;
  std::array<int64_t, kBeamTagCount> broken_by_tag{};
  std::array<int64_t, 2> broken_by_mode{};  // stretching, bending
  // Final state per sample element.
  std::vector<double> x, y, z, vx, vy, vz;
  EnergyLedger ledger;
  double target_z = 0;  // m, the plane
};

ImpactResult run_impact(const Sample& sample, const ImpactOptions& options);

// The end of a test on a bonded sample (an impact, a nip between platens): the final state per
// sample element (particle id = element index), the broken beams by tag and mode, the fragments,
// and the ledger's kinetic, beam and fragment terms. The caller books the work put in and, when
// it tracked energy, the contacts' and walls' terms, which differ between the tests.
void record_final_state(const dem::Simulation& sim, const Sample& sample, const BondedBeams& beams,
                        ImpactResult& r);

// Process-wide: makes glibc's malloc hand large freed blocks back to the system at once (blocks
// of 1 MiB and more are mapped and unmapped; the heap is trimmed beyond 4 MiB of free top).
// glibc's default raises the mapping threshold to the largest block freed so far (up to
// 32 MiB) and trims only beyond twice that, so the neighbour-list rebuilds, which free and
// reallocate ~30 MB arrays every few dozen steps at 260 µm, left tens of MB of freed memory
// resident (docs/fracture.md, "Performance"). Results do not change. Called by the commands
// that run impacts (`fragment impact`, `bench bonded`); a no-op without glibc.
void release_freed_memory_promptly();

// The simulation run_impact advances, before its first step: elements (particle id = element
// index), target, contact table (materials: 0 crystalline, 1 amorphous, 2 target) and beams.
struct ImpactSetup {
  std::unique_ptr<dem::Simulation> sim;
  std::shared_ptr<BondedBeams> beams;
  double velocity = 0, mass = 0, target_z = 0;
};
ImpactSetup make_impact_simulation(const Sample& sample, const ImpactOptions& options);

// A time step of `fraction` (in (0, 0.2], the engine's stability rule) of the smallest period
// of the simulation run_impact builds for this sample and these options (options.dt is not
// used): dem::Simulation::smallest_period of that simulation, i.e. the Hertz period of the
// element contacts at twice the impact speed and the beams' axial, bending and rotational
// modes (BondedBeams::smallest_period, a lower bound of the beams' true smallest period).
// This is the step of dt = "auto" in kernel campaigns (docs/kernels.md, "Time step").
double impact_time_step(const Sample& sample, ImpactOptions options, double fraction);

// Equivalent-sphere diameters of the fragments (m), d = (6 m / (π ρ))^(1/3) with ρ the
// sample's density (element mass over sample volume), and t10: the mass fraction (%) of
// fragments finer than a tenth of the sample's diameter.
std::vector<double> equivalent_diameters(const Fragments& fragments, double density);
double t10(const Fragments& fragments, double density, double sample_diameter);
// The t-family of Narayanan & Whiten (1988): t_n, the mass fraction (%) of the fragments
// (masses in kg) whose equivalent-sphere diameter is finer than d / n, relative to the summed
// fragment mass; t10 is tn(..., 10). One function for every n (docs/kernels.md, "t-family").
double tn(std::span<const double> fragment_mass, double density, double sample_diameter, double n);

}  // namespace clinker::fracture
