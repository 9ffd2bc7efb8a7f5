#include "mill/mill_run.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/progress.h"
#include "mill/mill_checkpoint.h"
#include "mill/snapshots.h"

namespace clinker::mill {
namespace {

PairKind pair_kind(int group_a, int group_b) {
  const bool wall = group_a < 0 || group_b < 0;
  const int g = std::max(group_a, group_b);  // the particle's group for a wall contact
  if (wall) return g == kBallGroup ? PairKind::kBallWall : PairKind::kClinkerWall;
  if (group_a == kBallGroup && group_b == kBallGroup) return PairKind::kBallBall;
  if (group_a == kClinkerGroup && group_b == kClinkerGroup) return PairKind::kClinkerClinker;
  return PairKind::kBallClinker;
}

// The ball charge of a drum, for its shape: clinker, when there is any, rides in its voids.
ChargeFrame ball_frame(const dem::Particles& p) {
  ChargeFrame frame;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.group[i] != kBallGroup) continue;
    frame.position.push_back(p.position[i]);
    frame.velocity.push_back(p.velocity[i]);
    frame.radius.push_back(p.radius[i]);
    frame.mass.push_back(p.mass[i]);
  }
  return frame;
}

// The last checkpoint whose state was checked finite (step < 0: none yet).
struct GoodCheckpoint {
  std::filesystem::path path;
  int64_t step = -1;
};

// Why a run stopped with a state that is no longer finite, and what to try (DivergedError).
std::string divergence_message(const dem::Simulation& sim, const std::vector<std::size_t>& bad,
                               const RunLoopState& loop, const MillRunResult& result,
                               double time_step_fraction, const GoodCheckpoint& good) {
  std::string what;
  if (!bad.empty()) {
    // The ones named are those with the smallest ids (the engine's order is spatial).
    const auto& p = sim.particles();
    std::vector<std::size_t> named = bad;
    std::sort(named.begin(), named.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });
    named.resize(std::min<std::size_t>(named.size(), 3));
    std::vector<std::string> each;
    for (std::size_t i : named) {
      each.push_back(
          fmt::format("id {} ({}, diameter {:.4g} mm, position ({:.4g}, {:.4g}, "
                      "{:.4g}) m, velocity ({:.4g}, {:.4g}, {:.4g}) m/s)",
                      p.id[i], p.group[i] == kBallGroup ? "ball" : "clinker", 2e3 * p.radius[i],
                      p.position[i].x, p.position[i].y, p.position[i].z, p.velocity[i].x,
                      p.velocity[i].y, p.velocity[i].z));
    }
    what = fmt::format("{} of {} particles are not finite, among them {}", bad.size(), p.size(),
                       fmt::join(each, "; "));
  } else {
    what = fmt::format(
        "every particle is finite, but the walls' work on the charge is {} J and the contacts' "
        "dissipation {} J",
        loop.work, loop.dissipated);
  }
  const auto& by_kind = result.max_overlap_ratio_by_kind;
  const auto worst = std::max_element(by_kind.begin(), by_kind.end()) - by_kind.begin();
  std::string message = fmt::format(
      "mill run: the state is no longer finite at step {} ({:.6g} s of mill time; it is checked "
      "every 1000 steps): {}. The largest overlap until then: {:.3g} % of a radius ({}). A "
      "common cause is a contact stiffer than the time step resolves: try a lower "
      "run.time_step_fraction (now {}, dt = {:.3g} s). No spectrum file was written.",
      sim.step_count(), sim.time(), what, 100 * result.max_overlap_ratio,
      name(static_cast<PairKind>(worst)), time_step_fraction, sim.options().dt);
  if (good.step >= 0) {
    message += fmt::format(" The checkpoint {} (step {}) holds the last state checked finite.",
                           good.path.string(), good.step);
  }
  return message;
}

}  // namespace

MillRunResult run_mill(MillModel& model, const RunParameters& run,
                       const SnapshotOptions& snapshot_options,
                       const dem::CheckpointSchedule& checkpoint) {
  dem::Simulation& sim = *model.simulation;
  MillRunResult result;
  result.dt = sim.options().dt;
  SpectrumAccumulator spectrum(run.energy_min, run.energy_max, run.bins_per_decade);
  // The loop's own state, kept in checkpoints (section "mill.run", mill_checkpoint.cc) with the
  // spectrum so far, so that a restart continues at the step where the checkpoint was taken.
  RunLoopState loop;

  // The ledger streams ended contacts; each becomes one set of energies in the spectrum. A
  // contact longer than the ledger's maximum duration arrives in pieces: only the first piece
  // carries an impact, so pairs whose last piece said `continued` are remembered.
  const auto& particles = sim.particles();
  ContinuingPairs continuing;
  auto consumer = [&](std::span<const dem::CollisionRecord> records) {
    for (const auto& r : records) {
      if (loop.sampling) loop.dissipated += r.normal_dissipated + r.shear_dissipated;
      const int64_t ia = sim.index_of(r.id_a);
      const bool wall = r.id_b < 0;
      const int64_t ib = wall ? -1 : sim.index_of(r.id_b);
      if (ia < 0 || (!wall && ib < 0)) continue;
      const double ma = particles.mass[ia];
      const double m_eff = wall ? ma : ma * particles.mass[ib] / (ma + particles.mass[ib]);
      const double r_min =
          wall ? particles.radius[ia] : std::min(particles.radius[ia], particles.radius[ib]);
      const PairKind kind = pair_kind(r.group_a, r.group_b);
      const double overlap_ratio = r.max_overlap / r_min;
      result.max_overlap_ratio = std::max(result.max_overlap_ratio, overlap_ratio);
      double& kind_overlap = result.max_overlap_ratio_by_kind[static_cast<int>(kind)];
      kind_overlap = std::max(kind_overlap, overlap_ratio);
      const auto key = std::make_pair(r.id_a, r.id_b);
      const bool first_piece = continuing.erase(key) == 0;
      if (r.continued) continuing.insert(key);
      if (!loop.sampling) continue;
      CollisionEnergies e;
      e.kind = kind;
      e.normal = r.normal_dissipated;
      e.shear = r.shear_dissipated;
      e.impact = first_piece ? 0.5 * m_eff * r.impact_normal_speed * r.impact_normal_speed : 0;
      spectrum.add(e);
      ++result.collisions;
    }
  };
  *model.ledger_sink = consumer;

  const double dt = result.dt;
  const auto steps_per_rev = static_cast<int64_t>(std::ceil(model.revolution_period / dt));
  const int64_t warmup_max = static_cast<int64_t>(std::ceil(run.warmup_revolutions_max));
  const double sample_duration =
      run.sample_time > 0 ? run.sample_time : run.sample_revolutions * model.revolution_period;
  const auto sample_steps = static_cast<int64_t>(std::ceil(sample_duration / dt));
  // The run's steps with a warm-up of `revolutions`: at first the whole allowance, then, once the
  // warm-up is steady, the revolutions it took.
  const auto run_steps = [&](int64_t revolutions) {
    return static_cast<std::size_t>(revolutions * steps_per_rev + sample_steps);
  };
  Progress progress("mill", run_steps(warmup_max));
  const auto start = std::chrono::steady_clock::now();

  auto wall_power = [&] { return model.wall_power(); };

  std::optional<SnapshotWriter> snapshots;
  int64_t snapshot_every = 0;
  if (!snapshot_options.directory.empty()) {
    snapshot_every = std::max<int64_t>(
        1, std::llround(static_cast<double>(steps_per_rev) / snapshot_options.per_revolution));
  }
  // The charge's shape while sampling (drums), each frame into the run's series; a frame with no
  // shape Morrell's model describes (a centrifuging drum) is counted and said once at the end.
  const int64_t shape_every = std::max<int64_t>(
      1, std::llround(static_cast<double>(steps_per_rev) / kShapeFramesPerRevolution));
  auto measure_shape = [&] {
    try {
      result.charge_shape.add(measure_charge_shape(ball_frame(particles), *model.charge_shape));
    } catch (const ConfigError& e) {
      result.charge_shape.skip(e.what());
    }
  };
  sim.add_checkpoint_state(
      make_run_checkpoint_state(loop, result, spectrum, continuing, snapshots));
  struct Unregister {  // the state refers to this function's locals
    dem::Simulation& sim;
    ~Unregister() { sim.remove_checkpoint_state(kRunCheckpointName); }
  } unregister{sim};
  sim.set_checkpoint_identity(checkpoint.identity);
  if (!checkpoint.restart.empty()) {
    sim.read_checkpoint(checkpoint.restart);
    if (loop.sampling && !snapshot_options.directory.empty()) {
      snapshots.emplace(snapshot_options.directory);
      snapshots->resume(loop.snapshot_times);
    }
    spdlog::info("mill: restarted from {} at step {} ({:.4g} s of mill time)",
                 checkpoint.restart.string(), sim.step_count(), sim.time());
    if (loop.sampling) {  // the warm-up's length is known now
      progress.set_total(run_steps(loop.revolution));
    }
    progress.resume(static_cast<std::size_t>(sim.step_count()));
  }
  const int64_t first_step = sim.step_count();
  if (!checkpoint.restart.empty()) result.restarted_from_step = first_step;
  // One step of the run, then a checkpoint when one is due.
  auto step = [&] {
    sim.step();
    ++loop.step;
  };
  // A NaN or an infinity never goes away again: a run of hours would finish with NaN powers.
  // So the state is checked every 1000 steps and before each checkpoint (a checkpoint then
  // never holds a bad state); the check reads each particle once, a fraction of one step.
  // A restart's checkpoint is the last good state until this run writes one.
  GoodCheckpoint good{checkpoint.restart, checkpoint.restart.empty() ? -1 : first_step};
  auto check_finite = [&] {
    const std::vector<std::size_t> bad = particles.non_finite();
    if (bad.empty() && std::isfinite(loop.work) && std::isfinite(loop.dissipated)) return;
    throw DivergedError(divergence_message(sim, bad, loop, result, run.time_step_fraction, good));
  };
  auto maybe_checkpoint = [&] {
    if (!checkpoint.due(sim.step_count())) return;
    check_finite();
    sim.write_checkpoint(checkpoint.path);
    good = {checkpoint.path, sim.step_count()};
    if (checkpoint.written) checkpoint.written(checkpoint.path);
  };

  // Warm-up, one revolution at a time.
  for (; !loop.sampling && loop.revolution < warmup_max;) {
    while (loop.step < steps_per_rev) {
      step();
      loop.work += wall_power() * dt;
      // A revolution of a large drum takes many minutes: report within it, not only after.
      if (loop.step % 1000 == 0) {
        check_finite();
        progress.advance(1000);
      }
      if (loop.step < steps_per_rev) maybe_checkpoint();
    }
    progress.advance(static_cast<std::size_t>(steps_per_rev % 1000));
    result.revolution_power.push_back(loop.work / (static_cast<double>(steps_per_rev) * dt));
    ++loop.revolution;
    loop.step = 0;
    loop.work = 0;
    const std::size_t n = result.revolution_power.size();
    bool done = loop.revolution >= warmup_max;
    const double b = result.revolution_power[n - 1];
    // A drum's revolution takes minutes to an hour: its power goes to the log as it ends, and
    // with it how far it is from the one before (the steady test).
    progress.clear();
    if (n >= 2) {
      const double a = result.revolution_power[n - 2];
      spdlog::info(
          "mill: warm-up revolution {} of at most {}: {:.4g} W ({:+.2f} % from the one "
          "before; steady within {:.3g} %)",
          n, warmup_max, b, 100 * (b - a) / std::abs(b), 100 * run.power_tolerance);
      if (static_cast<double>(n) >= run.warmup_revolutions_min &&
          std::abs(b - a) <= run.power_tolerance * std::abs(b)) {
        result.steady = true;
        done = true;
        spdlog::info("mill: steady after {} warm-up revolutions; sampling {:.4g} s", n,
                     sample_duration);
        progress.set_total(run_steps(static_cast<int64_t>(n)));
      }
    } else {
      spdlog::info("mill: warm-up revolution {} of at most {}: {:.4g} W", n, warmup_max, b);
    }
    if (done) break;
    maybe_checkpoint();
  }
  if (!loop.sampling) {
    result.warmup_time = sim.time();
    if (!result.steady) {
      spdlog::warn(
          "mill: power not steady within {} warm-up revolutions (tolerance {:.1f} %); "
          "sampling anyway",
          warmup_max, 100 * run.power_tolerance);
    }
    // Sampling.
    loop.sampling = true;
    loop.step = 0;
    loop.work = 0;
    // The sample's dissipation: its records' totals, plus the lives of the contacts in force at
    // its end, minus those at its start (the part of their lives before the sample).
    loop.dissipated = -model.live_dissipation();
    if (!snapshot_options.directory.empty()) {
      snapshots.emplace(snapshot_options.directory);
      snapshots->write(sim);
    }
    maybe_checkpoint();
  }
  // Sampled revolution k ends at step ceil(k T/dt), the same rounding as the sample's own
  // ceil(n T/dt): n sampled revolutions end with the sample (steps of ceil(T/dt) each would
  // overrun it, and the last revolution would never be recorded).
  const auto revolution_end = [&](int64_t k) {
    return static_cast<int64_t>(std::ceil(static_cast<double>(k) * model.revolution_period / dt));
  };
  int64_t next_revolution = 1;  // restarted: the first not yet ended
  while (revolution_end(next_revolution) <= loop.step) ++next_revolution;
  int64_t next_end = revolution_end(next_revolution);
  while (loop.step < sample_steps) {
    step();
    const int64_t s = loop.step - 1;
    const double p = wall_power() * dt;
    loop.work += p;
    loop.revolution_work += p;
    if (s + 1 == next_end) {
      const int64_t steps = next_end - revolution_end(next_revolution - 1);
      result.revolution_power.push_back(loop.revolution_work / (static_cast<double>(steps) * dt));
      progress.clear();
      spdlog::info("mill: sampled revolution {}: {:.4g} W", next_revolution,
                   result.revolution_power.back());
      loop.revolution_work = 0;
      next_end = revolution_end(++next_revolution);
    }
    if (snapshots && (s + 1) % snapshot_every == 0) snapshots->write(sim);
    if (model.charge_shape && (s + 1) % shape_every == 0) measure_shape();
    if ((s + 1) % 1000 == 0) {
      check_finite();
      progress.advance(1000);
    }
    if (loop.step < sample_steps) maybe_checkpoint();
  }
  progress.advance(static_cast<std::size_t>(sample_steps % 1000));  // the sample's last steps
  check_finite();
  if (model.charge_shape) {
    ChargeShapeSeries& shape = result.charge_shape;
    if (shape.frames() + shape.skipped() == 0) measure_shape();  // a sample shorter than a frame
    if (shape.skipped() > 0) {
      spdlog::warn("mill: {} of {} charge-shape frames have no shape and are left out: {}",
                   shape.skipped(), shape.frames() + shape.skipped(), shape.last_skip_reason());
    }
  }
  const double work = loop.work, dissipated = loop.dissipated + model.live_dissipation();
  if (snapshots) {
    snapshots->finish();
    result.snapshot_frames = snapshots->frames();
  }
  progress.finish();
  result.sample_time = static_cast<double>(sample_steps) * dt;
  result.power_mean = work / result.sample_time;
  result.dissipation_mean = dissipated / result.sample_time;
  result.spectrum = spectrum.finish(result.sample_time, model.ball_mass);
  result.steps = sim.step_count();
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.particle_steps_per_second = static_cast<double>(result.steps - first_step) *
                                     static_cast<double>(sim.particles().size()) /
                                     result.wall_seconds;
  return result;
}

}  // namespace clinker::mill
