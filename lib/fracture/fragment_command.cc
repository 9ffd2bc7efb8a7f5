// `clinker fragment`: build bonded clinker samples and impact them on a rigid target.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>

#include "cli/command.h"
#include "core/config.h"
#include "core/error.h"
#include "core/h5.h"
#include "core/h5_digest.h"
#include "core/output_path.h"
#include "core/progress.h"
#include "core/sha256.h"
#include "core/units.h"
#include "fracture/impact.h"
#include "fracture/sample_builder.h"

namespace clinker::cli {
namespace {

struct BuildCommandOptions {
  ConfigOptions config;
  std::string config_path, output, dump;
  bool xdmf = true;
};

void print_report(const fracture::Sample& s, const fracture::BuildReport& r,
                  const std::string& output) {
  using fracture::kBeamTagNames;
  std::cout << fmt::format("sample {} ({} {}, {}), seed {}\n", output, s.microstructure, s.shape,
                           units::format_in(s.extent.x(), "um"), s.seed);
  std::cout << fmt::format("  elements           {}\n", r.elements);
  std::cout << fmt::format("  beams              {}\n", r.beams);
  for (std::size_t t = 0; t < fracture::kBeamTagCount; ++t) {
    std::cout << fmt::format("    {:<22} {}\n", kBeamTagNames[t], r.beams_by_tag[t]);
  }
  std::cout << fmt::format("  mean coordination  {:.3f} ({:.3f} beams per element)\n",
                           r.mean_coordination, r.mean_coordination / 2);
  std::cout << fmt::format("    by phase           {} {:.3f}, {} {:.3f}\n", s.phase_names[0],
                           r.coordination_by_phase[0], s.phase_names[1],
                           r.coordination_by_phase[1]);
  std::cout << fmt::format("  isolated elements  {}\n", r.isolated_elements);
  std::cout << fmt::format("  phases (elements)  {} {:.2f} %, {} {:.2f} %\n", s.phase_names[0],
                           100 * r.crystalline_element_fraction, s.phase_names[1],
                           100 * r.amorphous_element_fraction);
  if (r.amorphous_region_fraction > 0) {
    std::cout << fmt::format(
        "  amorphous region   {:.2f} % of the lattice sites (crystallites: within {:.3f} "
        "seed radii of their seeds), {:.1f} % of its sites filled\n",
        100 * r.amorphous_region_fraction, r.crystal_ratio, 100 * r.amorphous_sites_filled);
  }
  if (s.microstructure != "monocrystal") {
    std::cout << fmt::format(
        "  crystallites       {} ({} seeds dropped); inner ones: mean diameter {:.1f} um, "
        "spread of ln d {:.2f}\n",
        r.grains, r.dropped_grain_seeds, r.grain_mean_diameter * 1e6, r.grain_spread);
  }
  std::cout << fmt::format("  density            {:.0f} kg/m^3 (element mass / sample volume)\n",
                           r.density);
  std::cout << fmt::format("  build time         {:.2f} s\n", r.seconds);
}

void run_build(const BuildCommandOptions& options) {
  auto doc = config::Document::from_file(options.config_path);
  for (const auto& o : options.config.overrides) doc.apply_override(o);
  fracture::BuildOptions build = fracture::read_build_options(doc);
  doc.finish();
  if (options.config.print_config) {
    std::cout << doc.resolved_toml() << '\n';
    return;
  }
  if (options.output.empty()) throw ConfigError("clinker fragment build: -o OUTPUT is required");
  // Fail before the build, not after it, when the output cannot go where it is asked to.
  check_output_directory(options.output);
  spdlog::info("building the sample");
  fracture::BuildReport report;
  fracture::Sample sample = fracture::build_sample(build, &report);
  h5::Meta meta;
  meta.format = std::string(fracture::kSampleFormat);
  meta.format_version = fracture::kSampleFormatVersion;
  meta.config = doc.resolved_toml();
  meta.seed = build.seed;
  meta.citations = {
      "Mishra et al., En route to a multi-model scheme for clinker comminution with chemical "
      "grinding aids: Table A2 (DEM parameters), Eq. (1) (breaking rule)",
      "H. A. Carmona, F. K. Wittel, F. Kun, H. J. Herrmann, Fragmentation processes in impact "
      "of spheres, Phys. Rev. E 77, 051302 (2008): bonded beam-element model",
      "J. K. Salmon et al., Parallel random numbers: as easy as 1, 2, 3, SC'11 (Philox4x32-10)"};
  {
    h5::Writer writer(options.output, meta);
    fracture::write_sample(writer, sample);
    writer.commit();
  }
  if (options.xdmf) {
    std::filesystem::path xmf = options.output;
    xmf.replace_extension(".xmf");
    fracture::write_sample_xdmf(xmf, options.output, sample);
  }
  if (!options.dump.empty()) fracture::write_lammps_dump(options.dump, sample);
  print_report(sample, report, options.output);
}

struct ImpactCommandOptions {
  std::string sample, output, dump;
  std::string energy, velocity, dt = "1e-10 s", time_limit = "2 us", quiet_time = "0.1 us";
  std::string target_modulus = "210 GPa", strain_measure = "tensile", rotation_measure = "bending";
  double target_poisson = 0.3, friction = 1.0;
  int threads = 1;
  std::string checkpoint_every, checkpoint_file, restart;
};

double quantity(const std::string& flag, const std::string& text, const std::string& unit) {
  try {
    return units::to_si(text, unit);
  } catch (const std::exception& e) {
    throw ConfigError(
        fmt::format("clinker fragment impact: {} = \"{}\": {}", flag, text, e.what()));
  }
}

// A LAMMPS text dump of the final state (OVITO): id, phase, fragment, position, velocity,
// radius (SI); written beside the output (.tmp, then renamed).
void write_impact_dump(const std::filesystem::path& path, const fracture::Sample& s,
                       const fracture::ImpactResult& r) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw FileError(fmt::format("{}: cannot write", tmp.string()));
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (std::size_t e = 0; e < s.element_count(); ++e) {
      const double p[3] = {r.x[e], r.y[e], r.z[e]};
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], p[d] - s.radius[e]);
        hi[d] = std::max(hi[d], p[d] + s.radius[e]);
      }
    }
    out << "ITEM: TIMESTEP\n"
        << r.steps << "\nITEM: NUMBER OF ATOMS\n"
        << s.element_count() << "\nITEM: BOX BOUNDS ff ff ff\n";
    for (int d = 0; d < 3; ++d) out << fmt::format("{:.9e} {:.9e}\n", lo[d], hi[d]);
    out << "ITEM: ATOMS id type fragment x y z vx vy vz radius\n";
    for (std::size_t e = 0; e < s.element_count(); ++e) {
      out << fmt::format("{} {} {} {:.9e} {:.9e} {:.9e} {:.6e} {:.6e} {:.6e} {:.6e}\n", e + 1,
                         int(s.phase[e]) + 1, r.fragments.fragment[e], r.x[e], r.y[e], r.z[e],
                         r.vx[e], r.vy[e], r.vz[e], s.radius[e]);
    }
    if (!out) throw FileError(fmt::format("{}: write failed", tmp.string()));
  }
  std::filesystem::rename(tmp, path);
}

// The small fragments' power-law exponent of one impact, or why there is none. A plain flag
// and value, not std::optional: GCC 12 warns (falsely) of an uninitialised optional payload.
struct SmallFragmentFit {
  bool fitted = false;
  fracture::PowerLawFit fit;  // valid when fitted
  std::string note;           // why not, when not fitted
};

SmallFragmentFit small_fragment_fit(const fracture::Fragments& f) {
  SmallFragmentFit out;
  try {
    out.fit = fracture::fit_small_fragment_exponent(f);
  } catch (const std::exception& e) {
    out.note = e.what();
    return out;
  }
  // The likelihood's search bracket ends at 12 (power_law.cc): an exponent there means the
  // small fragments are (nearly) all single elements and the fit says nothing.
  if (out.fit.exponent > 11.9) {
    out.note = fmt::format(
        "the fit ran to its bound alpha = 12: the {} small fragments are (nearly) all single "
        "elements, so no power law can be fitted",
        out.fit.samples);
    return out;
  }
  out.fitted = true;
  return out;
}

void run_impact_command(const ImpactCommandOptions& c) {
  if (c.output.empty()) throw ConfigError("clinker fragment impact: -o OUTPUT is required");
  if (c.energy.empty() == c.velocity.empty()) {
    throw ConfigError("clinker fragment impact: give exactly one of --energy and --velocity");
  }
  check_output_directory(c.output);
  fracture::ImpactOptions o;
  if (!c.energy.empty()) o.energy = quantity("--energy", c.energy, "J");
  if (!c.velocity.empty()) o.velocity = quantity("--velocity", c.velocity, "m/s");
  if (!(o.energy > 0 || o.velocity > 0)) {
    throw ConfigError("clinker fragment impact: the impact energy or velocity must be > 0");
  }
  o.dt = quantity("--dt", c.dt, "s");
  o.time_limit = quantity("--time-limit", c.time_limit, "s");
  o.quiet_time = quantity("--quiet-time", c.quiet_time, "s");
  o.target_youngs_modulus = quantity("--target-modulus", c.target_modulus, "Pa");
  o.target_poisson_ratio = c.target_poisson;
  o.friction = c.friction;
  o.threads = c.threads;
  if (c.threads < 1) throw ConfigError("clinker fragment impact: --threads must be >= 1");
  if (!(c.target_poisson > -1 && c.target_poisson < 0.5)) {
    throw ConfigError(
        fmt::format("clinker fragment impact: --target-poisson = {}: must be in "
                    "(-1, 0.5)",
                    c.target_poisson));
  }
  o.bonded.rule.strain_measure = c.strain_measure == "literal" ? fracture::StrainMeasure::kLiteral
                                                               : fracture::StrainMeasure::kTensile;
  o.bonded.rule.rotation_measure = c.rotation_measure == "bending_and_torsion"
                                       ? fracture::RotationMeasure::kBendingAndTorsion
                                       : fracture::RotationMeasure::kBending;
  fracture::release_freed_memory_promptly();
  const fracture::Sample s = fracture::read_sample(c.sample);
  double mass = 0;
  for (double m : s.mass) mass += m;
  // Everything that changes the result, apart from the sample (its file's digest joins the
  // checkpoint identity) and the thread count (results do not depend on it).
  const std::string settings = fmt::format(
      "energy = \"{} J\"\nvelocity = \"{} m/s\"\ndt = \"{} s\"\n"
      "time_limit = \"{} s\"\nquiet_time = \"{} s\"\ntarget_youngs_modulus = \"{} Pa\"\n"
      "target_poisson_ratio = {}\nfriction = {}\ngamma_n = \"{} N*s/m\"\ngamma_t = \"{} N*s/m\"\n"
      "strain_measure = \"{}\"\nrotation_measure = \"{}\"\ngap = \"{} m\"\n"
      "skin = \"{} m\"\n",
      o.velocity > 0 ? 0.5 * mass * o.velocity * o.velocity : o.energy,
      o.velocity > 0 ? o.velocity : std::sqrt(2 * o.energy / mass), o.dt, o.time_limit,
      o.quiet_time, o.target_youngs_modulus, o.target_poisson_ratio, o.friction, o.gamma_n,
      o.gamma_t, c.strain_measure, c.rotation_measure, o.gap, o.skin);
  const std::string config =
      fmt::format("[impact]\nsample = \"{}\"\n{}threads = {}\n", c.sample, settings, o.threads);
  o.checkpoint.identity = sha256(settings + "sample = " + h5::content_digest(c.sample) + "\n");
  o.checkpoint.restart = c.restart;
  if (!c.checkpoint_every.empty()) {
    o.checkpoint.every_steps =
        dem::checkpoint_interval_steps(c.checkpoint_every, o.dt, "--checkpoint-every");
    o.checkpoint.path = c.checkpoint_file.empty() ? c.output + ".checkpoint" : c.checkpoint_file;
  } else if (!c.checkpoint_file.empty()) {
    throw ConfigError("clinker fragment impact: --checkpoint needs --checkpoint-every");
  }
  const auto total = std::size_t(std::llround(o.time_limit / o.check_interval));
  Progress progress("impact", total);
  o.progress = [&](double, std::size_t) { progress.advance(); };
  spdlog::info("impact: {} elements, {} beams, {:.4g} J at {:.4g} m/s", s.element_count(),
               s.beam_count(), o.velocity > 0 ? 0.5 * mass * o.velocity * o.velocity : o.energy,
               o.velocity > 0 ? o.velocity : std::sqrt(2 * o.energy / mass));
  const fracture::ImpactResult r = fracture::run_impact(s, o);
  progress.finish();

  const auto& f = r.fragments;
  const double density = mass / s.volume;
  const double diameter = s.extent.maxCoeff();
  const SmallFragmentFit small = small_fragment_fit(f);
  h5::Meta meta;
  meta.format = "clinker.fragment_impact";
  meta.format_version = 1;
  meta.config = config;
  meta.seed = s.seed;
  meta.citations = {
      "Mishra et al., En route to a multi-model scheme for clinker comminution with chemical "
      "grinding aids: Table A2, Eq. (1)",
      "H. A. Carmona, F. K. Wittel, F. Kun, H. J. Herrmann, Phys. Rev. E 77, 051302 (2008)",
      "A. Clauset, C. R. Shalizi, M. E. J. Newman, SIAM Review 51, 661 (2009)"};
  {
    h5::Writer w(c.output, meta);
    w.attribute("/summary", "stop_reason", r.stop_reason);
    w.attribute("/summary", "velocity_m_per_s", r.velocity);
    w.attribute("/summary", "energy_J", r.energy);
    w.attribute("/summary", "mass_kg", r.mass);
    w.attribute("/summary", "duration_s", r.duration);
    w.attribute("/summary", "steps", double(r.steps));
    w.attribute("/summary", "fragments", double(f.count()));
    w.attribute("/summary", "largest_fraction", f.largest_fraction());
    w.attribute("/summary", "second_largest_fraction", f.second_largest_fraction());
    w.attribute("/summary", "t10_percent", fracture::t10(f, density, diameter));
    w.attribute("/summary", "broken_beams", double(r.broken.size()));
    // A timing, not a result: apart, and marked volatile (left out of h5::content_digest).
    const std::vector<double> wall_seconds = {r.seconds};
    w.write("/timing/wall_seconds", wall_seconds, "s");
    w.attribute("/timing/wall_seconds", "volatile", "true");
    if (small.fitted) {
      w.attribute("/summary", "small_fragment_exponent", small.fit.exponent);
      w.attribute("/summary", "small_fragment_exponent_lower", small.fit.lower);
      w.attribute("/summary", "small_fragment_exponent_upper", small.fit.upper);
      w.attribute("/summary", "small_fragment_exponent_confidence", small.fit.confidence);
      w.attribute("/summary", "small_fragment_count", double(small.fit.samples));
    } else {
      w.attribute("/summary", "small_fragment_exponent_note", small.note);
    }
    w.write("/fragments/mass", f.mass, "kg");
    w.write("/fragments/element_count", f.element_count, "1");
    w.write("/fragments/equivalent_diameter", fracture::equivalent_diameters(f, density), "m");
    std::vector<int64_t> frag(f.fragment.begin(), f.fragment.end());
    w.write("/elements/fragment", frag, "1");
    std::vector<double> pos(3 * s.element_count()), vel(3 * s.element_count());
    for (std::size_t e = 0; e < s.element_count(); ++e) {
      pos[3 * e] = r.x[e], pos[3 * e + 1] = r.y[e], pos[3 * e + 2] = r.z[e];
      vel[3 * e] = r.vx[e], vel[3 * e + 1] = r.vy[e], vel[3 * e + 2] = r.vz[e];
    }
    w.write("/elements/position", pos, "m", {s.element_count(), 3});
    w.write("/elements/velocity", vel, "m/s", {s.element_count(), 3});
    std::vector<int64_t> intact(r.intact.begin(), r.intact.end());
    w.write("/beams/intact", intact, "1");
    std::vector<int64_t> bb;
    std::vector<double> bt, be;
    for (const auto& b : r.broken) {
      bb.push_back(b.beam);
      bt.push_back(b.time);
      be.push_back(b.energy);
    }
    w.write("/broken/beam", bb, "1");
    w.write("/broken/time", bt, "s");
    w.write("/broken/energy", be, "J");
    std::vector<int64_t> by_tag(r.broken_by_tag.begin(), r.broken_by_tag.end());
    w.write("/broken/by_tag", by_tag, "1");
    std::vector<std::string> tags(fracture::kBeamTagNames.begin(), fracture::kBeamTagNames.end());
    w.write_strings("/broken/tag_names", tags);
    std::vector<int64_t> by_mode(r.broken_by_mode.begin(), r.broken_by_mode.end());
    w.write("/broken/by_mode", by_mode, "1");
    w.write_strings("/broken/mode_names", std::vector<std::string>{"stretching", "bending"});
    const auto& l = r.ledger;
    std::vector<double> ledger = {l.impact,           l.kinetic,         l.fragment_kinetic,
                                  l.beam_elastic,     l.contact_elastic, l.normal_dissipated,
                                  l.shear_dissipated, l.broken_beams,    l.wall_work};
    w.write("/energy/ledger", ledger, "J");
    w.write_strings("/energy/ledger_names",
                    std::vector<std::string>{"impact", "kinetic", "fragment_kinetic",
                                             "beam_elastic", "contact_elastic", "normal_dissipated",
                                             "shear_dissipated", "broken_beams", "wall_work"});
    w.attribute("/energy", "relative_error", l.relative_error());
    const auto dist = fracture::mass_distribution(f.mass, s.mass[0], mass, 5);
    w.write("/distribution/bin_lower", dist.bin_lower, "kg");
    w.write("/distribution/bin_upper", dist.bin_upper, "kg");
    w.write("/distribution/count", dist.count, "1");
    w.write("/distribution/density", dist.density, "1/kg");
    w.commit();
  }
  std::filesystem::path dump = c.dump;
  if (dump.empty()) {
    dump = c.output;
    dump.replace_extension(".dump");
  }
  write_impact_dump(dump, s, r);
  if (o.checkpoint.writes()) std::filesystem::remove(o.checkpoint.path);

  std::cout << fmt::format("impact {} -> {}\n", c.sample, c.output);
  std::cout << fmt::format("  energy {} at {:.4g} m/s; {} steps, {} simulated, {:.1f} s wall\n",
                           units::format_in(r.energy, "mJ"), r.velocity, r.steps,
                           units::format_in(r.duration, "us"), r.seconds);
  std::cout << fmt::format("  stop: {}\n", r.stop_reason);
  if (r.restarted_from_step >= 0) {
    std::cout << fmt::format("  continued from {} at step {}\n", c.restart, r.restarted_from_step);
  }
  std::cout << fmt::format(
      "  fragments {}; largest {:.4f}, second {:.4f} of the mass; t10 {:.2f} %\n", f.count(),
      f.largest_fraction(), f.second_largest_fraction(), fracture::t10(f, density, diameter));
  std::cout << fmt::format("  broken beams {} of {}:", r.broken.size(), s.beam_count());
  for (std::size_t t = 0; t < fracture::kBeamTagCount; ++t) {
    std::cout << fmt::format(" {} {}", fracture::kBeamTagNames[t], r.broken_by_tag[t]);
  }
  std::cout << fmt::format("; stretching {}, bending {}\n", r.broken_by_mode[0],
                           r.broken_by_mode[1]);
  if (small.fitted) {
    std::cout << fmt::format(
        "  small fragments (m <= M/40): alpha = {:.3f} [{:.3f}, {:.3f}] ({:.0f} % interval, {} "
        "fragments)\n",
        small.fit.exponent, small.fit.lower, small.fit.upper, 100 * small.fit.confidence,
        small.fit.samples);
  } else {
    std::cout << fmt::format("  small fragments: no fit ({})\n", small.note);
  }
  const auto& l = r.ledger;
  std::cout << fmt::format(
      "  energy (J): impact {:.4g} = kinetic {:.4g} (fragments' centres {:.4g}) + beams {:.4g} + "
      "contacts {:.4g} + dampers {:.4g} + friction/tangential {:.4g} + broken beams {:.4g}; "
      "error {:.2f} %\n",
      l.impact, l.kinetic, l.fragment_kinetic, l.beam_elastic, l.contact_elastic,
      l.normal_dissipated, l.shear_dissipated, l.broken_beams, 100 * l.relative_error());
  std::cout << fmt::format("  snapshot {} (LAMMPS dump: OVITO; colour by fragment or type)\n",
                           dump.string());
}

}  // namespace

void attach_fragment_show(CLI::App& fragment);  // fragment_show.cc

void attach_fragment(CLI::App& app) {
  app.require_subcommand(1);
  auto options = std::make_shared<BuildCommandOptions>();
  CLI::App* build = app.add_subcommand(
      "build", "Build a bonded clinker sample (crystallites, amorphous phase, beams) into HDF5");
  build->add_option("config", options->config_path, "Sample config (TOML)")->required();
  build->add_option("-o,--output", options->output, "Output sample file (.h5)");
  build->add_option("--dump", options->dump, "Also write a LAMMPS text dump (for OVITO)");
  build->add_flag("!--no-xdmf", options->xdmf, "Do not write the ParaView .xmf beside the file");
  add_config_options(*build, options->config);
  build->callback([options] { run_build(*options); });

  auto io = std::make_shared<ImpactCommandOptions>();
  CLI::App* impact = app.add_subcommand(
      "impact", "Shoot a bonded sample at a rigid plane target; fragments, energy ledger");
  impact->add_option("sample", io->sample, "Sample file from `clinker fragment build`")->required();
  impact->add_option("-o,--output", io->output, "Output file (.h5)");
  impact->add_option("--energy", io->energy, "Impact energy 1/2 M v^2, e.g. 1.2mJ");
  impact->add_option("--velocity", io->velocity, "Impact speed instead, e.g. 250m/s");
  impact->add_option("--dt", io->dt, "Time step (default Table A2: 1e-10 s)");
  impact->add_option("--time-limit", io->time_limit, "Longest simulated time (default 2 us)");
  impact->add_option("--quiet-time", io->quiet_time,
                     "Stop once no beam broke for this long after the rebound (default 0.1 us)");
  impact->add_option("--target-modulus", io->target_modulus, "Target E (default steel, 210 GPa)");
  impact->add_option("--target-poisson", io->target_poisson, "Target Poisson ratio (default 0.3)");
  impact->add_option("--friction", io->friction, "Friction coefficient (default Table A2: 1)");
  impact->add_option("--strain-measure", io->strain_measure, "Eq. (1) strain: tensile | literal")
      ->check(CLI::IsMember({"tensile", "literal"}));
  impact
      ->add_option("--rotation-measure", io->rotation_measure,
                   "Eq. (1) angle: bending | bending_and_torsion")
      ->check(CLI::IsMember({"bending", "bending_and_torsion"}));
  impact->add_option("--threads", io->threads, "OpenMP threads (results do not depend on it)");
  impact->add_option("--dump", io->dump, "Snapshot path (default: OUTPUT with .dump)");
  impact->add_option("--checkpoint-every", io->checkpoint_every,
                     "Write a checkpoint every this much simulated time (\"50 ns\") or steps "
                     "(\"500 steps\"); only the latest is kept");
  impact->add_option("--checkpoint", io->checkpoint_file,
                     "Checkpoint file (default: OUTPUT.checkpoint; removed when the run ends)");
  impact->add_option("--restart", io->restart,
                     "Continue the impact from this checkpoint (same sample and options)");
  impact->callback([io] { run_impact_command(*io); });
  attach_fragment_show(app);
}

}  // namespace clinker::cli
