// The mill DEM benchmark of issue 7: `bench_mill config.toml [options]`.
//
//   bench_mill data/mills/cement_chamber1.toml             chamber-1 slice (3571 balls)
//   bench_mill data/mills/p6_clinker.toml --set clinker.diameter_min=1.6mm ...
//
// The run goes through the production loop (mill::run_mill: ledger, spectrum binning, wall power
// every step, the dissipation from the ledger) twice on one model: first an untimed settling window
// (the charge starts on a lattice / at random and falls), then the timed window. The issue's
// figures (20 revolutions of a drum, 0.5 s of planetary mill time) are extrapolated from the timed
// window's rate: projected = target steps × particles / rate. The last line is
// `particle_steps_per_s=<value>` (wall clock); `particle_steps_per_cpu_s` is per CPU second of all
// threads, and the `_cpu_s` projections divide CPU time by the threads (a lower bound on the wall
// time with a free core per thread).
//
// Options: --settle S (seconds of mill time before timing; default 0.5 of a revolution),
//          --window S (seconds of mill time timed; default 0.05 of a revolution),
//          --threads N, --set key=value (repeatable, as `clinker mill run --set`),
//          --save-state FILE (write the settled state as a DEM checkpoint before timing),
//          --load-state FILE (start the timed window from such a checkpoint instead of
//          settling; the same config and --set values, so that paired runs of two builds start
//          from one settled charge).
//
// Measured (2026-12-14, 1 thread, load 5-7 on the 2-core machine; docs/mill-studies.md):
// chamber 1 settled 2 s, window 0.05 s: 1.38e7 particle-steps per CPU s (1.15x main's, bitwise
// the same), 20 revolutions projected at 26 min on one core, >= 12.8 min on two: not <= 10 min.
// Chamber 2 settled 0.6 s, window 0.01 s: 4.8e6 per CPU s (1.05x main's).
// Since the linear law's batched pair loop (2026-12-25, docs/mill-studies.md, "The linear law's
// batched loop"): chamber 1, 1 thread, 1.41x the generic loop's rate; 2 threads, the benchmark's
// step and skin, 1.18-1.20x (2.1e7); chamber 2, 2 threads, 1.53-1.62x (1.5e7); digests equal.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "core/config.h"
#include "mill/mill_config.h"
#include "mill/mill_model.h"
#include "mill/mill_run.h"

namespace {

using namespace clinker;

// CPU time of the whole process (all threads), s: on a shared machine the wall-clock rate says
// more about the other jobs than about this code.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// FNV-1a over the charge's state in id order (positions, velocities, spins, forces), and over
// the windows' powers: equal digests mean bitwise equal runs (for comparing builds and threads).
uint64_t state_digest(const dem::Simulation& sim, const std::vector<double>& extra) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* data, std::size_t bytes) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k) h = (h ^ b[k]) * 1099511628211ull;
  };
  const dem::Particles& p = sim.particles();
  for (int64_t id = 0; id < static_cast<int64_t>(p.size()); ++id) {
    const int64_t i = sim.index_of(id);
    if (i < 0) continue;
    mix(&p.position[i], sizeof(dem::Vec3));
    mix(&p.velocity[i], sizeof(dem::Vec3));
    mix(&p.angular_velocity[i], sizeof(dem::Vec3));
    mix(&p.force[i], sizeof(dem::Vec3));
  }
  mix(extra.data(), extra.size() * sizeof(double));
  return h;
}

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "bench_mill: " << why
            << "\nusage: bench_mill config.toml [--settle S] [--window S] [--threads N] "
               "[--set key=value]...\n";
  std::exit(2);
}

int run(int argc, char** argv) {
  std::string path;
  double settle = -1, window = -1;
  int threads = 0;
  std::vector<std::string> sets;
  std::string save_state, load_state;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&]() -> std::string {
      if (a + 1 >= argc) usage(arg + " needs a value");
      return argv[++a];
    };
    if (arg == "--settle") {
      settle = std::stod(value());
    } else if (arg == "--window") {
      window = std::stod(value());
    } else if (arg == "--threads") {
      threads = std::stoi(value());
    } else if (arg == "--save-state") {
      save_state = value();
    } else if (arg == "--load-state") {
      load_state = value();
    } else if (arg == "--set") {
      sets.push_back(value());
    } else if (!arg.empty() && arg[0] == '-') {
      usage("unknown option " + arg);
    } else if (path.empty()) {
      path = arg;
    } else {
      usage("one config file only");
    }
  }
  if (path.empty()) usage("no config file");

  auto doc = config::Document::from_file(path);
  for (const auto& s : sets) doc.apply_override(s);
  mill::MillConfig c =
      mill::read_mill_config(doc.root(), std::filesystem::path(path).parent_path());
  doc.finish();
  if (threads > 0) c.run.threads = threads;

  mill::MillModel model = mill::build_mill(c);
  dem::Simulation& sim = *model.simulation;
  const double dt = sim.options().dt;
  const double rev = model.revolution_period;
  if (settle < 0) settle = 0.5 * rev;
  if (window < 0) window = 0.05 * rev;
  const auto n = static_cast<double>(sim.particles().size());

  // Both windows are "sampling" windows of run_mill (no warm-up revolutions): the same per-step
  // work as a production run's sampling (ledger to spectrum, wall power, dissipation).
  spdlog::set_level(spdlog::level::err);  // run_mill warns that 0 warm-up revolutions are unsteady
  mill::RunParameters r = c.run;
  r.warmup_revolutions_min = r.warmup_revolutions_max = 0;
  r.sample_time = settle;
  mill::MillRunResult a;
  if (load_state.empty()) {
    a = mill::run_mill(model, r);
  } else {
    sim.read_checkpoint(load_state);
    a.steps = sim.step_count();
    settle = sim.time();
  }
  if (!save_state.empty()) sim.write_checkpoint(save_state);
  r.sample_time = window;
  const int64_t builds_before = sim.statistics().list_builds;
  const double cpu_start = cpu_seconds();
  const mill::MillRunResult b = mill::run_mill(model, r);
  const double cpu = cpu_seconds() - cpu_start;
  const int64_t builds = sim.statistics().list_builds - builds_before;
  const int64_t window_steps = b.steps - a.steps;
  const double rate = b.particle_steps_per_second;

  const double steps_per_rev = std::ceil(rev / dt);
  std::cout << fmt::format("config={} kind={} particles={} balls={} clinker={} threads={}\n", path,
                           model.kind, n, model.balls, model.clinker_particles, c.run.threads);
  std::cout << fmt::format("dt={:.4g} s steps_per_revolution={:.0f} revolution={:.4g} s\n", dt,
                           steps_per_rev, rev);
  std::cout << fmt::format(
      "settle={:.4g} s ({} steps, untimed) window={:.4g} s ({} steps, {} list builds)\n", settle,
      a.steps, window, window_steps, builds);
  std::cout << fmt::format("window_seconds={:.4g} window_cpu_seconds={:.4g}\n", b.wall_seconds,
                           cpu);
  std::cout << fmt::format("contacts_at_end={} collisions_in_window={}\n",
                           sim.neighbors().n_touching(), b.collisions);
  // Per CPU second (all threads summed): what the code costs, whatever else shares the cores.
  const double cpu_rate = static_cast<double>(window_steps) * n / cpu;
  std::cout << fmt::format("particle_steps_per_cpu_s={:.6g}\n", cpu_rate);
  std::cout << fmt::format("window_power={:.4g} W window_dissipation={:.4g} W\n", b.power_mean,
                           b.dissipation_mean);
  if (model.kind == "drum") {
    // The issue: a chamber-1 slice of >= 2,000 balls for 20 revolutions, <= 10 min on 2 cores.
    const double target = 20 * steps_per_rev * n;
    std::cout << fmt::format("projected_20_revolutions_s={:.4g} ({:.3g} min; target 600 s)\n",
                             target / rate, target / rate / 60);
    std::cout << fmt::format("projected_20_revolutions_cpu_s={:.4g} (/ {} threads = {:.3g} min)\n",
                             target / cpu_rate, c.run.threads,
                             target / cpu_rate / c.run.threads / 60);
  } else {
    // The issue: P6 with clinker (>= 5,000 particles) for 0.5 s of mill time, <= 15 min.
    const double target = std::ceil(0.5 / dt) * n;
    std::cout << fmt::format("projected_0.5s_mill_time_s={:.4g} ({:.3g} min; target 900 s)\n",
                             target / rate, target / rate / 60);
    std::cout << fmt::format("projected_0.5s_mill_time_cpu_s={:.4g} (/ {} threads = {:.3g} min)\n",
                             target / cpu_rate, c.run.threads,
                             target / cpu_rate / c.run.threads / 60);
  }
  std::vector<double> figures = {a.power_mean,
                                 a.dissipation_mean,
                                 b.power_mean,
                                 b.dissipation_mean,
                                 b.max_overlap_ratio,
                                 static_cast<double>(b.collisions),
                                 b.spectrum.total_power(mill::Mode::kTotal),
                                 b.spectrum.total_power(mill::Mode::kImpact)};
  std::cout << fmt::format("state_digest={:016x}\n", state_digest(sim, figures));
  // The same without the settling window's figures: equal for a run that settled and one that
  // loaded the settled state (--save-state / --load-state).
  figures.erase(figures.begin(), figures.begin() + 2);
  std::cout << fmt::format("window_digest={:016x}\n", state_digest(sim, figures));
  // The charge's state alone: equal for builds that book the dissipation in another order.
  std::cout << fmt::format("trajectory_digest={:016x}\n", state_digest(sim, {}));
  std::cout << fmt::format("particle_steps_per_s={:.6g}\n", rate);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_mill: " << e.what() << "\n";
    return 1;
  }
}
