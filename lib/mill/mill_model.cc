#include "mill/mill_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>

#include "core/error.h"
#include "dem/neighbor_list.h"
#include "dem/restitution.h"
#include "dem/rng.h"
#include "mill/liner_mesh.h"

namespace clinker::mill {
namespace {

using dem::Vec3;
constexpr double kPi = std::numbers::pi;
constexpr double kGravity = 9.80665;   // m/s^2, standard gravity
constexpr int kClassifyingChords = 8;  // chords per plate of the classifying liner (build_drum)

// Streams of the counter-based generator, so each draw has its own key.
enum Stream : uint64_t { kBallSize = 1, kClinkerSize, kPlaceX, kPlaceY, kPlaceZ };

double sphere_mass(double d, double density) { return density * kPi * d * d * d / 6.0; }

// Duration of a linear spring-dashpot contact, π / sqrt(k/m − (c/2m)²), for mass m and ratio ζ.
double linear_contact_duration(double k, double m, double zeta) {
  return kPi / (std::sqrt(k / m) * std::sqrt(1.0 - zeta * zeta));
}

std::vector<double> draw_diameters(uint64_t seed, uint64_t stream, double d_min, double d_max,
                                   double total_volume, int64_t count) {
  std::vector<double> d;
  double volume = 0;
  for (uint64_t n = 0;; ++n) {
    if (count > 0 && static_cast<int64_t>(n) >= count) break;
    if (count <= 0 && volume >= total_volume) break;
    const double u = dem::counter_uniform(seed, 0, stream, n);
    d.push_back(d_min + (d_max - d_min) * u);
    volume += kPi * d.back() * d.back() * d.back() / 6.0;
  }
  return d;
}

struct Placed {
  Vec3 position;
  double radius;
};

// Random sequential placement inside a cylinder of radius R and height H, axis through (cx, 0)
// along z (the P6's bowl, or a drum slice that its lattice cannot hold), largest particles first.
// Fails with a clear error, naming `where`, when the charge does not fit: a user error (too many
// balls or too much clinker for it).
std::vector<Placed> place_in_cylinder(std::vector<double> diameters, double cx, double radius,
                                      double height, uint64_t seed, std::vector<Placed> already,
                                      std::string_view where = "bowl") {
  std::sort(diameters.rbegin(), diameters.rend());
  std::vector<Placed> placed = std::move(already);
  const std::size_t first = placed.size();
  uint64_t counter = 0;
  for (double d : diameters) {
    const double r = 0.5 * d;
    bool ok = false;
    for (int attempt = 0; attempt < 20000 && !ok; ++attempt, ++counter) {
      const double rho = (radius - r) * std::sqrt(dem::counter_uniform(seed, 1, kPlaceX, counter));
      const double phi = 2 * kPi * dem::counter_uniform(seed, 1, kPlaceY, counter);
      const double z = r + (height - 2 * r) * dem::counter_uniform(seed, 1, kPlaceZ, counter);
      const Vec3 x{cx + rho * std::cos(phi), rho * std::sin(phi), z};
      ok = std::none_of(placed.begin(), placed.end(), [&](const Placed& q) {
        return dem::norm2(q.position - x) < (q.radius + r) * (q.radius + r);
      });
      if (ok) placed.push_back({x, r});
    }
    if (!ok) {
      throw ConfigError(fmt::format(
          "mill: cannot place {} particles of up to {:.3g} mm in the {} ({} placed): the charge "
          "does not fit; use fewer or smaller particles, or a larger {}",
          diameters.size(), 1e3 * diameters.front(), where, placed.size() - first, where));
    }
  }
  return placed;
}

// Clinker in a drum slice (axis z, periodic over 0..slice_length): on a cubic lattice of
// spacing 1.02 × the largest clinker diameter over the disc of radius `limit`, each site clear of
// every ball (across the periodic ends too), taken from the bottom (−y, gravity's side) up, as
// the balls' lattice is. The balls' staggered lattice leaves voids about half its largest ball
// wide (0.53 d at its tightest, a plane spacing of 1.02 d), so clinker finer than that starts in
// the ball bed, the rest above it, and it mixes in the warm-up. The
// sites are visited row by row and never stored: a 4.4 m drum holds ~1e8 sites for 2 mm clinker.
std::vector<Placed> place_clinker_in_slice(const std::vector<double>& diameters, double limit,
                                           double slice_length, const std::vector<Placed>& balls) {
  const double d_max = *std::max_element(diameters.begin(), diameters.end());
  const double s = 1.02 * d_max;
  const int nz = static_cast<int>(std::floor(slice_length / s));
  double ball_radius = 0;
  for (const Placed& b : balls) ball_radius = std::max(ball_radius, b.radius);
  // The balls bucketed by (x, y) in cells no narrower than a ball-clinker contact.
  const double cell = ball_radius + 0.5 * d_max, x0 = -limit - cell;
  const int n_cells = static_cast<int>(std::ceil(2.0 * (limit + cell) / cell)) + 1;
  auto cell_of = [&](double v) { return std::clamp(int((v - x0) / cell), 0, n_cells - 1); };
  std::vector<std::vector<std::size_t>> bucket(std::size_t(n_cells) * n_cells);
  for (std::size_t i = 0; i < balls.size(); ++i) {
    bucket[std::size_t(cell_of(balls[i].position.y)) * n_cells + cell_of(balls[i].position.x)]
        .push_back(i);
  }
  auto clear_of_balls = [&](Vec3 x, double r) {
    const int cx = cell_of(x.x), cy = cell_of(x.y);
    for (int iy = std::max(0, cy - 1); iy <= std::min(n_cells - 1, cy + 1); ++iy) {
      for (int ix = std::max(0, cx - 1); ix <= std::min(n_cells - 1, cx + 1); ++ix) {
        for (std::size_t i : bucket[std::size_t(iy) * n_cells + ix]) {
          Vec3 d = balls[i].position - x;
          d.z -= slice_length * std::round(d.z / slice_length);  // the nearest periodic image
          const double reach = balls[i].radius + r;
          if (dem::norm2(d) < reach * reach) return false;
        }
      }
    }
    return true;
  };
  std::vector<Placed> placed;
  if (nz >= 1) {
    for (double y = -limit; y <= limit && placed.size() < diameters.size(); y += s) {
      for (double x = -limit; x <= limit && placed.size() < diameters.size(); x += s) {
        if (x * x + y * y > limit * limit) continue;
        for (int iz = 0; iz < nz && placed.size() < diameters.size(); ++iz) {
          const Vec3 site{x, y, (iz + 0.5) * slice_length / nz};
          const double r = 0.5 * diameters[placed.size()];
          if (clear_of_balls(site, r)) placed.push_back({site, r});
        }
      }
    }
  }
  if (placed.size() < diameters.size()) {
    throw ConfigError(fmt::format(
        "clinker.mass: {} clinker particles do not fit the slice ({} placed on the free lattice "
        "sites beside the balls); lower clinker.mass or mill.filling_fraction",
        diameters.size(), placed.size()));
  }
  return placed;
}

void add_charge(MillModel& model, const std::vector<Placed>& placed, std::size_t balls,
                const MillConfig& c, const dem::Pose& pose) {
  for (std::size_t i = 0; i < placed.size(); ++i) {
    const bool ball = i < balls;
    dem::ParticleInit p;
    p.position = pose.to_world(placed[i].position);
    p.velocity = pose.velocity_at(p.position);  // start co-moving with the mill
    p.angular_velocity = pose.angular_velocity;
    p.radius = placed[i].radius;
    p.density = ball ? c.balls.density : c.clinker.density;
    p.material = ball ? 0 : 1;
    p.group = ball ? kBallGroup : kClinkerGroup;
    p.id = static_cast<int64_t>(i);
    model.simulation->add_particle(p);
    (ball ? model.ball_mass : model.clinker_mass) += sphere_mass(2 * p.radius, p.density);
  }
}

// Duration of an elastic Hertz impact at speed v, 2.87 (m*² / (R* E*² v))^(1/5) (Johnson,
// Contact Mechanics, 1985, §11.4); damping lengthens it a little.
double hertz_contact_duration(double e_star, double m_eff, double r_eff, double v) {
  return 2.87 * std::pow(m_eff * m_eff / (r_eff * e_star * e_star * v), 0.2);
}

// Duration of one pair's binary contact with its own law (contact.law, law_ball_ball, ...): Hertz
// at the reference impact speed `v_ref` (a Hertz contact is shorter the faster the impact), the
// linear law's half period whatever the speed.
double pair_contact_duration(const dem::ContactModel& model, int a, int b, double m_eff,
                             double r_eff, double v_ref) {
  const dem::LawParams p = dem::params_of(model, a, b);
  if (const auto* h = std::get_if<dem::HertzMindlin::Params>(&p)) {
    return hertz_contact_duration(h->e_star, m_eff, r_eff, v_ref);
  }
  const auto& l = std::get<dem::LinearSpringDashpot::Params>(p);
  return linear_contact_duration(l.kn, m_eff, l.zeta_n);
}

// The shortest contact duration over the pairs the charge can form (ball-ball, ball-wall,
// clinker-clinker, ...), from the smallest masses. `wall_speed`: the fastest wall point (m/s);
// twice it is the reference impact speed of a Hertz contact (our choice: balls thrown off the
// shell or the bowl wall meet at most at about that relative speed; the run reports the
// largest overlap reached). Ball-ball (m* = m/2, R* = r/2) is shorter than ball-wall (m, r) for
// either law ((m*²/R*)^(1/5) and sqrt(m*) are smaller), so walls need no term of their own.
double shortest_contact(const MillConfig& c, double wall_speed) {
  const dem::ContactModel model = contact_table(c.contact);
  const double v_ref = 2.0 * wall_speed;
  const double d_ball = c.balls.diameter_min;
  const double m_ball = sphere_mass(d_ball, c.balls.density);
  double shortest = pair_contact_duration(model, 0, 0, 0.5 * m_ball, 0.25 * d_ball, v_ref);
  if (c.clinker.enabled) {
    const double d_cl = c.clinker.diameter_min;
    const double m_cl = sphere_mass(d_cl, c.clinker.density);
    shortest =
        std::min(shortest, pair_contact_duration(model, 1, 1, 0.5 * m_cl, 0.25 * d_cl, v_ref));
    const double m_mixed = m_ball * m_cl / (m_ball + m_cl);
    const double r_mixed = 0.25 * d_ball * d_cl / (0.5 * (d_ball + d_cl));
    shortest = std::min(shortest, pair_contact_duration(model, 0, 1, m_mixed, r_mixed, v_ref));
  }
  return shortest;
}

// Long contacts (resting and rolling balls at the toe) are cut into ledger records of at most
// ten binary contact durations: our choice, long enough that a real impact is one record.
dem::SimulationOptions options_for(MillModel& m, const MillConfig& c, Vec3 gravity, double skin) {
  const double dt = c.run.time_step_fraction * m.contact_duration;
  dem::SimulationOptions o;
  o.dt = dt;
  o.gravity = gravity;
  o.skin = skin;
  o.threads = c.run.threads;
  o.resort_interval = 50;
  // Spheres without bonds: no force depends on their orientation and no output reports it, so
  // the quaternions are not advanced (a tenth of the step's cost in a drum; positions,
  // velocities and spin are bitwise the same either way).
  o.integrate_orientation = false;
  o.ledger.enabled = true;
  o.ledger.max_duration = 10.0 * m.contact_duration;
  m.ledger_sink = std::make_shared<dem::LedgerConsumer>();
  o.ledger.consumer = [sink = m.ledger_sink](std::span<const dem::CollisionRecord> records) {
    if (*sink) (*sink)(records);
  };
  return o;
}

MillModel build_planetary(const MillConfig& c) {
  const PlanetaryGeometry& g = c.planetary;
  MillModel m;
  m.kind = "planetary";
  m.diameter = g.bowl_diameter;
  m.length = g.bowl_height;
  m.speed = g.disk_speed;
  m.revolution_period = 2 * kPi / std::abs(g.disk_speed);
  // Fastest bowl-wall point: the disk's speed at the far rim plus the bowl's own rotation.
  m.contact_duration =
      shortest_contact(c, std::abs(g.disk_speed) * (g.sun_radius + 0.5 * g.bowl_diameter) +
                              std::abs(g.bowl_speed - g.disk_speed) * 0.5 * g.bowl_diameter);
  const double rb = 0.5 * g.bowl_diameter;
  const double reach = g.sun_radius + rb + 0.01;
  dem::Domain domain;
  domain.lo = {-reach, -reach, -0.01};
  domain.hi = {reach, reach, g.bowl_height + 0.01};
  const double d_small = c.clinker.enabled ? c.clinker.diameter_min : c.balls.diameter_min;
  m.simulation = std::make_unique<dem::Simulation>(
      domain, contact_table(c.contact),
      options_for(m, c, {0, 0, -kGravity}, c.run.skin > 0 ? c.run.skin : 0.25 * d_small));

  dem::RigidMotion motion;
  motion.stages.push_back({{0, 0, 0}, {0, 0, 1}, g.disk_speed, 0, {}});
  motion.stages.push_back({{g.sun_radius, 0, 0}, {0, 0, 1}, g.bowl_speed - g.disk_speed, 0, {}});
  const Vec3 axis_point{g.sun_radius, 0, 0.5 * g.bowl_height};
  auto wall = [&](std::string name, dem::WallGeometry geometry) {
    dem::Wall w;
    w.name = std::move(name);
    w.geometry = geometry;
    w.motion = motion;
    w.material = wall_material(c.contact);
    m.simulation->add_wall(std::move(w));
  };
  wall("bowl", dem::CylinderInsideWall{axis_point, {0, 0, 1}, rb, g.bowl_height});
  wall("bottom", dem::PlaneWall{{g.sun_radius, 0, 0}, {0, 0, 1}, rb});
  wall("lid", dem::PlaneWall{{g.sun_radius, 0, g.bowl_height}, {0, 0, -1}, rb});

  auto balls = draw_diameters(c.run.seed, kBallSize, c.balls.diameter_min, c.balls.diameter_max, 0,
                              c.balls.count);
  auto placed = place_in_cylinder(balls, g.sun_radius, rb, g.bowl_height, c.run.seed, {});
  if (c.clinker.enabled) {
    const double volume = c.clinker.mass / c.clinker.density;
    auto clinker = draw_diameters(c.run.seed, kClinkerSize, c.clinker.diameter_min,
                                  c.clinker.diameter_max, volume, 0);
    m.clinker_particles = static_cast<int64_t>(clinker.size());
    placed = place_in_cylinder(clinker, g.sun_radius, rb, g.bowl_height, c.run.seed + 1, placed);
  }
  m.balls = static_cast<int64_t>(balls.size());
  add_charge(m, placed, balls.size(), c, motion.pose_at(0));
  const double bowl_volume = kPi * rb * rb * g.bowl_height;
  m.filling_fraction = m.ball_mass / c.balls.density / (1.0 - 0.4) / bowl_volume;
  return m;
}

MillModel build_drum(const MillConfig& c) {
  const DrumGeometry& g = c.drum;
  MillModel m;
  m.kind = "drum";
  m.diameter = g.diameter;
  m.length = g.slice_length;
  m.speed = g.speed;
  m.critical_fraction = g.critical_fraction;
  m.filling_fraction = g.filling_fraction;
  m.revolution_period = 2 * kPi / g.speed;
  ChargeShapeOptions shape;
  shape.shell_radius = 0.5 * g.diameter;
  shape.slice_length = g.slice_length;
  shape.shell_speed = g.speed;
  shape.bed_packing = 1.0 - g.bed_porosity;
  m.charge_shape = shape;
  const double R = 0.5 * g.diameter;
  m.contact_duration = shortest_contact(c, std::abs(g.speed) * R);
  if (g.slice_length < 2.0 * c.balls.diameter_max) {
    throw ConfigError(
        fmt::format("mill.slice_length = {:.3g} m: must be at least two of the "
                    "largest balls ({:.3g} m) for the periodic slice",
                    g.slice_length, 2 * c.balls.diameter_max));
  }
  const double d_small = c.clinker.enabled ? c.clinker.diameter_min : c.balls.diameter_min;
  const double skin = c.run.skin > 0 ? c.run.skin : 0.1 * d_small;
  if (!(g.slice_length >=
        dem::NeighborList::shortest_periodic_length(c.balls.diameter_max + skin))) {
    // The engine's periodic cell list needs two cells of (largest diameter + skin); refused
    // here too, so that the message names the mill's keys.
    throw ConfigError(fmt::format(
        "mill.slice_length = {:.4g} m: the periodic slice must be longer than 2 × (largest ball "
        "{:.4g} m + run.skin {:.4g} m) = {:.4g} m; lengthen the slice or lower run.skin",
        g.slice_length, c.balls.diameter_max, skin, 2.0 * (c.balls.diameter_max + skin)));
  }
  dem::Domain domain;
  domain.lo = {-R - 0.05, -R - 0.05, 0};
  domain.hi = {R + 0.05, R + 0.05, g.slice_length};
  domain.periodic = {false, false, true};
  m.simulation = std::make_unique<dem::Simulation>(domain, contact_table(c.contact),
                                                   options_for(m, c, {0, -kGravity, 0}, skin));
  dem::RigidMotion shell_motion;
  shell_motion.stages.push_back({{0, 0, 0}, {0, 0, 1}, g.speed, 0, {}});
  double inner = g.liner == "lifting" ? R - g.lifter_height : R;
  if (g.liner == "stl" || g.liner == "classifying") {
    if (c.contact.law_of(0, 0) != "linear") {
      throw ConfigError(fmt::format(
          "contact.law = \"hertz\" (or contact.law_ball_ball) with mill.liner = \"{}\": the "
          "mesh liner has the linear spring-dashpot law only, and ball-liner contacts take the "
          "ball-ball law; use contact.law = \"linear\" or an analytic liner",
          g.liner));
    }
    TriangleMesh mesh;
    if (g.liner == "stl") {
      mesh = read_stl(g.liner_file, g.liner_scale);
      inner = check_drum_liner_mesh(mesh, g, 0.05);
    } else {
      // The stepped profile through the mesh liner: 8 chords per plate put the vertices on the
      // spiral and its chords within R (p/8)² / 8 of it (0.05 mm for 58 plates on 2.2 m, well
      // below the ~1-3 mm impact overlaps of chamber 2's soft contacts).
      mesh = drum_liner_mesh(g, kClassifyingChords);
      inner = R - g.plate_step;
    }
    MeshLinerOptions mo;
    mo.motion = shell_motion;
    mo.table = linear_table(c.contact);
    mo.material = wall_material(c.contact);
    mo.max_radius = 0.5 * c.largest_diameter();
    mo.period_z = g.slice_length;
    mo.wall_index = 0;
    // The profile's nearest approach to the axis is R − plate_step (the step tops), exactly; the
    // margin covers the vertices' rounding. Not set for an STL (its check measures the nearest
    // approach on the facets' edges, which a facet spanning the axis would undercut).
    if (g.liner == "classifying") mo.free_radius = inner - 1e-9 * R;
    m.mesh_liner = std::make_shared<MeshLiner>(std::move(mesh), std::move(mo));
    m.simulation->add_contributor(m.mesh_liner);
  } else {
    dem::Wall shell;
    shell.name = "shell";
    shell.geometry = dem::CylinderInsideWall{{0, 0, 0}, {0, 0, 1}, R, 0};
    shell.motion = shell_motion;
    shell.material = wall_material(c.contact);
    m.simulation->add_wall(shell);
  }
  if (g.lifters > 0) {
    dem::Wall bars;
    bars.name = "lifters";
    bars.geometry = dem::LifterBarsWall{R, g.lifters, g.lifter_height, g.lifter_width,
                                        g.lifter_face_angle.value_or(0.0)};
    bars.motion = shell_motion;
    bars.material = wall_material(c.contact);
    m.simulation->add_wall(std::move(bars));
  }

  // The charge: ball volume (1 − porosity) J π R² L, placed on a loose lattice from the bottom
  // up; it settles during the warm-up. Neighbouring columns are staggered by half a plane
  // spacing along the axis: on a plain cubic lattice the planes (≥ 1.02 d_max apart) never
  // touch, and since no drum force has an axial component, every ball stayed in its plane
  // (the charge was nz independent 2-D monolayers, packing 0.385; found in the tenth session).
  const double solid = (1.0 - g.bed_porosity) * g.filling_fraction * kPi * R * R * g.slice_length;
  auto balls =
      draw_diameters(c.run.seed, kBallSize, c.balls.diameter_min, c.balls.diameter_max, solid, 0);
  const double s = 1.02 * c.balls.diameter_max;
  const double limit = inner - 0.51 * c.balls.diameter_max;
  std::vector<Vec3> sites;
  const int nz = std::max(1, static_cast<int>(std::floor(g.slice_length / s)));
  int row = 0;
  for (double y = -limit; y <= limit; y += s, ++row) {
    int column = 0;
    for (double x = -limit; x <= limit; x += s, ++column) {
      if (x * x + y * y > limit * limit) continue;
      const double stagger = 0.5 * ((row + column) % 2);
      for (int iz = 0; iz < nz; ++iz) {
        sites.push_back({x, y, (iz + 0.25 + stagger) * g.slice_length / nz});
      }
    }
  }
  std::stable_sort(sites.begin(), sites.end(), [](Vec3 a, Vec3 b) { return a.y < b.y; });
  std::vector<Placed> placed;
  if (sites.size() >= balls.size()) {
    for (std::size_t i = 0; i < balls.size(); ++i) placed.push_back({sites[i], 0.5 * balls[i]});
  } else {
    // The lattice's spacing is the largest ball's, so a wide size range may not fit it (Bond's
    // 15.2-44.4 mm at 19 % in a 305 mm slice: 145 balls, 144 sites). Then the balls go in at
    // random, largest first, anywhere in the shell's free disc, each a radius clear of the slice
    // ends (so none overlaps across them), and fall into a bed in the warm-up.
    placed = place_in_cylinder(balls, 0.0, inner - 0.01 * c.balls.diameter_max, g.slice_length,
                               c.run.seed, {}, "slice");
  }
  m.balls = static_cast<int64_t>(balls.size());
  if (c.clinker.enabled) {
    const double volume = c.clinker.mass / c.clinker.density;
    const auto clinker = draw_diameters(c.run.seed, kClinkerSize, c.clinker.diameter_min,
                                        c.clinker.diameter_max, volume, 0);
    const auto grains = place_clinker_in_slice(clinker, inner - 0.51 * c.clinker.diameter_max,
                                               g.slice_length, placed);
    placed.insert(placed.end(), grains.begin(), grains.end());
    m.clinker_particles = static_cast<int64_t>(clinker.size());
  }
  add_charge(m, placed, balls.size(), c, shell_motion.pose_at(0));
  return m;
}

}  // namespace

double MillModel::wall_power() const {
  double p = 0;
  for (std::size_t w = 0; w < simulation->walls().size(); ++w) p += simulation->wall_load(w).power;
  if (mesh_liner) p += mesh_liner->load().power;
  return p;
}

double MillModel::live_dissipation() const {
  return simulation->live_dissipation() + (mesh_liner ? mesh_liner->live_dissipation() : 0.0);
}

namespace {

// The materials: steel (0), clinker (1) and, when contact.friction_wall is given, the liner (2):
// steel in stiffness, elasticity and restitution, with its own friction for every contact with
// it. Otherwise walls are steel (0).
int material_count(const ContactParameters& c) { return c.friction_wall ? 3 : 2; }
int as_bulk(int material) { return material == 2 ? 0 : material; }

// The friction of pair a, b: the lower of the two materials' (the weaker surface limits it), or
// the liner's for a contact with the liner (material 2).
double pair_friction(const ContactParameters& c, int a, int b) {
  if (a == 2 || b == 2) return *c.friction_wall;
  const double mu[2] = {c.friction_ball, c.friction_clinker};
  return std::min(mu[a], mu[b]);
}

// Rolling resistance of a pair: contact.rolling_friction_clinker when clinker (material 1) is
// one of the two, else none (balls and liner are smooth steel).
double pair_rolling_friction(const ContactParameters& c, int a, int b) {
  return (a == 1 || b == 1) ? c.rolling_friction_clinker.value_or(0.0) : 0.0;
}

// Work of adhesion of a pair: contact.work_of_adhesion_clinker when clinker is one of the two,
// else none (steel on steel does not stick).
double pair_work_of_adhesion(const ContactParameters& c, int a, int b) {
  return (a == 1 || b == 1) ? c.work_of_adhesion_clinker.value_or(0.0) : 0.0;
}

// Linear spring-dashpot pair of steel (0), clinker (1) or the liner (2, steel): the pair stiffness
// is the harmonic mean of the two materials' (so like pairs get their own value), restitution the
// lower of the two, friction pair_friction, rolling resistance pair_rolling_friction, adhesion
// pair_work_of_adhesion.
dem::LinearSpringDashpot::Params linear_pair(const ContactParameters& c, int a, int b) {
  const double k[2] = {c.ball_stiffness, c.clinker_stiffness};
  const double e[2] = {c.restitution_ball, c.restitution_clinker};
  const int u = as_bulk(a), v = as_bulk(b);
  dem::LinearSpringDashpot::Params p;
  p.kn = 2.0 * k[u] * k[v] / (k[u] + k[v]);
  p.kt = c.tangential_ratio * p.kn;
  // The mill's contacts do not pull (f_n clipped at 0), so ζ comes from the no-tension
  // restitution; the textbook ζ(e) would make them rebound faster than configured.
  p.zeta_n = dem::damping_ratio_for_restitution_without_tension(std::min(e[u], e[v]));
  p.zeta_t = p.zeta_n;
  p.friction = pair_friction(c, a, b);
  p.rolling_friction = pair_rolling_friction(c, a, b);
  p.work_of_adhesion = pair_work_of_adhesion(c, a, b);
  return p;
}

// Hertz-Mindlin pair of steel (0), clinker (1) or the liner (2, steel): E* and G* of the two
// materials' elastic constants (contact_laws.h), restitution damping (Tsuji's, through β) from
// the lower of the two restitutions, friction pair_friction, rolling resistance
// pair_rolling_friction and adhesion pair_work_of_adhesion, as in the linear table.
dem::HertzMindlin::Params hertz_pair(const ContactParameters& c, int a, int b) {
  const double E[2] = {c.youngs_modulus_ball, c.youngs_modulus_clinker};
  const double nu = c.poisson_ratio;
  const double e[2] = {c.restitution_ball, c.restitution_clinker};
  const int u = as_bulk(a), v = as_bulk(b);
  dem::HertzMindlin::Params p;
  p.e_star = 1.0 / ((1 - nu * nu) / E[u] + (1 - nu * nu) / E[v]);
  const double G[2] = {E[u] / (2 * (1 + nu)), E[v] / (2 * (1 + nu))};
  p.g_star = 1.0 / ((2 - nu) / G[0] + (2 - nu) / G[1]);
  const double le = std::log(std::min(e[u], e[v]));
  p.beta = -le / std::sqrt(le * le + kPi * kPi);
  p.friction = pair_friction(c, a, b);
  p.rolling_friction = pair_rolling_friction(c, a, b);
  p.work_of_adhesion = pair_work_of_adhesion(c, a, b);
  return p;
}

}  // namespace

// Each pair with its own law (contact.law, or law_ball_ball / law_ball_clinker /
// law_clinker_clinker); one law for all pairs gives that law's single table, as before
// per-pair laws existed.
dem::ContactModel contact_table(const ContactParameters& c) {
  const int n = material_count(c);
  std::vector<dem::LawParams> pairs;
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      if (c.law_of(as_bulk(a), as_bulk(b)) == "hertz") {
        pairs.emplace_back(hertz_pair(c, a, b));
      } else {
        pairs.emplace_back(linear_pair(c, a, b));
      }
    }
  }
  return dem::make_contact_model(n, pairs);
}

dem::ContactModel hertz_table(const ContactParameters& c) {
  dem::LawTable<dem::HertzMindlin> table;
  table.n_materials = material_count(c);
  for (int a = 0; a < table.n_materials; ++a) {
    for (int b = 0; b < table.n_materials; ++b) table.pair.push_back(hertz_pair(c, a, b));
  }
  return table;
}

dem::LawTable<dem::LinearSpringDashpot> linear_table(const ContactParameters& c) {
  dem::LawTable<dem::LinearSpringDashpot> table;
  table.n_materials = material_count(c);
  for (int a = 0; a < table.n_materials; ++a) {
    for (int b = 0; b < table.n_materials; ++b) table.pair.push_back(linear_pair(c, a, b));
  }
  return table;
}

int wall_material(const ContactParameters& c) { return c.friction_wall ? 2 : 0; }

double check_drum_liner_mesh(const TriangleMesh& mesh, const DrumGeometry& g, double margin) {
  const double R = 0.5 * g.diameter, L = g.slice_length;
  const std::string& file = g.liner_file;
  double z_lo = 1e300, z_hi = -1e300, r_hi = 0, r_lo = 1e300;
  for (const Vec3& v : mesh.vertices) {
    z_lo = std::min(z_lo, v.z), z_hi = std::max(z_hi, v.z);
    r_hi = std::max(r_hi, std::hypot(v.x, v.y));
  }
  const double tol = 1e-6 * L;
  if (std::abs(z_lo) > tol || std::abs(z_hi - L) > tol) {
    throw FileError(fmt::format(
        "liner STL {}: spans z = {:.6g} .. {:.6g} m; the periodic slice needs the liner "
        "extruded over exactly z = 0 .. mill.slice_length = {:.6g} m (check liner_units)",
        file, z_lo, z_hi, L));
  }
  if (r_hi > R + margin) {
    throw FileError(fmt::format(
        "liner STL {}: reaches {:.6g} m from the axis, beyond the shell radius {:.6g} m + {:.3g} "
        "m; "
        "the mesh must lie inside the drum of mill.diameter, axis z through the origin (check "
        "liner_units)",
        file, r_hi, R, margin));
  }
  // Facing: the area-weighted normals must point towards the axis, and the charge's free radius
  // is the nearest approach of a facet's edges to the axis (in the cross-section).
  double facing = 0, area = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    Vec3 centre{};
    for (uint32_t k : tri) centre += (1.0 / 3.0) * mesh.vertices[k];
    const double rho = std::hypot(centre.x, centre.y);
    const double a = mesh.area(t);
    area += a;
    if (rho > 0) facing -= a * (mesh.normal(t).x * centre.x + mesh.normal(t).y * centre.y) / rho;
    for (int e = 0; e < 3; ++e) {
      const Vec3 p = mesh.vertices[tri[e]], q = mesh.vertices[tri[(e + 1) % 3]];
      const double dx = q.x - p.x, dy = q.y - p.y, len2 = dx * dx + dy * dy;
      const double u = len2 > 0 ? std::clamp(-(p.x * dx + p.y * dy) / len2, 0.0, 1.0) : 0.0;
      r_lo = std::min(r_lo, std::hypot(p.x + u * dx, p.y + u * dy));
    }
  }
  if (!(facing > 0.5 * area)) {
    throw FileError(fmt::format(
        "liner STL {}: the facets face away from the mill axis (area-weighted inward facing "
        "{:.2f}, must be > 0.5); facets must be wound counter-clockwise seen from the charge",
        file, area > 0 ? facing / area : 0.0));
  }
  return r_lo;
}

MillModel build_mill(const MillConfig& config) {
  return config.kind == "planetary" ? build_planetary(config) : build_drum(config);
}

}  // namespace clinker::mill
