// `clinker mill run config.toml -o spectrum.h5` and `clinker mill show a.h5 b.h5 ...`.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>

#include "cli/command.h"
#include "core/error.h"
#include "core/gnuplot.h"
#include "core/h5.h"
#include "core/mpi_session.h"
#include "core/output_path.h"
#include "core/sha256.h"
#include "core/units.h"
#include "dem/checkpoint.h"
#include "mill/charge_shape_series.h"
#include "mill/liner_mesh.h"
#include "mill/mill_config.h"
#include "mill/mill_model.h"
#include "mill/mill_run.h"
#include "mill/power_check.h"
#include "mill/power_correlation.h"
#include "mill/snapshots.h"
#include "mill/spectrum.h"
#include "mill/spectrum_peaks.h"

namespace clinker::cli {
namespace {

constexpr double kRpm = 2.0 * std::numbers::pi / 60.0;
constexpr mill::PairKind kAllKinds[] = {
    mill::PairKind::kBallBall, mill::PairKind::kBallWall, mill::PairKind::kBallClinker,
    mill::PairKind::kClinkerClinker, mill::PairKind::kClinkerWall};

struct RunOptions {
  ConfigOptions config;
  std::string input, output;
  mill::SnapshotOptions snapshots;
  std::string checkpoint_every, checkpoint_file, restart;
};

void write_scalar(h5::Writer& w, std::string_view name, double value, std::string_view units) {
  std::vector<double> v = {value};
  w.write(name, v, units);
}

// The mean charge shape of a drum's run (docs/mill.md, "Empirical checks"): none for the
// planetary mill, or when no frame had a shape Morrell's model describes (a centrifuging drum;
// run_mill has warned, the run's results stand).
std::optional<mill::ChargeShape> run_charge_shape(const mill::MillRunResult& r) {
  if (r.charge_shape.frames() == 0) return std::nullopt;
  return r.charge_shape.mean();
}

// A drum's interstitial filling U: the clinker's bed (at the ball bed's porosity φ) over the
// ball bed's voids, V_clinker / (φ V_balls) in solid volumes (Austin, Klimpel & Luckie, Process
// Engineering of Size Reduction, 1984: about 0.6-1.1 in ball mills).
double void_filling(const mill::MillModel& m, const mill::MillConfig& c) {
  return (m.clinker_mass / c.clinker.density) /
         (c.drum.bed_porosity * m.ball_mass / c.balls.density);
}

// The scalars of a charge shape as the spectrum file holds them, each under /charge_shape/ for
// the mean and under /charge_shape/per_frame/ for the frames (docs/file-formats.md).
struct ShapeField {
  const char* name;
  const char* units;
  double& (*of)(mill::ChargeShape&);
};
constexpr ShapeField kShapeFields[] = {
    {"toe_angle", "rad", [](mill::ChargeShape& s) -> double& { return s.morrell.toe_angle; }},
    {"shoulder_angle", "rad",
     [](mill::ChargeShape& s) -> double& { return s.morrell.shoulder_angle; }},
    {"angle_resolution", "rad", [](mill::ChargeShape& s) -> double& { return s.angle_resolution; }},
    {"inner_radius", "m", [](mill::ChargeShape& s) -> double& { return s.morrell.inner_radius; }},
    {"zero_speed_factor", "1",
     [](mill::ChargeShape& s) -> double& { return s.morrell.zero_speed_factor; }},
    {"shell_slip", "1", [](mill::ChargeShape& s) -> double& { return s.shell_slip; }},
    {"charge_fraction", "1", [](mill::ChargeShape& s) -> double& { return s.charge_fraction; }},
    {"bed_density", "kg/m^3", [](mill::ChargeShape& s) -> double& { return s.bed_density; }},
    {"speed_profile_r2", "1", [](mill::ChargeShape& s) -> double& { return s.speed_profile_r2; }},
    {"centre_of_mass_offset", "m",
     [](mill::ChargeShape& s) -> double& { return s.centre_of_mass_offset; }},
};

void write_charge_shape(h5::Writer& w, const mill::ChargeShapeSeries& series) {
  mill::ChargeShape mean = series.mean();
  write_scalar(w, "/charge_shape/frames", series.frames(), "1");
  for (const ShapeField& f : kShapeFields) {
    write_scalar(w, fmt::format("/charge_shape/{}", f.name), f.of(mean), f.units);
    std::vector<double> per_frame;
    for (int k = 0; k < series.frames(); ++k) {
      mill::ChargeShape frame = series.frame(k);
      per_frame.push_back(f.of(frame));
    }
    w.write(fmt::format("/charge_shape/per_frame/{}", f.name), per_frame, f.units);
  }
  std::vector<double> radius, speed, mass;
  for (const mill::RadialSpeed& b : mean.speed_profile) {
    radius.push_back(b.radius);
    speed.push_back(b.speed);
    mass.push_back(b.mass);
  }
  w.write("/charge_shape/speed_profile/radius", radius, "m");
  w.write("/charge_shape/speed_profile/speed", speed, "m/s");
  w.write("/charge_shape/speed_profile/mass", mass, "kg");
}

// The mean shape of a file (none before the tenth session; files before the twentieth lack the
// R² and x_c, which stay 0) and, when the file has them (since the twenty-first), its frames.
struct FileChargeShape {
  std::optional<mill::ChargeShape> mean;
  std::vector<mill::ChargeShape> frames;
};
FileChargeShape read_charge_shape(const h5::Reader& r, const std::string& file) {
  FileChargeShape out;
  if (!r.contains("/charge_shape/toe_angle")) return out;
  out.mean.emplace();
  const std::size_t frames = r.contains("/charge_shape/per_frame/toe_angle")
                                 ? r.read("/charge_shape/per_frame/toe_angle", "rad").size()
                                 : 0;
  out.frames.resize(frames);
  for (const ShapeField& f : kShapeFields) {
    const std::string name = fmt::format("/charge_shape/{}", f.name);
    if (r.contains(name)) f.of(*out.mean) = r.read(name, f.units).at(0);
    if (frames == 0) continue;
    const auto v = r.read(fmt::format("/charge_shape/per_frame/{}", f.name), f.units);
    if (v.size() != frames) {
      throw FileError(fmt::format("{}: /charge_shape/per_frame/{} has {} values, toe_angle {}",
                                  file, f.name, v.size(), frames));
    }
    for (std::size_t k = 0; k < frames; ++k) f.of(out.frames[k]) = v[k];
  }
  return out;
}

void write_mill_file(const std::string& path, const std::string& resolved,
                     const mill::MillConfig& c, const mill::MillModel& m,
                     const mill::MillRunResult& r) {
  h5::Meta meta;
  meta.format = "clinker.spectrum";
  meta.config = resolved;
  meta.seed = c.run.seed;
  meta.citations = {
      "linear spring-dashpot contacts: P. A. Cundall, O. D. L. Strack, Geotechnique 29 (1979) 47",
      "energy spectra in log bins, 20 per decade: R. K. Mishra et al., En route to a multi-model "
      "scheme for clinker comminution with chemical grinding aids (Fig. 5b)"};
  if (m.kind == "drum") {
    meta.citations.push_back(
        "ball-mill power: C. A. Rowland, in Mular & Jergensen (eds.), Design and Installation of "
        "Comminution Circuits, SME, 1982 (as in Wills & Napier-Munn, Mineral Processing "
        "Technology, 7th ed., 2006, ch. 7)");
    meta.citations.push_back(
        "net charge power: S. Morrell, Trans. Instn Min. Metall. C 105 (1996) 43-53 (continuum "
        "model, with the charge shape measured from the DEM)");
  }
  h5::Writer w(path, meta);
  std::vector<std::string> kind = {m.kind};
  w.write_strings("/mill/kind", kind);
  write_scalar(w, "/mill/diameter", m.diameter, "m");
  write_scalar(w, "/mill/length", m.length, "m");
  write_scalar(w, "/mill/speed", m.speed, "rad/s");
  if (m.kind == "drum") write_scalar(w, "/mill/critical_speed_fraction", m.critical_fraction, "1");
  if (m.kind == "planetary") write_scalar(w, "/mill/bowl_speed", c.planetary.bowl_speed, "rad/s");
  write_scalar(w, "/mill/filling_fraction", m.filling_fraction, "1");
  write_scalar(w, "/mill/ball_mass", m.ball_mass, "kg");
  write_scalar(w, "/mill/ball_diameter_min", c.balls.diameter_min, "m");
  write_scalar(w, "/mill/ball_diameter_max", c.balls.diameter_max, "m");
  if (c.clinker.enabled) {
    // What the breakage model needs to turn collisions on clinker into rates per particle.
    write_scalar(w, "/mill/clinker_mass", m.clinker_mass, "kg");
    write_scalar(w, "/mill/clinker_diameter_min", c.clinker.diameter_min, "m");
    write_scalar(w, "/mill/clinker_diameter_max", c.clinker.diameter_max, "m");
    if (m.kind == "drum") write_scalar(w, "/mill/interstitial_filling", void_filling(m, c), "1");
  }
  std::vector<int64_t> counts = {m.balls, m.clinker_particles};
  w.write("/mill/particle_counts", counts, "1");
  w.attribute("/mill/particle_counts", "columns", "balls, clinker");
  write_scalar(w, "/power/mean", r.power_mean, "W");
  write_scalar(w, "/power/dissipation_mean", r.dissipation_mean, "W");
  w.write("/power/per_revolution", r.revolution_power, "W");
  write_scalar(w, "/run/time_step", r.dt, "s");
  write_scalar(w, "/run/warmup_time", r.warmup_time, "s");
  write_scalar(w, "/run/max_overlap_ratio", r.max_overlap_ratio, "1");
  std::vector<double> by_kind(r.max_overlap_ratio_by_kind.begin(),
                              r.max_overlap_ratio_by_kind.end());
  w.write("/run/max_overlap_ratio_by_kind", by_kind, "1");
  std::string columns;
  for (auto k : kAllKinds)
    columns += fmt::format("{}{}", columns.empty() ? "" : ", ", mill::name(k));
  w.attribute("/run/max_overlap_ratio_by_kind", "columns", columns);
  write_scalar(w, "/run/steady", r.steady ? 1.0 : 0.0, "1");
  write_scalar(w, "/run/particle_steps_per_second", r.particle_steps_per_second, "1/s");
  w.attribute("/run/particle_steps_per_second", "volatile", "true");  // a timing, not a result
  if (r.charge_shape.frames() > 0) write_charge_shape(w, r.charge_shape);
  mill::write_spectrum(w, r.spectrum);
  w.commit();
}

void print_summary(const mill::MillModel& m, const mill::MillConfig& c,
                   const mill::MillRunResult& r) {
  const auto& s = r.spectrum;
  std::cout << fmt::format(
      "{} mill: {} balls ({:.3g} kg), {} clinker particles; dt {:.3g} s; {} steps in {:.1f} s "
      "({:.3g} particle-steps/s)\n",
      m.kind, m.balls, m.ball_mass, m.clinker_particles, r.dt, r.steps, r.wall_seconds,
      r.particle_steps_per_second);
  if (m.kind == "drum" && m.clinker_particles > 0) {
    std::cout << fmt::format(
        "clinker {:.4g} kg: fills {:.3g} of the ball bed's voids (interstitial filling U)\n",
        m.clinker_mass, void_filling(m, c));
  }
  std::cout << fmt::format(
      "warm-up {:.3g} s ({}), sampled {:.3g} s; largest overlap {:.2f} % of a radius\n",
      r.warmup_time, r.steady ? "steady" : "NOT steady", r.sample_time, 100 * r.max_overlap_ratio);
  std::string by_kind;
  for (auto k : kAllKinds) {
    const double ratio = r.max_overlap_ratio_by_kind[static_cast<int>(k)];
    if (ratio > 0) by_kind += fmt::format(" {} {:.2f} %,", mill::name(k), 100 * ratio);
  }
  if (!by_kind.empty()) by_kind.pop_back();
  std::cout << fmt::format("largest overlap per pair kind (of the smaller radius):{}\n", by_kind);
  // (A sample too short for any wall work, a probe of the setup, has no ratio to give.)
  const std::string apart =
      r.power_mean != 0.0
          ? fmt::format("{:+.2f} %", 100 * (r.dissipation_mean - r.power_mean) / r.power_mean)
          : std::string("no wall work yet");
  std::cout << fmt::format(
      "power: walls {:.4g} W, contact dissipation {:.4g} W ({}); {:.4g} W per kg of balls\n",
      r.power_mean, r.dissipation_mean, apart, r.power_mean / m.ball_mass);
  if (m.kind == "drum") {
    const std::optional<mill::ChargeShape> shape = run_charge_shape(r);
    if (shape) {
      std::cout << mill::charge_shape_line(
          fmt::format("mean of {} frames: ", r.charge_shape.frames()), *shape, m.speed);
    }
    const mill::DrumPowerCheck check = mill::drum_power_check(
        m.diameter, m.length, m.speed, m.filling_fraction, m.critical_fraction,
        c.balls.diameter_max, r.power_mean, m.ball_mass, shape);
    std::cout << mill::power_check_line("", check);
    std::vector<mill::ChargeShape> frames;
    for (int k = 0; k < r.charge_shape.frames(); ++k) frames.push_back(r.charge_shape.frame(k));
    std::cout << mill::morrell_spread_line("  ", check, mill::morrell_frame_spread(check, frames));
  }
  if (r.snapshot_frames > 0) std::cout << fmt::format("{} snapshots\n", r.snapshot_frames);
  if (r.restarted_from_step >= 0) {
    std::cout << fmt::format("continued from the checkpoint at step {} of {}\n",
                             r.restarted_from_step, r.steps);
  }
  std::cout << fmt::format("  {:<16}{:>12}{:>14}{:>14}{:>12}\n", "pair kind", "collisions/s",
                           "peak E [J]", "mean E [J]", "power [W]");
  for (auto k : kAllKinds) {
    std::array<mill::PairKind, 1> one = {k};
    auto f = s.frequency(mill::Mode::kTotal, one);
    double freq = 0;
    for (double v : f) freq += v;
    if (freq == 0) continue;
    auto p = s.power(mill::Mode::kTotal, one);
    double power = 0;
    for (double v : p) power += v;
    std::cout << fmt::format("  {:<16}{:>12.4g}{:>14.3g}{:>14.3g}{:>12.4g}\n", mill::name(k), freq,
                             s.peak_energy(mill::Mode::kTotal, one),
                             s.energy_weighted_mean(mill::Mode::kTotal, one), power);
  }
}

// The checkpoint identity: the resolved config without [run] threads, which does not change a
// result (the engine is bitwise the same for any thread count), so a restart may use others.
std::string config_identity(const std::string& resolved) {
  std::string kept, section;
  std::size_t at = 0;
  while (at < resolved.size()) {
    std::size_t end = resolved.find('\n', at);
    if (end == std::string::npos) end = resolved.size();
    const std::string_view line(resolved.data() + at, end - at);
    if (line.starts_with("[")) section = std::string(line);
    if (!(section == "[run]" && line.starts_with("threads ="))) {
      kept.append(line);
      kept += '\n';
    }
    at = end + 1;
  }
  return sha256(kept);
}

dem::CheckpointSchedule checkpoint_schedule(const RunOptions& o, const std::string& resolved,
                                            double dt) {
  dem::CheckpointSchedule ck;
  ck.identity = config_identity(resolved);
  ck.restart = o.restart;
  if (!o.checkpoint_every.empty()) {
    ck.every_steps = dem::checkpoint_interval_steps(o.checkpoint_every, dt, "--checkpoint-every");
    ck.path = o.checkpoint_file.empty() ? o.output + ".checkpoint" : o.checkpoint_file;
  } else if (!o.checkpoint_file.empty()) {
    throw ConfigError("clinker mill run: --checkpoint needs --checkpoint-every");
  }
  return ck;
}

void run(const RunOptions& o) {
  auto doc = config::Document::from_file(o.input);
  for (const auto& s : o.config.overrides) doc.apply_override(s);
  mill::MillConfig c =
      mill::read_mill_config(doc.root(), std::filesystem::path(o.input).parent_path());
  doc.finish();
  if (o.config.print_config) {
    std::cout << doc.resolved_toml() << '\n';
    return;
  }
  if (o.output.empty()) throw ConfigError("clinker mill run: -o/--output is required");
  // Before the run, not after it: the spectrum, the checkpoint and the snapshots' directory.
  check_output_directory(o.output);
  if (!o.checkpoint_file.empty()) check_output_directory(o.checkpoint_file);
  if (!o.snapshots.directory.empty()) check_output_directory(o.snapshots.directory);
  mill::MillModel model = mill::build_mill(c);
  spdlog::info("mill: {} with {} particles, dt = {:.3g} s, {} thread(s)", model.kind,
               model.simulation->particles().size(), model.simulation->options().dt, c.run.threads);
  const dem::CheckpointSchedule checkpoint =
      checkpoint_schedule(o, doc.resolved_toml(), model.simulation->options().dt);
  mill::MillRunResult r = mill::run_mill(model, c.run, o.snapshots, checkpoint);
  write_mill_file(o.output, doc.resolved_toml(), c, model, r);
  if (checkpoint.writes()) std::filesystem::remove(checkpoint.path);
  print_summary(model, c, r);
  std::cout << "wrote " << o.output << '\n';
}

// `clinker mill sweep`: one config run at several values of one key (a speed sweep) and with
// replica seeds, as independent cases shared among MPI ranks (rank r takes cases r, r + N, ...;
// threads within each run). Each case writes DIR/<value>[_seed<k>].h5 atomically; a case whose
// file exists is kept unless --fresh, so an interrupted sweep continues where it stopped.
struct SweepOptions {
  ConfigOptions config;  // --set, applied to every case
  std::string input, output, key;
  std::vector<std::string> values;
  int replicas = 1;
  bool fresh = false;
};

struct SweepCase {
  std::vector<std::string> overrides;
  std::string label;
  std::filesystem::path file;
};

// A file name from a value: "220 rpm" -> "220rpm", "0.3 m" -> "0.3m".
std::string file_label(const std::string& value) {
  std::string out;
  for (char ch : value) {
    if (std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-' || ch == '_') {
      out += ch;
    }
  }
  return out.empty() ? "value" : out;
}

std::vector<SweepCase> sweep_cases(const SweepOptions& o) {
  if (o.values.empty()) throw ConfigError("clinker mill sweep: --values needs one value or more");
  std::vector<SweepCase> cases;
  for (const auto& value : o.values) {
    for (int k = 1; k <= o.replicas; ++k) {
      SweepCase c;
      c.overrides = o.config.overrides;
      c.overrides.push_back(o.key + "=" + value);
      c.label = fmt::format("{} = {}", o.key, value);
      std::string name = file_label(value);
      if (o.replicas > 1) {
        c.overrides.push_back(fmt::format("run.seed={}", k));
        c.label += fmt::format(", seed {}", k);
        name += fmt::format("_seed{}", k);
      }
      c.file = std::filesystem::path(o.output) / (name + ".h5");
      // Every case's config is checked before any runs, so a bad value costs no run time.
      auto doc = config::Document::from_file(o.input);
      for (const auto& s : c.overrides) doc.apply_override(s);
      mill::read_mill_config(doc.root(), std::filesystem::path(o.input).parent_path());
      doc.finish();
      cases.push_back(std::move(c));
    }
  }
  return cases;
}

struct LinerStlOptions {
  ConfigOptions config;
  std::string input, output;
  std::string units = "mm";
  std::string format = "ascii";
  int arc_facets = 16;
};

// Exports the drum's analytic liner (smooth or lifting) as an STL mesh, for liner = "stl".
void liner_stl(const LinerStlOptions& o) {
  auto doc = config::Document::from_file(o.input);
  for (const auto& s : o.config.overrides) doc.apply_override(s);
  mill::MillConfig c =
      mill::read_mill_config(doc.root(), std::filesystem::path(o.input).parent_path());
  doc.finish();
  if (c.kind != "drum") throw ConfigError("clinker mill liner-stl: mill.kind must be \"drum\"");
  if (o.output.empty()) throw ConfigError("clinker mill liner-stl: -o/--output is required");
  const double scale = units::to_si("1 " + o.units, "m");
  const mill::TriangleMesh mesh = mill::drum_liner_mesh(c.drum, o.arc_facets);
  if (o.format == "binary") {
    mill::write_stl_binary(o.output, mesh, scale);
  } else {
    mill::write_stl_ascii(o.output, mesh, scale, "clinker_drum_liner");
  }
  std::cout << fmt::format("wrote {} ({} triangles, {} liner, {} m slice, units {})\n", o.output,
                           mesh.triangles.size(), c.drum.liner, c.drum.slice_length, o.units);
}

struct ShowOptions {
  std::vector<std::string> inputs;
  std::string output = "spectra.svg";
  std::string mode = "total";
  std::string quantity = "power";  // or "frequency": what each bin's curve plots
  bool by_kind = false;            // a curve per pair kind too (those with collisions)
};

void show(const ShowOptions& o) {
  mill::Mode mode = mill::Mode::kTotal;
  for (int m = 0; m < mill::kModes; ++m) {
    if (mill::name(static_cast<mill::Mode>(m)) == o.mode) mode = static_cast<mill::Mode>(m);
  }
  std::filesystem::path svg = o.output;
  std::filesystem::path stem = svg.parent_path() / svg.stem();
  std::filesystem::path data = stem.string() + ".dat";
  std::filesystem::path script = stem.string() + ".gp";
  check_figure_directory(svg);  // before any input is read; the files are written at the end
  std::ostringstream dat;
  std::cout << fmt::format("  {:<36}{:>10}{:>10}{:>12}{:>12}{:>12}{:>12}\n", "file", "kind",
                           "speed rpm", "peak E [J]", "mean E [J]", "coll/s", "W/t balls");
  std::string plots;
  int block = 0;
  struct DrumLines {
    std::string label;
    mill::DrumPowerCheck check;
    std::string spread;  // Morrell over the file's frames, when it has them
  };
  std::vector<DrumLines> drums;
  for (const auto& input : o.inputs) {
    h5::Reader r(input, "clinker.spectrum", 1);
    mill::Spectrum s = mill::read_spectrum(r);
    auto kind = r.read_strings("/mill/kind").at(0);
    double speed = r.read("/mill/speed", "rpm").at(0);
    auto f = s.frequency(mode, kAllKinds);
    double freq = 0;
    for (double v : f) freq += v;
    double tonnes = s.ball_mass / 1000.0;
    std::cout << fmt::format("  {:<36}{:>10}{:>10.1f}{:>12.3g}{:>12.3g}{:>12.4g}{:>12.4g}\n",
                             std::filesystem::path(input).filename().string(), kind, speed,
                             s.peak_energy(mode, kAllKinds),
                             s.energy_weighted_mean(mode, kAllKinds), freq,
                             s.total_power(mode) / tonnes);
    if (kind == "drum") {
      // Files before 2026-12-25 measured the shape on the final state alone.
      std::string drum_label = std::filesystem::path(input).filename().string();
      if (r.contains("/charge_shape/frames")) {
        drum_label += fmt::format(" (charge shape: mean of {:.0f} frames)",
                                  r.read("/charge_shape/frames", "1").at(0));
      } else if (r.contains("/charge_shape/toe_angle")) {
        drum_label += " (charge shape: the final frame)";
      }
      const FileChargeShape shape = read_charge_shape(r, input);
      const mill::DrumPowerCheck check = mill::drum_power_check(
          r.read("/mill/diameter", "m").at(0), r.read("/mill/length", "m").at(0),
          r.read("/mill/speed", "rad/s").at(0), r.read("/mill/filling_fraction", "1").at(0),
          r.read("/mill/critical_speed_fraction", "1").at(0),
          r.read("/mill/ball_diameter_max", "m").at(0), r.read("/power/mean", "W").at(0),
          s.ball_mass, shape.mean);
      drums.push_back({drum_label + ": ", check,
                       mill::morrell_spread_line("  ", check,
                                                 mill::morrell_frame_spread(check, shape.frames))});
    }
    // One data block per curve: all kinds, then (--by-kind) each kind that has collisions.
    const std::string label = fmt::format("{} {:.0f} rpm", kind, speed);
    auto add_curve = [&](std::span<const mill::PairKind> kinds, const std::string& title,
                         bool dashed) {
      const auto y = o.quantity == "frequency" ? s.frequency(mode, kinds) : s.power(mode, kinds);
      const double per = o.quantity == "frequency" ? 1.0 : tonnes;
      dat << "# " << input << ": " << title << "\n";
      for (std::size_t b = 0; b < s.bins(); ++b) {
        if (y[b] > 0) {
          dat << fmt::format("{:.6e} {:.6e}\n", mill::bin_centre(s.bin_edges, b), y[b] / per);
        }
      }
      dat << "\n\n";
      plots += fmt::format("{}{} index {} using 1:2 with linespoints{} title '{}' noenhanced",
                           plots.empty() ? "" : ", ", gnuplot_quote(data), block++,
                           dashed ? " dashtype 2" : "", title);
    };
    add_curve(kAllKinds, label, false);
    if (o.by_kind) {
      for (auto k : kAllKinds) {
        const mill::PairKind one[] = {k};
        const auto f_k = s.frequency(mode, one);
        if (std::any_of(f_k.begin(), f_k.end(), [](double v) { return v > 0; })) {
          add_curve(one, label + " " + std::string(mill::name(k)), true);
        }
      }
    }
  }
  for (const DrumLines& d : drums) {
    std::cout << mill::power_check_line(d.label, d.check) << d.spread;
  }
  open_figure_file(data) << dat.str();
  std::ofstream gp = open_figure_file(script);
  gp << "set terminal svg size 800,500 dynamic\nset output " << gnuplot_quote(svg) << "\n"
     << "set logscale xy\nset format x '10^{%L}'\nset format y '10^{%L}'\n"
     << "set xlabel 'energy per collision [J]'\n"
     << "set ylabel '" << o.mode
     << (o.quantity == "frequency" ? " collisions per bin [1/s]"
                                   : " power per bin per tonne of balls [W/t]")
     << "'\n"
     << (o.by_kind ? "set key below\n" : "set key outside right\n") << "set grid\nplot " << plots
     << "\n";
  gp.close();
  if (run_gnuplot(script)) std::cout << "wrote " << svg.string() << '\n';
}

struct PeaksOptions {
  std::vector<std::string> inputs;
  mill::PeakRule rule;
};

std::string_view short_name(mill::PairKind k) {
  static constexpr std::string_view kShort[] = {"bb", "bw", "bc", "cc", "cw"};
  return kShort[static_cast<int>(k)];
}

// `clinker mill peaks`: every reading of each spectrum (mode x frequency or power x all kinds,
// the clinker kinds, each kind) through one peak rule (mill/spectrum_peaks.h), with the kind
// that makes each peak, and whether the reading shows the paper's two peaks (Fig. 5b).
void peaks(const PeaksOptions& o) {
  constexpr mill::PairKind kClinkerKinds[] = {
      mill::PairKind::kBallClinker, mill::PairKind::kClinkerClinker, mill::PairKind::kClinkerWall};
  mill::check_peak_rule(o.rule);  // before any output
  for (const auto& input : o.inputs) {
    h5::Reader r(input, "clinker.spectrum", 1);
    const mill::Spectrum s = mill::read_spectrum(r);
    std::cout << fmt::format(
        "{}: sampled {:.3g} s; rule: {}-bin running mean, separate below {:.2g} of the lower "
        "peak, kept above {:.2g} of the highest and with >= {:.0f} collisions in its window\n",
        input, s.sampled_time, o.rule.window, o.rule.dip, o.rule.min_height, o.rule.min_collisions);
    // What the reader needs to judge the sample: was the power steady, how soft the contacts.
    std::string run_line = "  power per revolution [W]:";
    if (r.contains("/power/per_revolution")) {
      for (double p : r.read("/power/per_revolution", "W")) run_line += fmt::format(" {:.4g}", p);
    }
    if (r.contains("/run/steady")) {
      run_line += r.read("/run/steady", "1").at(0) > 0 ? " (steady)" : " (NOT steady)";
    }
    if (r.contains("/run/max_overlap_ratio_by_kind")) {
      run_line += "; largest overlap [% of the smaller radius]:";
      const auto by_kind = r.read("/run/max_overlap_ratio_by_kind", "1");
      for (std::size_t k = 0; k < by_kind.size() && k < std::size(kAllKinds); ++k) {
        if (by_kind[k] > 0) {
          run_line += fmt::format(" {} {:.2g}", short_name(kAllKinds[k]), 100 * by_kind[k]);
        }
      }
    } else if (r.contains("/run/max_overlap_ratio")) {
      run_line += fmt::format("; largest overlap {:.2g} % (over all kinds)",
                              100 * r.read("/run/max_overlap_ratio", "1").at(0));
    }
    std::cout << run_line << '\n';
    std::cout << "  per kind (total and impact): collisions/s, number-mean E, peak E of the "
                 "frequency and of the power, energy-weighted mean E [J]\n";
    for (mill::Mode mode : {mill::Mode::kTotal, mill::Mode::kImpact}) {
      for (auto k : kAllKinds) {
        const mill::Histogram& h = s.at(mode, k);
        double n = 0, e = 0;
        for (std::size_t b = 0; b < h.count.size(); ++b) {
          n += static_cast<double>(h.count[b]);
          e += h.energy[b];
        }
        if (n == 0) continue;
        const std::array<mill::PairKind, 1> one = {k};
        auto f = s.frequency(mode, one);
        const auto fmax =
            static_cast<std::size_t>(std::max_element(f.begin(), f.end()) - f.begin());
        const double f_peak = mill::bin_centre(s.bin_edges, fmax);
        std::cout << fmt::format("    {:<7}{:<16}{:>11.3g}{:>11.3g}{:>11.3g}{:>11.3g}{:>11.3g}\n",
                                 mill::name(mode), mill::name(k), n / s.sampled_time, e / n, f_peak,
                                 s.peak_energy(mode, one), s.energy_weighted_mean(mode, one));
      }
    }
    std::cout << "  reading: peaks as energy [J] (height / highest, kinds with their share of "
                 "the height (the largest first, others >= 10 %), collisions in the window); "
                 "'paper' when clinker-clinker makes the lowest and ball-clinker a higher one\n";
    struct KindSet {
      std::string label;
      std::vector<mill::PairKind> kinds;
    };
    std::vector<KindSet> sets = {
        {"all kinds", {std::begin(kAllKinds), std::end(kAllKinds)}},
        {"clinker kinds", {std::begin(kClinkerKinds), std::end(kClinkerKinds)}}};
    for (auto k : kAllKinds) sets.push_back({std::string(mill::name(k)), {k}});
    for (int m = 0; m < mill::kModes; ++m) {
      const auto mode = static_cast<mill::Mode>(m);
      for (auto quantity : {mill::Quantity::kFrequency, mill::Quantity::kPower}) {
        for (const auto& set : sets) {
          const auto found = mill::read_peaks(s, mode, quantity, set.kinds, o.rule);
          if (found.empty()) continue;
          std::string line;
          for (const auto& p : found) {
            // The dominant kind first, then every other kind with a tenth of the height or more.
            std::string makers = fmt::format("{} {:.0f} %", short_name(p.dominant),
                                             100 * p.share[static_cast<int>(p.dominant)]);
            for (auto k : set.kinds) {
              const double share = p.share[static_cast<int>(k)];
              if (k != p.dominant && share >= 0.1) {
                makers += fmt::format(" {} {:.0f} %", short_name(k), 100 * share);
              }
            }
            line += fmt::format("  {:.2g} ({:.2g}, {}, n {:.2g})", p.peak.energy, p.relative_height,
                                makers, p.collisions);
          }
          std::cout << fmt::format("    {:<7}{:<10}{:<17}{}{}\n", mill::name(mode),
                                   quantity == mill::Quantity::kFrequency ? "frequency" : "power",
                                   set.label, line,
                                   mill::shows_paper_two_peaks(found) ? "  paper" : "");
        }
      }
    }
  }
}

void sweep(const SweepOptions& o) {
  if (o.output.empty())
    throw ConfigError("clinker mill sweep: -o/--output (a directory) is required");
  if (o.key.empty()) throw ConfigError("clinker mill sweep: --vary KEY is required");
  const auto cases = sweep_cases(o);
  if (o.config.print_config) {  // the first case's resolved config
    RunOptions first;
    first.config.overrides = cases.front().overrides;
    first.config.print_config = true;
    first.input = o.input;
    run(first);
    return;
  }
  MpiSession mpi;
  if (mpi.rank() == 0) std::filesystem::create_directories(o.output);
  mpi.barrier();
  int ran = 0, failed = 0;
  for (std::size_t i = static_cast<std::size_t>(mpi.rank()); i < cases.size();
       i += static_cast<std::size_t>(mpi.size())) {
    const auto& c = cases[i];
    if (!o.fresh && std::filesystem::exists(c.file)) {
      spdlog::info("case {}/{} ({}): {} exists, kept", i + 1, cases.size(), c.label,
                   c.file.string());
      continue;
    }
    spdlog::info("case {}/{} ({}) on rank {} of {}", i + 1, cases.size(), c.label, mpi.rank(),
                 mpi.size());
    RunOptions run_options;
    run_options.config.overrides = c.overrides;
    run_options.input = o.input;
    run_options.output = c.file.string();
    // One bad case (a run whose state went non-finite, a file that cannot be written) must not
    // stop the others, nor leave the other ranks waiting for this one at the sums below.
    try {
      run(run_options);
      ++ran;
    } catch (const Error& e) {
      spdlog::error("case {}/{} ({}) failed, no file written: {}", i + 1, cases.size(), c.label,
                    e.what());
      ++failed;
    }
  }
  const int total = mpi.sum(ran), failures = mpi.sum(failed);
  if (mpi.rank() == 0) {
    std::cout << fmt::format("sweep: {} case(s) run, {} kept, {} failed, on {} rank(s)\n", total,
                             cases.size() - static_cast<std::size_t>(total + failures), failures,
                             mpi.size());
    ShowOptions show_options;
    for (const auto& c : cases) {
      if (std::filesystem::exists(c.file)) show_options.inputs.push_back(c.file.string());
    }
    show_options.output = (std::filesystem::path(o.output) / "sweep.svg").string();
    if (!show_options.inputs.empty()) show(show_options);
  }
  if (failures > 0) {
    throw Error(fmt::format(
        "clinker mill sweep: {} of {} case(s) failed (their messages are above); the files of "
        "the others are written, and a rerun runs only the missing ones",
        failures, cases.size()));
  }
}

struct ShapeOptions {
  std::string spectrum, frames;
  std::string output = "speed_profile.svg";  // the pooled speed profile's figure
  mill::ChargeShapeOptions shape;
  std::string radial_bin;
};

// `clinker mill shape spectrum.h5 DIR`: the charge shape of a drum in Morrell's terms from the
// run's snapshots (DIR/charge_*.vtk, `clinker mill run --snapshots DIR`), frame by frame, with
// the mean and the frame-to-frame spread, and Morrell's net power of the mean shape beside the
// DEM's and Rowland's (docs/mill.md, "Empirical checks").
void shape(const ShapeOptions& o) {
  h5::Reader r(o.spectrum, "clinker.spectrum", 1);
  if (r.read_strings("/mill/kind").at(0) != "drum") {
    throw ConfigError(fmt::format("clinker mill shape: {} is not a drum's spectrum", o.spectrum));
  }
  const double diameter = r.read("/mill/diameter", "m").at(0);
  const double length = r.read("/mill/length", "m").at(0);
  const double speed = r.read("/mill/speed", "rad/s").at(0);
  const double filling = r.read("/mill/filling_fraction", "1").at(0);
  const double ball_mass = r.read("/mill/ball_mass", "kg").at(0);
  std::vector<std::filesystem::path> files;
  if (!std::filesystem::is_directory(o.frames)) {
    throw FileError(fmt::format("{}: not a directory of snapshots", o.frames));
  }
  for (const auto& e : std::filesystem::directory_iterator(o.frames)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("charge_") && name.ends_with(".vtk")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw FileError(fmt::format("{}: no charge_*.vtk frames", o.frames));
  // The profile figure's place, checked before the frames are read so that a bad -o stops
  // first; its files are written at the end, so a failure leaves none.
  const std::filesystem::path svg = o.output;
  const std::filesystem::path stem = svg.parent_path() / svg.stem();
  const std::filesystem::path data = stem.string() + ".dat", script = stem.string() + ".gp";
  check_figure_directory(svg);
  mill::ChargeShapeOptions opt = o.shape;
  opt.shell_radius = 0.5 * diameter;
  opt.slice_length = length;
  opt.shell_speed = speed;
  if (!o.radial_bin.empty()) opt.radial_bin = units::to_si(o.radial_bin, "m");
  const double bed_density = mill::drum_bed_density(ball_mass, filling, diameter, length);
  const double bed_volume = ball_mass / bed_density;  // J π r_m² L
  std::cout << fmt::format(
      "{}: {} frames in {}; Morrell's ρ_c = ball mass / (J π r_m² L) = {:.4g} kg/m³\n", o.spectrum,
      files.size(), o.frames, bed_density);
  const double critical_fraction = r.read("/mill/critical_speed_fraction", "1").at(0);
  const double top_ball = r.read("/mill/ball_diameter_max", "m").at(0);
  const double power = r.read("/power/mean", "W").at(0);
  // Per frame: toe, shoulder, the measured inner surface, bed density and β, the radius of zero
  // speed r_0 and the slip at the shell; Morrell's reading (bed of the filling): its r_i,
  // z = r_0 / r_i and net power per tonne of balls; the torque sum g Ω x_c per tonne; the R² of
  // the binned speed profile about the line that gives r_0.
  constexpr int kColumns = 12;
  const std::string row_format =
      "  {:<20}{:>7.1f}{:>10.1f}{:>8.3f}{:>8.4g}{:>7.3f}{:>8.3f}{:>7.3f}{:>8.3f}{:>7.3f}{:>8.3g}"
      "{:>10.3g}{:>7.3f}\n";
  std::cout << fmt::format(
      "  {:<20}{:>7}{:>10}{:>8}{:>8}{:>7}{:>8}{:>7}{:>8}{:>7}{:>8}{:>10}{:>7}\n", "frame", "toe °",
      "shoulder °", "r_i [m]", "bed", "beta", "r_0 [m]", "slip", "r_i (J)", "z (J)", "M kW/t",
      "gΩx kW/t", "R²");
  auto print_row = [&](std::string_view label, const std::array<double, kColumns>& v, double deg) {
    std::cout << fmt::vformat(
        row_format, fmt::make_format_args(label, v[0] * deg, v[1] * deg, v[2], v[3], v[4], v[5],
                                          v[6], v[7], v[8], v[9], v[10], v[11]));
  };
  // The frames' mean shape and their speed profile pooled (as `mill run` takes them).
  mill::ChargeShapeSeries series;
  constexpr double kDeg = 180 / std::numbers::pi;
  std::vector<std::array<double, kColumns>> rows;
  int outside = 0;  // frames outside Morrell's model
  std::string why_outside;
  for (const auto& file : files) {
    // The balls' shape, as `mill run` measures it: clinker, when there is any, rides in their
    // voids.
    mill::ChargeFrame f =
        mill::particles_of_group(mill::read_snapshot_frame(file, 1.0), mill::kBallGroup);
    double volume = 0;
    for (double m : f.mass) volume += m;  // unit density: the balls' volume
    for (double& m : f.mass) m *= ball_mass / volume;
    opt.bed_packing = volume / bed_volume;
    // A frame with no measurable shape (a few balls spread over the shell, or none in the
    // charge) is said and skipped, as `mill run` does for its frames.
    mill::ChargeShape s;
    try {
      s = mill::measure_charge_shape(f, opt);
    } catch (const ConfigError& e) {
      std::cout << fmt::format("  {:<20} no shape: {}\n", file.filename().string(), e.what());
      series.skip(e.what());
      continue;
    }
    const mill::DrumPowerCheck check = mill::drum_power_check(
        diameter, length, speed, filling, critical_fraction, top_ball, power, ball_mass, s);
    // A frame Morrell's sector cannot describe (a slipping bed: the zero-speed line beyond the
    // shell) gets no Morrell power (nan), and the means skip it.
    double morrell = std::numeric_limits<double>::quiet_NaN();
    if (auto why = mill::morrell_outside_model(*check.morrell)) {
      ++outside;
      why_outside = *why;
    } else {
      morrell = mill::morrell_net_power(*check.morrell).net() / ball_mass;
    }
    rows.push_back(
        {s.morrell.toe_angle, s.morrell.shoulder_angle, s.morrell.inner_radius, s.bed_density,
         s.charge_fraction, s.morrell.zero_speed_factor * s.morrell.inner_radius, s.shell_slip,
         check.morrell->shape.inner_radius, check.morrell->shape.zero_speed_factor, morrell,
         mill::kStandardGravity * std::abs(speed) * s.centre_of_mass_offset, s.speed_profile_r2});
    series.add(s);
    print_row(file.filename().string(), rows.back(), kDeg);
  }
  if (rows.empty()) {
    throw ConfigError(fmt::format("clinker mill shape: none of the {} frames in {} has a shape",
                                  files.size(), o.frames));
  }
  // Each column's mean and frame-to-frame deviation (the toe and shoulder as angles).
  std::array<double, kColumns> mean{}, sd{};
  for (int k = 0; k < kColumns; ++k) {
    std::vector<double> column;
    for (const auto& row : rows) column.push_back(row[k]);
    const mill::FrameMean fm = mill::frame_mean(column, k < 2);
    mean[k] = fm.mean, sd[k] = fm.sd;
  }
  if (series.skipped() > 0) {
    std::cout << fmt::format("  {} of {} frames have no shape and are left out\n", series.skipped(),
                             files.size());
  }
  if (outside > 0) {
    std::cout << fmt::format(
        "  {} of {} frames lie outside Morrell's model (M kW/t nan, left out of its mean): {}\n",
        outside, rows.size(), why_outside);
  }
  print_row("mean", mean, kDeg);
  print_row("sd (frame to frame)", sd, kDeg);
  const mill::ChargeShape mean_shape = series.mean();
  std::cout << mill::power_check_line(
      "mean shape: ", mill::drum_power_check(diameter, length, speed, filling, critical_fraction,
                                             top_ball, power, ball_mass, mean_shape));
  // Against the mean line: slip × Ω r_m × (r − r_0) / (r_m − r_0), in units of Ω r_m.
  const double rm = 0.5 * diameter, r0 = mean[5], slip = mean[6];
  std::cout << fmt::format(
      "speed profile of the charge's cells, all frames (v_θ in units of Ω r_m = {:.3g} m/s):\n"
      "  {:>8}{:>12}{:>10}{:>10}\n",
      std::abs(speed) * rm, "r [m]", "mass share", "v_θ", "line");
  double pooled_mass = 0;
  for (const mill::RadialSpeed& b : mean_shape.speed_profile) pooled_mass += b.mass;
  // The figure's data beside it (r, v_θ and the line, in units of Ω r_m), and its script.
  std::ofstream dat = open_figure_file(data);
  dat << "# " << o.spectrum << ", " << files.size()
      << " frames: r [m], v_theta / (Omega r_m), the mean line\n";
  for (const mill::RadialSpeed& b : mean_shape.speed_profile) {
    const double r_bin = b.radius, v = b.speed / (std::abs(speed) * rm);
    const double line = slip * (r_bin - r0) / (rm - r0);
    std::cout << fmt::format("  {:>8.3f}{:>12.3f}{:>10.3f}{:>10.3f}\n", r_bin, b.mass / pooled_mass,
                             v, line);
    dat << fmt::format("{:.6g} {:.6g} {:.6g}\n", r_bin, v, line);
  }
  dat.close();
  std::ofstream gp = open_figure_file(script);
  gp << "set terminal svg size 700,500 dynamic\nset output " << gnuplot_quote(svg) << "\n"
     << "set xlabel 'radius r [m]'\nset ylabel 'tangential speed v_θ / (Ω r_m)'\n"
     << "set grid\nset key bottom right noenhanced\nset xrange [0:" << rm << "]\n"
     << fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead dashtype 2\n", mean[2])
     << fmt::format("set label 'r_i' at {},graph 0.95 offset 0.5,0\n", mean[2])
     << fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead dashtype 3\n", r0)
     << fmt::format("set label 'r_0' at {},graph 0.9 offset 0.5,0\n", r0)
     << "plot 0 notitle lc 'gray', " << gnuplot_quote(data)
     << fmt::format(" using 1:2 with points pt 7 title 'DEM, {} frames', ", files.size())
     << gnuplot_quote(data)
     << fmt::format(" using 1:3 with lines title 'the line of z (R² {:.3f})'\n", mean[11]);
  gp.close();
  if (run_gnuplot(script)) std::cout << "wrote " << svg.string() << '\n';
}

}  // namespace

void attach_mill(CLI::App& app) {
  app.require_subcommand(1);
  auto run_options = std::make_shared<RunOptions>();
  CLI::App* run_cmd = app.add_subcommand("run", "Simulate a mill and write its energy spectra");
  run_cmd->add_option("config", run_options->input, "Mill config (TOML)")->required();
  run_cmd->add_option("-o,--output", run_options->output, "Spectrum file to write (HDF5)");
  run_cmd->add_option("--snapshots", run_options->snapshots.directory,
                      "Write VTK snapshots of the charge while sampling to this directory");
  run_cmd
      ->add_option("--snapshots-per-revolution", run_options->snapshots.per_revolution,
                   "Snapshot frames per revolution")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  run_cmd->add_option("--checkpoint-every", run_options->checkpoint_every,
                      "Write a checkpoint every this much mill time (\"0.5 s\") or steps "
                      "(\"20000 steps\"); only the latest is kept");
  run_cmd->add_option("--checkpoint", run_options->checkpoint_file,
                      "Checkpoint file (default: OUTPUT.checkpoint; removed when the run ends)");
  run_cmd->add_option("--restart", run_options->restart,
                      "Continue the run from this checkpoint (same config; threads may differ)");
  add_config_options(*run_cmd, run_options->config);
  run_cmd->callback([run_options] { run(*run_options); });

  auto stl_options = std::make_shared<LinerStlOptions>();
  CLI::App* stl_cmd = app.add_subcommand(
      "liner-stl", "Export a drum config's analytic liner as an STL mesh (for liner = \"stl\")");
  stl_cmd->add_option("config", stl_options->input, "Mill config (TOML), a drum")->required();
  stl_cmd->add_option("-o,--output", stl_options->output, "STL file to write");
  stl_cmd->add_option("--units", stl_options->units, "Length unit of the file")
      ->capture_default_str();
  stl_cmd->add_option("--format", stl_options->format, "ascii or binary")
      ->check(CLI::IsMember({"ascii", "binary"}))
      ->capture_default_str();
  stl_cmd->add_option("--arc-facets", stl_options->arc_facets, "Chords per shell arc")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  add_config_options(*stl_cmd, stl_options->config);
  stl_cmd->callback([stl_options] { liner_stl(*stl_options); });

  auto show_options = std::make_shared<ShowOptions>();
  CLI::App* show_cmd =
      app.add_subcommand("show", "Overlay spectra (SVG through gnuplot) and print their figures");
  show_cmd->add_option("spectra", show_options->inputs, "Spectrum files")->required();
  show_cmd->add_option("-o,--output", show_options->output, "SVG to write")->capture_default_str();
  show_cmd->add_option("--mode", show_options->mode, "normal, shear, total or impact")
      ->check(CLI::IsMember({"normal", "shear", "total", "impact"}))
      ->capture_default_str();
  show_cmd
      ->add_option("--quantity", show_options->quantity,
                   "power (W per bin per tonne of balls) or frequency (collisions per bin per s)")
      ->check(CLI::IsMember({"power", "frequency"}))
      ->capture_default_str();
  show_cmd->add_flag(
      "--by-kind", show_options->by_kind,
      "Also a dashed curve per pair kind (ball_ball, ..., clinker_wall) of each file");
  show_cmd->callback([show_options] { show(*show_options); });

  auto shape_options = std::make_shared<ShapeOptions>();
  CLI::App* shape_cmd = app.add_subcommand(
      "shape", "A drum charge's toe, shoulder and inner radius from snapshots; Morrell's power");
  shape_cmd->add_option("spectrum", shape_options->spectrum, "The run's spectrum file")->required();
  shape_cmd->add_option("frames", shape_options->frames, "Its --snapshots directory")->required();
  shape_cmd
      ->add_option("--angle-bins", shape_options->shape.angle_bins, "Angle bins, a multiple of 4")
      ->capture_default_str();
  shape_cmd->add_option("--radial-bin", shape_options->radial_bin,
                        "Radial bin width (default 1.5 mean ball diameters)");
  shape_cmd
      ->add_option("--gap-bins", shape_options->shape.gap_bins,
                   "Sparse bins in a row that end the charge")
      ->capture_default_str();
  shape_cmd
      ->add_option("-o,--output", shape_options->output,
                   "Figure of the speed profile (SVG; its .dat and .gp beside it)")
      ->capture_default_str();
  shape_cmd->callback([shape_options] { shape(*shape_options); });

  auto peaks_options = std::make_shared<PeaksOptions>();
  CLI::App* peaks_cmd = app.add_subcommand(
      "peaks", "Peaks of every reading of spectra (mode, frequency or power, pair kinds)");
  peaks_cmd->add_option("spectra", peaks_options->inputs, "Spectrum files")->required();
  peaks_cmd->add_option("--window", peaks_options->rule.window, "Bins of the running mean (odd)")
      ->capture_default_str();
  peaks_cmd
      ->add_option("--dip", peaks_options->rule.dip,
                   "Peaks are separate when the values between fall below this fraction of the "
                   "lower one")
      ->capture_default_str();
  peaks_cmd
      ->add_option("--min-height", peaks_options->rule.min_height,
                   "Peaks below this fraction of the highest are not counted")
      ->capture_default_str();
  peaks_cmd
      ->add_option("--min-collisions", peaks_options->rule.min_collisions,
                   "Peaks with fewer collisions in their window are not counted")
      ->capture_default_str();
  peaks_cmd->callback([peaks_options] { peaks(*peaks_options); });

  auto sweep_options = std::make_shared<SweepOptions>();
  CLI::App* sweep_cmd = app.add_subcommand(
      "sweep",
      "Run one mill config at several values of a key (and replica seeds), MPI across cases");
  sweep_cmd->add_option("config", sweep_options->input, "Mill config (TOML)")->required();
  sweep_cmd->add_option("-o,--output", sweep_options->output, "Directory for the spectra");
  sweep_cmd->add_option("--vary", sweep_options->key, "The key to vary, e.g. mill.disk_speed");
  sweep_cmd->add_option("--values", sweep_options->values, "Its values, e.g. '220 rpm' '400 rpm'");
  sweep_cmd->add_option("--replicas", sweep_options->replicas, "Seeds 1..N per value")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sweep_cmd->add_flag("--fresh", sweep_options->fresh, "Rerun cases whose file exists");
  add_config_options(*sweep_cmd, sweep_options->config);
  sweep_cmd->callback([sweep_options] { sweep(*sweep_options); });
}

}  // namespace clinker::cli
