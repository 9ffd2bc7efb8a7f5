// The mill's contact table against what it is configured to do: a single ball dropped onto a
// steel plane rebounds with the configured coefficient of restitution, and snapshots hold the
// charge they were taken of (label: unit; < 1 s).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "core/config.h"
#include "core/error.h"
#include "dem/restitution.h"
#include "mill/mesh_liner.h"
#include "mill/mill_config.h"
#include "mill/mill_model.h"
#include "mill/snapshots.h"
#include "mill/stl.h"

namespace clinker::mill {
namespace {

MillConfig config_of(std::string_view toml) {
  auto doc = config::Document::from_string(toml, "test.toml");
  MillConfig c = read_mill_config(doc.root());
  doc.finish();
  return c;
}

// A drum of 0.4 m with an 0.1 m slice: `kSmallDrum + liner keys + kSmallDrumBalls`.
const std::string kSmallDrum =
    "[mill]\nkind = \"drum\"\ndiameter = \"0.4 m\"\nslice_length = \"0.1 m\"\n";
const std::string kSmallDrumBalls = "[balls]\ndiameter_min = \"18 mm\"\ndiameter_max = \"22 mm\"\n";

// A config as read, with its resolved TOML (defaults included: what the checkpoint identity
// hashes).
struct Resolved {
  MillConfig config;
  std::string toml;
};
Resolved resolve(std::string_view toml) {
  auto doc = config::Document::from_string(toml, "test.toml");
  Resolved r{read_mill_config(doc.root()), {}};
  doc.finish();
  r.toml = doc.resolved_toml();
  return r;
}

// The ConfigError a config raises, or "accepted".
std::string config_message(std::string_view toml) {
  try {
    config_of(toml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "accepted";
}

// Normal impact of a sphere (diameter d, steel or clinker) on a fixed steel plane at speed v,
// no gravity; returns the rebound speed over the impact speed.
double rebound_ratio(const ContactParameters& contact, double d, double density, int material,
                     double v, double dt_fraction) {
  dem::Domain domain;
  domain.lo = {-1, -1, -1};
  domain.hi = {1, 1, 1};
  dem::SimulationOptions o;
  o.gravity = {0, 0, 0};
  const double m = density * M_PI * d * d * d / 6.0;
  const dem::ContactModel model = contact_table(contact);
  const auto& table = std::get<dem::LawTable<dem::LinearSpringDashpot>>(model);
  const auto& p = table.at(material, 0);
  const double duration = M_PI / (std::sqrt(p.kn / m) * std::sqrt(1 - p.zeta_n * p.zeta_n));
  o.dt = dt_fraction * duration;
  o.skin = 0.05 * d;
  dem::Simulation sim(domain, model, o);
  dem::Wall floor;
  floor.name = "floor";
  floor.geometry = dem::PlaneWall{{0, 0, 0}, {0, 0, 1}, 0};
  sim.add_wall(floor);
  dem::ParticleInit b;
  b.position = {0, 0, 0.5 * d + 1e-6};
  b.velocity = {0, 0, -v};
  b.radius = 0.5 * d;
  b.density = density;
  b.material = material;
  sim.add_particle(b);
  const auto steps = static_cast<int64_t>(std::ceil(3 * duration / o.dt));
  sim.run(steps);
  return sim.particles().velocity[0].z / v;
}

// The damping ratio is set from e for the no-tension linear spring-dashpot (Schwager & Pöschel
// 2007, lib/dem/restitution.h); velocity Verlet reproduces it to O(dt): at dt = t_c/50 within
// 1 %. (The textbook ζ(e), which assumes a tensile force at the end of the contact, gave 0.811
// for 0.8, 0.555 for 0.5 and 0.397 for 0.3 here.)
TEST(MillContacts, BallOnSteelReboundsWithTheConfiguredRestitution) {
  MillConfig c = config_of("[mill]\nkind = \"drum\"\n");
  for (double v : {0.5, 2.0, 6.0}) {
    EXPECT_NEAR(rebound_ratio(c.contact, 0.06, 7850, 0, v, 0.02), c.contact.restitution_ball,
                0.01 * c.contact.restitution_ball)
        << "steel ball at " << v << " m/s";
  }
  MillConfig soft = config_of("[mill]\nkind = \"drum\"\n[contact]\nrestitution_ball = 0.5\n");
  EXPECT_NEAR(rebound_ratio(soft.contact, 0.02, 7850, 0, 3.0, 0.02), 0.5, 0.005);
  EXPECT_THROW(config_of("[mill]\nkind = \"drum\"\n[contact]\nrestitution_ball = 0.1\n"),
               ConfigError);
  // Clinker on steel takes the lower of the two restitutions.
  EXPECT_NEAR(rebound_ratio(c.contact, 0.003, 3150, 1, 3.0, 0.02), c.contact.restitution_clinker,
              0.01 * c.contact.restitution_clinker);
}

// Normal impact on a fixed steel plane with contact.law = "hertz", no gravity: the rebound
// ratio and the time the sphere spent touching the plane.
struct Impact {
  double rebound = 0, duration = 0;
};
Impact hertz_impact(const ContactParameters& contact, double d, double density, int material,
                    double v, double steps_per_contact) {
  dem::Domain domain;
  domain.lo = {-1, -1, -1};
  domain.hi = {1, 1, 1};
  const dem::ContactModel model = contact_table(contact);
  const auto& prm = std::get<dem::LawTable<dem::HertzMindlin>>(model).at(material, 0);
  const double r = 0.5 * d, m = density * M_PI * d * d * d / 6.0;
  // Sphere on a plane: m* = m, R* = r (E* of the pair already holds both materials).
  const double t_hertz = 2.87 * std::pow(m * m / (r * prm.e_star * prm.e_star * v), 0.2);
  dem::SimulationOptions o;
  o.gravity = {0, 0, 0};
  o.dt = t_hertz / steps_per_contact;
  o.skin = 0.05 * d;
  dem::Simulation sim(domain, model, o);
  dem::Wall floor;
  floor.name = "floor";
  floor.geometry = dem::PlaneWall{{0, 0, 0}, {0, 0, 1}, 0};
  sim.add_wall(floor);
  dem::ParticleInit b;
  b.position = {0, 0, r + 0.5 * v * o.dt};  // touches within the first step
  b.velocity = {0, 0, -v};
  b.radius = r;
  b.density = density;
  b.material = material;
  sim.add_particle(b);
  Impact out;
  int64_t touching = 0;
  for (int64_t k = 0; k < static_cast<int64_t>(3 * steps_per_contact); ++k) {
    sim.step();
    if (sim.particles().position[0].z < r) ++touching;
  }
  out.rebound = sim.particles().velocity[0].z / v;
  out.duration = static_cast<double>(touching) * o.dt;
  return out;
}

// contact.law = "hertz" (the engine's Hertz-Mindlin law). Without damping (e = 1) a sphere on
// the plane rebounds at its impact speed and stays in contact for Johnson's elastic Hertz time
// 2.87 (m*²/(R* E*² v))^(1/5) (Contact Mechanics, 1985, §11.4): 200 steps per contact resolve
// it to 0.5 % of a step count, and 2.87 is the rounded 2.868, so 1 %. With restitution damping
// (Tsuji's δ^(1/4) dashpot, β from e) the rebound ratio does not depend on the impact speed
// (Tsuji, Tanaka & Ishida, Powder Technol. 71 (1992) 239): 0.5 to 6 m/s within 1 %.
TEST(MillContacts, HertzBallOnSteelHasTheHertzContactTimeAndASpeedIndependentRestitution) {
  MillConfig elastic =
      config_of("[mill]\nkind = \"drum\"\n[contact]\nlaw = \"hertz\"\nrestitution_ball = 1\n");
  const double d = 0.06, rho = 7850;
  for (double v : {0.5, 4.0}) {
    const Impact i = hertz_impact(elastic.contact, d, rho, 0, v, 200);
    const auto model = contact_table(elastic.contact);
    const double e_star = std::get<dem::LawTable<dem::HertzMindlin>>(model).at(0, 0).e_star;
    const double m = rho * M_PI * d * d * d / 6.0;
    const double t_hertz = 2.87 * std::pow(m * m / (0.5 * d * e_star * e_star * v), 0.2);
    EXPECT_NEAR(i.rebound, 1.0, 1e-3) << v << " m/s";
    EXPECT_NEAR(i.duration, t_hertz, 0.01 * t_hertz) << v << " m/s";
  }
  MillConfig damped = config_of("[mill]\nkind = \"drum\"\n[contact]\nlaw = \"hertz\"\n");
  const double e_slow = hertz_impact(damped.contact, d, rho, 0, 0.5, 100).rebound;
  for (double v : {2.0, 6.0}) {
    EXPECT_NEAR(hertz_impact(damped.contact, d, rho, 0, v, 100).rebound, e_slow, 0.01 * e_slow)
        << v << " m/s";
  }
  // β(e) is the linear model's mapping; on Tsuji's dashpot without tension it gives 0.808 for
  // e = 0.8 (measured here, docs/mill.md): within 2 % of the configured value.
  std::printf("hertz rebound ratio at e = %.2f: %.4f\n", damped.contact.restitution_ball, e_slow);
  EXPECT_NEAR(e_slow, damped.contact.restitution_ball, 0.02 * damped.contact.restitution_ball);
  // The mesh liner has the linear law only.
  EXPECT_THROW(build_mill(config_of("[mill]\nkind = \"drum\"\nliner = \"stl\"\n"
                                    "liner_file = \"x.stl\"\n[contact]\nlaw = \"hertz\"\n")),
               ConfigError);
}

// A drum and a P6 build with the Hertz law: dt is the configured fraction of the Hertz
// contact at twice the fastest wall speed.
TEST(MillContacts, HertzMillsBuildWithTheHertzTimeStep) {
  for (const char* kind : {"drum", "planetary"}) {
    MillConfig c =
        config_of(std::string("[mill]\nkind = \"") + kind + "\"\n[contact]\nlaw = \"hertz\"\n");
    MillModel m = build_mill(c);
    EXPECT_TRUE(std::holds_alternative<dem::LawTable<dem::HertzMindlin>>(m.simulation->model()));
    EXPECT_NEAR(m.simulation->options().dt, c.run.time_step_fraction * m.contact_duration,
                1e-12 * m.contact_duration);
    m.simulation->run(20);
    EXPECT_TRUE(std::isfinite(m.simulation->particles().velocity[0].x)) << kind;
  }
}

// Each law takes only its own elastic keys: the other law's are refused with a message that
// names the law, and a linear config's resolved form has no Hertz constants.
TEST(MillContacts, ElasticKeysBelongToTheirLaw) {
  EXPECT_NE(config_message("[mill]\nkind = \"drum\"\n[contact]\nlaw = \"hertz\"\n"
                           "ball_stiffness = \"1e6 N/m\"\n")
                .find("ball_stiffness"),
            std::string::npos);
  const std::string linear =
      config_message("[mill]\nkind = \"drum\"\n[contact]\nyoungs_modulus_ball = \"200 GPa\"\n");
  EXPECT_NE(linear.find("youngs_modulus_ball"), std::string::npos) << linear;
  EXPECT_NE(linear.find("law = \"hertz\""), std::string::npos) << linear;
  MillConfig hertz = config_of(
      "[mill]\nkind = \"drum\"\n[contact]\nlaw = \"hertz\"\n"
      "youngs_modulus_ball = \"200 GPa\"\n");
  EXPECT_DOUBLE_EQ(hertz.contact.youngs_modulus_ball, 200e9);
}

// The shipped P6 with Hertz clinker contacts (data/mills/p6_clinker_hertz.toml): the clinker
// pairs take Hertz-Mindlin with clinker's 145 GPa, the steel pairs keep the linear law, and the
// time step is 1/25 of the elastic Hertz contact of two of the smallest clinker particles at
// twice the fastest wall speed (Johnson 1985, §11.4: 2.87 (m*²/(R* E*² v))^(1/5)), computed here
// from the config's inputs. Tolerance 1e-12: the same closed form, different operation order.
TEST(MillContacts, ShippedHertzClinkerConfigStepsOnTheClinkerHertzContact) {
  const auto path = std::filesystem::path(MILL_DATA_DIR) / "p6_clinker_hertz.toml";
  auto doc = config::Document::from_file(path);
  MillConfig c = read_mill_config(doc.root(), path.parent_path());
  doc.finish();
  EXPECT_EQ(c.contact.law_of(0, 0), "linear");
  EXPECT_EQ(c.contact.law_of(0, 1), "hertz");
  EXPECT_EQ(c.contact.law_of(1, 1), "hertz");
  EXPECT_DOUBLE_EQ(c.contact.youngs_modulus_clinker, 145e9);
  const MillModel m = build_mill(c);
  ASSERT_TRUE(std::holds_alternative<dem::PairLawTable>(m.simulation->model()));
  EXPECT_EQ(dem::law_of(m.simulation->model(), 0, 0), dem::LawId::kLinear);
  EXPECT_EQ(dem::law_of(m.simulation->model(), 1, 1), dem::LawId::kHertzMindlin);

  const PlanetaryGeometry& g = c.planetary;
  const double rb = 0.5 * g.bowl_diameter;
  const double v = 2.0 * (std::abs(g.disk_speed) * (g.sun_radius + rb) +
                          std::abs(g.bowl_speed - g.disk_speed) * rb);
  const double d = c.clinker.diameter_min;
  const double m_eff = 0.5 * c.clinker.density * std::numbers::pi * d * d * d / 6.0;
  const double nu = c.contact.poisson_ratio;
  const double e_star = c.contact.youngs_modulus_clinker / (2.0 * (1.0 - nu * nu));
  const double t_hertz = 2.87 * std::pow(m_eff * m_eff / (0.25 * d * e_star * e_star * v), 0.2);
  EXPECT_NEAR(m.simulation->options().dt, 0.04 * t_hertz, 1e-12 * t_hertz);
}

// Per-pair laws: contact.law is every pair's default, law_ball_ball / law_ball_clinker /
// law_clinker_clinker override it; the P6 with clinker then runs a mixed table (linear between
// steel bodies, Hertz-Mindlin with clinker) with the time step of its shortest pair.
TEST(MillContacts, PerPairLawsBuildAMixedTableAndRefuseBadOnes) {
  const std::string mixed_toml =
      "[mill]\nkind = \"planetary\"\n[clinker]\nenabled = true\n[contact]\n"
      "law_ball_clinker = \"hertz\"\nlaw_clinker_clinker = \"hertz\"\n"
      "youngs_modulus_clinker = \"100 GPa\"\n";
  MillConfig c = config_of(mixed_toml);
  const dem::ContactModel model = contact_table(c.contact);
  ASSERT_TRUE(std::holds_alternative<dem::PairLawTable>(model));
  EXPECT_EQ(dem::law_of(model, 0, 0), dem::LawId::kLinear);
  EXPECT_EQ(dem::law_of(model, 0, 1), dem::LawId::kHertzMindlin);
  EXPECT_EQ(dem::law_of(model, 1, 0), dem::LawId::kHertzMindlin);
  EXPECT_EQ(dem::law_of(model, 1, 1), dem::LawId::kHertzMindlin);
  // Each pair's parameters are those its law would have in a single-law table.
  const auto hertz = hertz_table(c.contact);
  EXPECT_EQ(std::get<dem::HertzMindlin::Params>(dem::params_of(model, 1, 1)).e_star,
            std::get<dem::LawTable<dem::HertzMindlin>>(hertz).at(1, 1).e_star);
  EXPECT_EQ(std::get<dem::LinearSpringDashpot::Params>(dem::params_of(model, 0, 0)).kn,
            linear_table(c.contact).at(0, 0).kn);
  MillModel m = build_mill(c);
  EXPECT_TRUE(std::holds_alternative<dem::PairLawTable>(m.simulation->model()));
  EXPECT_GT(m.clinker_particles, 0);
  EXPECT_NEAR(m.simulation->options().dt, c.run.time_step_fraction * m.contact_duration,
              1e-12 * m.contact_duration);
  m.simulation->run(20);
  EXPECT_TRUE(std::isfinite(m.simulation->particles().velocity[0].x));

  // A single-law config's resolved form has no per-pair keys (its identity is unchanged).
  auto doc = config::Document::from_string("[mill]\nkind = \"drum\"\n", "test.toml");
  read_mill_config(doc.root());
  doc.finish();
  EXPECT_EQ(doc.resolved_toml().find("law_ball"), std::string::npos);

  const std::string unknown =
      config_message("[mill]\nkind = \"drum\"\n[contact]\nlaw_ball_ball = \"hooke\"\n");
  EXPECT_NE(unknown.find("test.toml:4: contact.law_ball_ball = \"hooke\": not a contact law; "
                         "choices: \"linear\", \"hertz\""),
            std::string::npos)
      << unknown;
  const std::string engine_only =
      config_message("[mill]\nkind = \"drum\"\n[contact]\nlaw = \"lammps_hertz_history\"\n");
  EXPECT_NE(engine_only.find("contact.law = \"lammps_hertz_history\": a law of the DEM engine "
                             "that the mill's contact keys do not parameterise"),
            std::string::npos)
      << engine_only;
  // An elastic key of a law that no pair uses.
  const std::string unused = config_message(
      "[mill]\nkind = \"drum\"\n[contact]\nlaw = \"hertz\"\nlaw_ball_ball = \"hertz\"\n"
      "clinker_stiffness = \"1e5 N/m\"\n");
  EXPECT_NE(unused.find("contact.clinker_stiffness = \"1e5 N/m\": is a key of law = "
                        "\"linear\"; no pair of this contact has it"),
            std::string::npos)
      << unused;
  // The mesh liner has the linear law only; ball-liner contacts take the ball-ball law.
  EXPECT_THROW(build_mill(config_of("[mill]\nkind = \"drum\"\nliner = \"stl\"\n"
                                    "liner_file = \"x.stl\"\n[contact]\n"
                                    "law_ball_ball = \"hertz\"\n")),
               ConfigError);
}

TEST(MillSnapshots, FramesHoldEveryParticleWithItsSpeedAndTheSeriesIndexesThem) {
  const auto dir = std::filesystem::temp_directory_path() / "clinker_snapshot_test";
  std::filesystem::remove_all(dir);
  MillConfig c = config_of("[mill]\nkind = \"planetary\"\n");
  MillModel m = build_mill(c);
  SnapshotWriter w(dir);
  w.write(*m.simulation);
  m.simulation->run(10);
  w.write(*m.simulation);
  w.finish();
  ASSERT_EQ(w.frames(), 2u);
  std::ifstream in(dir / "charge_00001.vtk");
  std::string line, text;
  std::size_t points = 0;
  double first_speed = -1;
  while (std::getline(in, line)) {
    if (line.rfind("POINTS ", 0) == 0) points = std::stoul(line.substr(7));
    if (line.rfind("SCALARS speed", 0) == 0) {
      std::getline(in, line);  // lookup table
      in >> first_speed;
    }
  }
  EXPECT_EQ(points, m.simulation->particles().size());
  const auto& v = m.simulation->particles().velocity[0];
  EXPECT_NEAR(first_speed, std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z), 1e-5 * first_speed);
  std::ifstream series(dir / "charge.vtk.series");
  std::stringstream ss;
  ss << series.rdbuf();
  EXPECT_NE(ss.str().find("\"charge_00001.vtk\""), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "charge_00001.vtk.tmp"));
  std::filesystem::remove_all(dir);
}

// With clinker in the frame, particles_of_group keeps the balls (what Morrell's shape is
// measured on) in their order; a frame without groups is kept whole.
TEST(MillSnapshots, TheBallsOfAFrameWithClinker) {
  const auto dir = std::filesystem::temp_directory_path() / "clinker_snapshot_group_test";
  std::filesystem::remove_all(dir);
  MillModel m = build_mill(
      config_of("[mill]\nkind = \"planetary\"\n[clinker]\nenabled = true\nmass = \"5 g\"\n"));
  SnapshotWriter w(dir);
  w.write(*m.simulation);
  w.finish();
  const ChargeFrame all = read_snapshot_frame(dir / "charge_00000.vtk", 7850);
  const ChargeFrame balls = particles_of_group(all, kBallGroup);
  const auto& p = m.simulation->particles();
  std::vector<double> ball_radii;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.group[i] == kBallGroup) ball_radii.push_back(p.radius[i]);
  }
  ASSERT_EQ(ball_radii.size(), 25u);
  ASSERT_GT(all.position.size(), balls.position.size());
  ASSERT_EQ(balls.position.size(), ball_radii.size());
  for (std::size_t i = 0; i < ball_radii.size(); ++i) {
    EXPECT_NEAR(balls.radius[i], ball_radii[i], 1e-6 * ball_radii[i]);
  }
  ChargeFrame ungrouped = all;
  ungrouped.group.clear();
  EXPECT_EQ(particles_of_group(ungrouped, kBallGroup).position.size(), all.position.size());
  std::filesystem::remove_all(dir);
}

TEST(MillSnapshots, AFrameReadsBackWithItsPositionsVelocitiesAndRadii) {
  const auto dir = std::filesystem::temp_directory_path() / "clinker_snapshot_read_test";
  std::filesystem::remove_all(dir);
  MillModel m = build_mill(config_of("[mill]\nkind = \"planetary\"\n"));
  m.simulation->run(10);
  SnapshotWriter w(dir);
  w.write(*m.simulation);
  w.finish();
  const ChargeFrame f = read_snapshot_frame(dir / "charge_00000.vtk", 7850);
  const auto& p = m.simulation->particles();
  ASSERT_EQ(f.position.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_NEAR(f.position[i].x, p.position[i].x, 1e-8);  // 9 significant digits
    EXPECT_NEAR(f.velocity[i].y, p.velocity[i].y, 1e-5 * (std::abs(p.velocity[i].y) + 1e-3));
    EXPECT_NEAR(f.radius[i], p.radius[i], 1e-6 * p.radius[i]);
    EXPECT_NEAR(f.mass[i], p.mass[i], 1e-5 * p.mass[i]);  // the balls are steel, 7850 kg/m³
  }
  ASSERT_EQ(f.group.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(f.group[i], p.group[i]);
  // A frame without velocities (as written before they were) is refused by name.
  std::ofstream old_frame(dir / "old.vtk");
  old_frame << "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\nPOINTS 1 double\n0 0 0\n"
               "POINT_DATA 1\nSCALARS radius_m double 1\nLOOKUP_TABLE default\n0.01\n";
  old_frame.close();
  try {
    read_snapshot_frame(dir / "old.vtk", 7850);
    FAIL() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("velocity_m_per_s"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// The closed form against its limits: no damping rebounds fully, critical damping at e^-2, and
// the inverse recovers ζ.
TEST(MillContacts, NoTensionRestitutionHasItsLimitsAndInverts) {
  EXPECT_DOUBLE_EQ(dem::restitution_without_tension(0.0), 1.0);
  EXPECT_NEAR(dem::restitution_without_tension(1.0 - 1e-9), std::exp(-2.0), 1e-6);
  for (double z : {0.01, 0.2, 0.5, 0.9}) {
    EXPECT_NEAR(
        dem::damping_ratio_for_restitution_without_tension(dem::restitution_without_tension(z)), z,
        1e-10);
  }
}

// run.skin: optional (a config without it resolves, and so hashes, as before, with a tenth of
// the smallest ball), taken when given, and refused with a message naming it when the periodic
// slice is too short for the cell list it needs.
TEST(MillRun, SkinIsOptionalAndMustFitTheSlice) {
  const std::string drum = kSmallDrum + "liner = \"smooth\"\n" + kSmallDrumBalls;
  {
    const Resolved r = resolve(drum);
    EXPECT_EQ(r.toml.find("skin"), std::string::npos);
    EXPECT_DOUBLE_EQ(build_mill(r.config).simulation->options().skin, 0.1 * 0.018);
  }
  EXPECT_DOUBLE_EQ(
      build_mill(config_of(drum + "[run]\nskin = \"4 mm\"\n")).simulation->options().skin, 0.004);
  // Two cells of (22 mm + skin) must fit the 100 mm slice (three until the twelfth session,
  // when 15 mm was refused): 2 × (22 + 15) = 74 mm fits, 2 × (22 + 30) = 104 mm does not.
  EXPECT_DOUBLE_EQ(
      build_mill(config_of(drum + "[run]\nskin = \"15 mm\"\n")).simulation->options().skin, 0.015);
  try {
    build_mill(config_of(drum + "[run]\nskin = \"30 mm\"\n"));
    ADD_FAILURE() << "a skin too large for the slice was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("run.skin"), std::string::npos) << e.what();
  }
}

// A sphere sliding on a fixed plane of material `wall` (no gravity): it arrives at normal speed
// v_n and tangential speed v_t; returns the tangential speed it loses.
double sliding_loss(const dem::ContactModel& model, int wall, double v_n, double v_t) {
  dem::Domain domain;
  domain.lo = {-10, -10, -1};
  domain.hi = {10, 10, 1};
  const double d = 0.06, m = 7850 * M_PI * d * d * d / 6.0;
  const auto& p = std::get<dem::LawTable<dem::LinearSpringDashpot>>(model).at(0, wall);
  const double duration = M_PI / (std::sqrt(p.kn / m) * std::sqrt(1 - p.zeta_n * p.zeta_n));
  dem::SimulationOptions o;
  o.gravity = {0, 0, 0};
  o.dt = 0.02 * duration;
  o.skin = 0.05 * d;
  dem::Simulation sim(domain, model, o);
  dem::Wall floor;
  floor.name = "floor";
  floor.geometry = dem::PlaneWall{{0, 0, 0}, {0, 0, 1}, 0};
  floor.material = wall;
  sim.add_wall(floor);
  dem::ParticleInit b;
  b.position = {0, 0, 0.5 * d + 1e-6};
  b.velocity = {v_t, 0, -v_n};
  b.radius = 0.5 * d;
  b.density = 7850;
  b.material = 0;
  sim.add_particle(b);
  sim.run(static_cast<int64_t>(std::ceil(3 * duration / o.dt)));
  return v_t - sim.particles().velocity[0].x;
}

// contact.friction_wall: the liner becomes a third material, steel but for its friction, which
// every contact with a wall takes; without the key the table keeps two materials, the walls are
// steel and the resolved config does not name it. A ball sliding through an impact (v_t well
// above 3.5 μ (1 + e) v_n, so it never sticks) loses μ (1 + e) v_n of tangential speed: with the
// wall's μ on a wall of material 2, the ball-ball μ on a steel one (within 2 %: the tangential
// spring builds up over the first steps).
// mill.lifter_face_angle: absent, the resolved config does not name it and the bars are
// rectangular; given, the lifter wall has it; refused with another liner, above 60°, and where
// the widened feet would overlap, each naming the key; rectangular bars that overlap are refused
// by lifter_width, and so are bars closer than the largest ball (lifter_gap).
TEST(MillGeometry, LifterFaceAngleIsReadCheckedAndBuilt) {
  const std::string drum =
      kSmallDrum + "lifters = 6\nlifter_height = \"10 mm\"\nlifter_width = \"10 mm\"\n";
  auto lifter_angle = [](const MillConfig& c) {
    const MillModel m = build_mill(c);
    for (const auto& w : m.simulation->walls()) {
      if (const auto* b = std::get_if<dem::LifterBarsWall>(&w.geometry)) return b->face_angle;
    }
    return -1.0;
  };
  const Resolved plain = resolve(drum + kSmallDrumBalls);
  EXPECT_EQ(plain.toml.find("lifter_face_angle"), std::string::npos);
  EXPECT_EQ(lifter_angle(plain.config), 0.0);
  const Resolved angled = resolve(drum + "lifter_face_angle = \"20 deg\"\n" + kSmallDrumBalls);
  EXPECT_NE(angled.toml.find("lifter_face_angle"), std::string::npos);
  EXPECT_NEAR(lifter_angle(angled.config), 20.0 * std::numbers::pi / 180.0, 1e-15);
  // 30 bars of 30 mm on the 0.4 m drum: 0.030 m wide, 0.042 m apart; at 40° their feet are
  // 0.080 m wide.
  const std::string crowded =
      kSmallDrum + "lifters = 30\nlifter_height = \"30 mm\"\nlifter_width = \"30 mm\"\n";
  for (const std::string& bad :
       {kSmallDrum + "liner = \"smooth\"\nlifter_face_angle = \"20 deg\"\n",
        drum + "lifter_face_angle = \"70 deg\"\n", crowded + "lifter_face_angle = \"40 deg\"\n"}) {
    const std::string message = config_message(bad + kSmallDrumBalls);
    EXPECT_NE(message.find("lifter_face_angle"), std::string::npos) << message;
  }
  const std::string grit = "[balls]\ndiameter_min = \"4 mm\"\ndiameter_max = \"5 mm\"\n";
  EXPECT_EQ(config_message(crowded + grit), "accepted");
  EXPECT_NE(config_message(crowded + "lifter_face_angle = \"40 deg\"\n" + kSmallDrumBalls)
                .find("overlap at the shell"),
            std::string::npos);
  // Their top corners are 5.70 mm apart (lifter_gap): 5 mm balls pass, 22 mm balls would rest on
  // two bars at once and are refused by what narrowed the gap, with both sizes in the message.
  // At 10° the faces close in towards the shell, and the feet are 1.6 mm apart.
  const std::string narrow = config_message(crowded + kSmallDrumBalls);
  EXPECT_NE(narrow.find("lifter_width"), std::string::npos) << narrow;
  EXPECT_NE(narrow.find("5.704 mm between neighbouring bars"), std::string::npos) << narrow;
  EXPECT_NE(narrow.find("(22 mm)"), std::string::npos) << narrow;
  EXPECT_NE(
      config_message(crowded + "lifter_face_angle = \"10 deg\"\n" + grit).find("lifter_face_angle"),
      std::string::npos);
  // Rectangular bars too wide for their number are refused by their width.
  const std::string wide = config_message(
      kSmallDrum + "lifters = 30\nlifter_height = \"30 mm\"\nlifter_width = \"50 mm\"\n" +
      kSmallDrumBalls);
  EXPECT_NE(wide.find("lifter_width"), std::string::npos) << wide;
  EXPECT_NE(wide.find("overlap at the shell"), std::string::npos) << wide;
}

TEST(MillContacts, WallFrictionIsTheLinersOwnWhenGiven) {
  const std::string drum = kSmallDrum +
                           "lifters = 6\nlifter_height = \"10 mm\"\nlifter_width = \"10 mm\"\n" +
                           kSmallDrumBalls;
  {
    const Resolved r = resolve(drum);
    EXPECT_EQ(r.toml.find("friction_wall"), std::string::npos);
    EXPECT_FALSE(r.config.contact.friction_wall);
    EXPECT_EQ(dem::n_materials(contact_table(r.config.contact)), 2);
    // The model must outlive the loop: a range over a temporary's member dangles.
    const MillModel plain = build_mill(r.config);
    for (const auto& w : plain.simulation->walls()) {
      EXPECT_EQ(w.material, 0) << w.name;
    }
  }
  const Resolved r = resolve(drum + "[contact]\nfriction_wall = 0.6\n");
  const MillConfig& c = r.config;
  EXPECT_NE(r.toml.find("friction_wall"), std::string::npos);
  const dem::ContactModel model = contact_table(c.contact);
  ASSERT_EQ(dem::n_materials(model), 3);
  const auto& t = std::get<dem::LawTable<dem::LinearSpringDashpot>>(model);
  EXPECT_DOUBLE_EQ(t.at(0, 0).friction, 0.3);
  EXPECT_DOUBLE_EQ(t.at(0, 2).friction, 0.6);
  EXPECT_DOUBLE_EQ(t.at(1, 2).friction, 0.6);
  EXPECT_DOUBLE_EQ(t.at(0, 2).kn, t.at(0, 0).kn);
  EXPECT_DOUBLE_EQ(t.at(0, 2).zeta_n, t.at(0, 0).zeta_n);
  const MillModel m = build_mill(c);
  ASSERT_EQ(m.simulation->walls().size(), 2u);  // shell and lifters
  for (const auto& w : m.simulation->walls()) EXPECT_EQ(w.material, 2) << w.name;
  const double e = c.contact.restitution_ball, v_n = 1.0, v_t = 12.0;
  EXPECT_NEAR(sliding_loss(model, 2, v_n, v_t), 0.6 * (1 + e) * v_n, 0.02 * 0.6 * (1 + e) * v_n);
  EXPECT_NEAR(sliding_loss(model, 0, v_n, v_t), 0.3 * (1 + e) * v_n, 0.02 * 0.3 * (1 + e) * v_n);
  EXPECT_THROW(config_of(drum + "[contact]\nfriction_wall = -0.1\n"), ConfigError);
}

// contact.rolling_friction_clinker and contact.work_of_adhesion_clinker: every pair with clinker
// (ball-clinker, clinker-clinker and clinker-wall, the walls being steel) has that μ_r or W, in
// either law, steel pairs none; without the key no pair has it and the resolved config does not
// name it. (The rolling torque and the adhesion are the engine's, tested against -(5/7) μ_r g,
// Friction.RollingResistance..., and DMT's pull-off, Adhesion.*, in lib/dem.)
TEST(MillContacts, RollingFrictionAndAdhesionAreClinkersWhenGiven) {
  using Linear = dem::LinearSpringDashpot::Params;
  using Hertz = dem::HertzMindlin::Params;
  struct Key {
    std::string name, value;
    double si;
    double (*linear)(const Linear&);
    double (*hertz)(const Hertz&);
  };
  const Key keys[] = {
      {"rolling_friction_clinker", "0.2", 0.2, [](const Linear& p) { return p.rolling_friction; },
       [](const Hertz& p) { return p.rolling_friction; }},
      {"work_of_adhesion_clinker", "\"240 mJ/m^2\"", 0.24,
       [](const Linear& p) { return p.work_of_adhesion; },
       [](const Hertz& p) { return p.work_of_adhesion; }},
  };
  const std::string p6 = "[mill]\nkind = \"planetary\"\n[clinker]\nenabled = true\n";
  for (const Key& k : keys) {
    SCOPED_TRACE(k.name);
    {
      const Resolved r = resolve(p6);
      EXPECT_EQ(r.toml.find(k.name), std::string::npos);
      const auto t = linear_table(r.config.contact);
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) EXPECT_EQ(k.linear(t.at(a, b)), 0.0) << a << b;
      }
    }
    const std::string given = p6 + "[contact]\n" + k.name + " = " + k.value + "\n";
    const Resolved r = resolve(given);
    EXPECT_NE(r.toml.find(k.name), std::string::npos);
    const auto linear = linear_table(r.config.contact);
    const auto hertz = std::get<dem::LawTable<dem::HertzMindlin>>(hertz_table(r.config.contact));
    EXPECT_EQ(k.linear(linear.at(0, 0)), 0.0);
    EXPECT_EQ(k.hertz(hertz.at(0, 0)), 0.0);
    for (const auto& [a, b] : {std::pair{0, 1}, {1, 0}, {1, 1}}) {
      EXPECT_DOUBLE_EQ(k.linear(linear.at(a, b)), k.si) << a << b;
      EXPECT_DOUBLE_EQ(k.hertz(hertz.at(a, b)), k.si) << a << b;
    }
    // The liner as a third material (friction_wall): clinker-wall keeps it, ball-wall has none.
    const auto walled = linear_table(config_of(given + "friction_wall = 0.4\n").contact);
    EXPECT_DOUBLE_EQ(k.linear(walled.at(1, 2)), k.si);
    EXPECT_EQ(k.linear(walled.at(0, 2)), 0.0);
    try {
      config_of(p6 + "[contact]\n" + k.name + " = -0.1\n");
      ADD_FAILURE() << "a negative value was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(k.name), std::string::npos) << e.what();
    }
  }
}

// The shipped single-wave chamber-1 liner (data/mills/cement_chamber1_wave.toml, made by
// scripts/wave-liner-stl.py): it reads, passes the drum's mesh checks, and its free radius is the
// crest circle R - 67.5 mm (float32 vertices: within 1e-3 mm).
TEST(MillContacts, ShippedWaveLinerBuildsWithItsCrestCircle) {
  const auto path = std::filesystem::path(MILL_DATA_DIR) / "cement_chamber1_wave.toml";
  auto doc = config::Document::from_file(path);
  const MillConfig c = read_mill_config(doc.root(), path.parent_path());
  doc.finish();
  const TriangleMesh mesh = read_stl(c.drum.liner_file, c.drum.liner_scale);
  EXPECT_EQ(mesh.triangles.size(), 29u * 24u * 2u);
  EXPECT_NEAR(check_drum_liner_mesh(mesh, c.drum, 0.05), 2.2 - 0.0675, 1e-6);
  const MillModel m = build_mill(c);
  EXPECT_TRUE(m.mesh_liner != nullptr);
  EXPECT_GT(m.balls, 3000);
}

// liner = "classifying": its keys, defaults and errors (file, key, value, rule), and the model
// it builds: the stepped profile as a mesh liner whose free cylinder is the step tops' circle.
TEST(MillContacts, ClassifyingLinerKeysDefaultsAndErrors) {
  const std::string drum = kSmallDrum + "liner = \"classifying\"\n";
  {
    const Resolved r = resolve(drum + kSmallDrumBalls);
    EXPECT_EQ(r.config.drum.plates, 5);  // 13.1 × 0.4 m = 5.24
    EXPECT_DOUBLE_EQ(r.config.drum.plate_step, 0.0225);
    EXPECT_NE(r.toml.find("plates = 5"), std::string::npos);
    EXPECT_NE(r.toml.find("plate_step"), std::string::npos);
  }
  {
    // Other liners do not gain the keys (their resolved configs, hence checkpoint identities,
    // are unchanged).
    const Resolved r = resolve(kSmallDrum + "liner = \"smooth\"\n" + kSmallDrumBalls);
    EXPECT_EQ(r.toml.find("plate"), std::string::npos);
  }
  const std::string keys = "plates = 12\nplate_step = \"10 mm\"\n";
  const MillConfig c = config_of(drum + keys + kSmallDrumBalls);
  EXPECT_EQ(c.drum.plates, 12);
  EXPECT_DOUBLE_EQ(c.drum.plate_step, 0.010);
  const MillModel m = build_mill(c);
  ASSERT_TRUE(m.mesh_liner != nullptr);
  EXPECT_TRUE(m.simulation->walls().empty());
  EXPECT_EQ(m.mesh_liner->mesh().triangles.size(), 2u * 12 * 9);
  EXPECT_NEAR(m.mesh_liner->options().free_radius, 0.2 - 0.010, 1e-9);
  EXPECT_GT(m.balls, 20);

  auto expect_error = [&](const std::string& toml, const std::string& what) {
    const std::string message = config_message(toml);
    EXPECT_NE(message.find("test.toml"), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  };
  expect_error(kSmallDrum + "liner = \"smooth\"\nplates = 12\n" + kSmallDrumBalls,
               "only with liner = \"classifying\"");
  expect_error(kSmallDrum + "liner = \"lifting\"\nplate_step = \"10 mm\"\n" + kSmallDrumBalls,
               "only with liner = \"classifying\"");
  expect_error(drum + "plates = 2\n" + kSmallDrumBalls, "plates");
  expect_error(drum + "plate_step = \"0 mm\"\n" + kSmallDrumBalls, "plate_step");
  expect_error(drum + "plate_step = \"60 mm\"\n" + kSmallDrumBalls,
               "below a quarter of the drum radius");
  expect_error(drum + "lifters = 6\n" + kSmallDrumBalls, "only with liner = \"lifting\"");
  // The mesh liner has the linear law only.
  try {
    build_mill(config_of(drum + kSmallDrumBalls + "[contact]\nlaw = \"hertz\"\n"));
    ADD_FAILURE() << "hertz with the classifying liner was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mill.liner = \"classifying\""), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace clinker::mill
