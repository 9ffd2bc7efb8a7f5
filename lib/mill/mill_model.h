// Builds the DEM model of a mill from its config: walls with their prescribed motion, the ball
// charge and the optional clinker, the contact table, the time step.
//
// Frames and conventions (SI):
//   planetary: the mill axis is z through the origin; the disk turns at Ω_d about z, the bowl
//     axis sits at distance R_s on the disk and the bowl turns about it at ω_b − Ω_d relative to
//     the disk (ω_b its absolute speed). Gravity is −z, along the axes, as the P6 stands.
//   drum: the axis is z, the slice is periodic in z; the shell turns at Ω about +z, gravity −y.
// Particle groups (pair kinds of the ledger): 0 ball, 1 clinker; walls are group −1.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>

#include "dem/simulation.h"
#include "mill/charge_shape.h"
#include "mill/mesh_liner.h"
#include "mill/mill_config.h"

namespace clinker::mill {

inline constexpr int kBallGroup = 0;
inline constexpr int kClinkerGroup = 1;

struct MillModel {
  std::unique_ptr<dem::Simulation> simulation;
  // Where the simulation's collision ledger goes: run_mill sets it (the engine takes its
  // consumer at construction, so it forwards to this).
  std::shared_ptr<dem::LedgerConsumer> ledger_sink;
  std::string kind;
  double revolution_period = 0;  // s: one turn of the disk (planetary) or the shell (drum)
  double contact_duration = 0;   // s: the shortest binary contact duration of the charge
  double ball_mass = 0;          // kg in the simulation
  double clinker_mass = 0;       // kg in the simulation
  int64_t balls = 0, clinker_particles = 0;
  double diameter = 0, length = 0;  // m: bowl or shell inner diameter; bowl height or slice
  double speed = 0;                 // rad/s: disk (planetary) or shell (drum)
  double critical_fraction = 0;     // drums
  double filling_fraction = 0;      // ball bed volume / mill volume
  // liner = "stl": the mesh wall (a contributor of the simulation); its loads and dissipation
  // count with the walls'.
  std::shared_ptr<MeshLiner> mesh_liner;
  // Drums: how run_mill measures the ball charge's shape in Morrell's terms while it samples
  // (the shell, the slice and the bed's packing); none for the planetary mill.
  std::optional<ChargeShapeOptions> charge_shape;
  // Wall power (W), walls and mesh liner together.
  double wall_power() const;
  // What the contacts in force have dissipated so far in their lives (J), the engine's
  // (Simulation::live_dissipation) and the mesh liner's: a window's dissipation is the totals
  // of the records streamed in it plus this at its end minus this at its start.
  double live_dissipation() const;
};

MillModel build_mill(const MillConfig& config);

// Checks a drum liner mesh (liner = "stl") against the drum: it spans z = 0 .. slice_length,
// lies within the shell radius + margin, and faces the axis. Returns the free radius, the
// nearest approach of the liner to the axis. Throws FileError naming the file and the rule.
double check_drum_liner_mesh(const TriangleMesh& mesh, const DrumGeometry& drum, double margin);

// The contact table of the mill's materials (0 steel, 1 clinker; walls are steel, or material 2,
// steel with contact.friction_wall, when that is given: wall_material). Each pair takes
// its law from contact.law or its own key (ContactParameters::law_of): the linear spring-dashpot
// or Hertz-Mindlin. hertz_table and linear_table give every pair the one law (the mesh liner
// uses the linear table's steel pairs).
dem::ContactModel contact_table(const ContactParameters& contact);
dem::ContactModel hertz_table(const ContactParameters& contact);
dem::LawTable<dem::LinearSpringDashpot> linear_table(const ContactParameters& contact);
int wall_material(const ContactParameters& contact);

}  // namespace clinker::mill
