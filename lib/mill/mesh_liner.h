// A triangle-mesh wall (a mill liner from an STL file) in rigid motion, as a ForceContributor of
// the DEM engine, with the engine's own linear spring-dashpot law.
//
// Contact of a sphere (centre x, radius R) with the mesh, in the mesh's body frame:
//   - candidates: the triangles binned in the grid cell of x (cells of side >= 2 R_max hold every
//     triangle whose box, grown by R_max, meets the cell), so a step costs O(N × triangles per
//     cell), not O(N × triangles);
//   - one-sided: a triangle counts only when x is on its outward side (its normal from the vertex
//     order) at a distance below R, and its closest point (face, edge or vertex) is within R;
//   - one contact per touched surface: face contacts first; an edge contact is dropped if it
//     belongs to a triangle already in face contact, if its closest point lies in the plane of
//     such a triangle (a coplanar neighbour), or if the same edge was already taken; a vertex
//     contact likewise (also dropped when on a taken edge). A ball on a flat or smoothly faceted
//     surface then feels one force, as on the analytic wall; on a ridge, one edge contact; in a
//     concave corner, one contact per face; finally, of contacts whose normals are within 30°
//     of each other only the deepest stays (a faceted curved surface or a shallow crease is one
//     smooth patch: two facets of a faceted cylinder must not both push);
//   - history: the tangential spring and the ledger's contact life follow a contact while its
//     feature stays the same, and are handed on when the ball moves onto a neighbouring feature
//     whose contact normal is within 30° of the old one (a ball rolling across facets keeps one
//     contact and one ledger record);
//   - the wall velocity at the contact point is the rigid motion's v_c + ω × (p − c);
//   - a periodic axis (the drum slice's z): the mesh must span exactly one period; a sphere near
//     either end is also tested at its periodic image.
// The loads (force, torque about the body origin, power = Σ f · v_wall), the dissipation of the
// step and the ledger records (sent to the simulation's ledger consumer, id_b = −1 − wall_index)
// match what the engine does for its analytic walls.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "dem/contact_laws.h"
#include "dem/neighbor_list.h"
#include "dem/simulation.h"
#include "dem/walls.h"
#include "mill/stl.h"

namespace clinker::mill {

struct MeshLinerOptions {
  dem::RigidMotion motion;
  dem::LawTable<dem::LinearSpringDashpot> table;  // the run's table; the wall uses `material`
  int material = 0;
  double max_radius = 0;   // m, the largest particle that may touch the mesh
  double period_z = 0;     // m, periodic length along body z (0: not periodic)
  int64_t wall_index = 0;  // ledger id_b = −1 − wall_index (after the engine's walls)
  int32_t group = -1;      // ledger group of the wall
  // m; when > 0, no point of the mesh is nearer the body z axis than this, so a particle whose
  // sphere lies inside that cylinder is not looked up (results unchanged, cost: the drum's inner
  // balls). 0: every particle is looked up.
  double free_radius = 0;
};

class MeshLiner : public dem::ForceContributor {
 public:
  MeshLiner(TriangleMesh mesh, MeshLinerOptions options);

  void add_forces(dem::Simulation& sim) override;
  double smallest_period(const dem::Simulation& sim) const override;
  double stored_energy(const dem::Simulation&) const override { return elastic_; }
  void particles_reordered(const std::vector<uint32_t>& order) override;

  const dem::WallLoad& load() const { return load_; }
  // With the ledger: what the contacts in force have dissipated so far in their lives (J; by
  // particle index, each particle's contacts in order), as Simulation::live_dissipation.
  double live_dissipation() const;
  std::size_t contacts() const;  // contacts in force now
  const TriangleMesh& mesh() const { return mesh_; }
  const MeshLinerOptions& options() const { return options_; }
  double cell_size() const { return cell_; }

 private:
  struct Contact {
    uint64_t key = 0;  // feature (face / edge / vertex) and periodic image
    dem::Vec3 normal;  // world, from the wall to the centre
    dem::Vec3 shear;
    dem::ContactLife life;
  };
  struct Candidate {
    uint64_t key;
    Feature feature;
    uint32_t triangle;
    dem::Vec3 point;  // body frame, on the unshifted sphere's side
    double distance;
  };
  void find(dem::Vec3 xb, double r, std::vector<Candidate>& out) const;

  TriangleMesh mesh_;
  MeshLinerOptions options_;
  std::vector<dem::Vec3> normals_;
  dem::Vec3 lo_, hi_;  // grid box (body frame)
  double cell_ = 0;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<uint32_t> cell_offset_, cell_triangles_;
  double z_min_ = 0, z_max_ = 0;
  std::vector<std::vector<Contact>> contacts_;  // per particle index
  dem::WallLoad load_;
  double elastic_ = 0;
  double last_time_ = -1;
};

}  // namespace clinker::mill
