// Cost of the collision ledger, measured side by side in one process: the bed and the chute of
// lib/dem/granular_bench.h, 1 thread, run alternately without and with the ledger (a counting
// consumer; the ledger turns on the per-contact energy terms it needs), from the same start.
//   dem_ledger_bench [particles=20000] [steps=1000] [repeats=3] [nomemory]
// Times are the thread's CPU time of `steps` steps after the set-up step (so a loaded machine's
// waiting is not counted), the two simulations advancing in alternating segments of 10 steps
// (paired_step_cpu); the least of the repeats counts. Prints, per case,
// <case>_step_cpu_s_off=, <case>_step_cpu_s_ledger= and <case>_ledger_cost= (the ledger's share
// of the step with it: (on - off) / on), and each repeat's share. Then (unless `nomemory`) the
// memory against the budget (Simulation::memory_use, which the memory test checks against
// the heap) after `steps` steps with the ledger, 1 thread, and 2 threads with the energy account
// too: <case>_memory_of_budget_<threads>=.
//   dem_ledger_bench digest [particles=2000] [steps=300]
// prints, for bed and chute, with and without split records (max_duration 40 us), 1 and 2
// threads, batched and generic loops, with the ledger alone and with the energy account too: the
// number of records, a digest (FNV-1a) of every record field in stream order, one of the final
// state (x, v, ω) and one of the energy account, last_step_dissipation and live_dissipation
// (each step). Two builds that print
// the same lines stream the same records and reach the same state, bit for bit.
//   dem_ledger_bench profile <bed|chute> <off|on|energy> [particles=10000] [steps=300]
// runs one case only (for perf record): without the ledger, with it, or with the energy account
// alone.
//   dem_ledger_bench pair <bed|chute> <a> <b> [particles=10000] [steps=300] [repeats=3]
// compares two modes (off, energy, ledger, both; for the chute also skin=<m>, ledger off with
// that Verlet skin) as the default run compares off and ledger.
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "dem/granular_bench.h"
#include "paired_cpu.h"

namespace {

using clinker::bench::thread_cpu_seconds;

struct Variant {
  double skin = 0;  // chute only; 0: the default
  bool track_energy = false;
  bool batched = true;
  double max_duration = std::numeric_limits<double>::infinity();
  clinker::dem::LedgerConsumer consumer;
};

std::unique_ptr<clinker::dem::Simulation> make(bool chute, bool ledger, int particles, int threads,
                                               const Variant& v) {
  using namespace clinker::dem;
  auto fill = [&](auto& spec) {  // the fields the bed and chute specs share
    spec.particles = particles;
    spec.ledger = ledger;
    spec.track_energy = v.track_energy;
    spec.threads = threads;
    spec.batched_kernels = v.batched;
    spec.ledger_max_duration = v.max_duration;
    spec.ledger_consumer = v.consumer;
  };
  if (chute) {
    GranularChuteSpec spec;
    fill(spec);
    spec.skin = v.skin;
    return make_granular_chute(spec);
  }
  GranularBedSpec spec;
  fill(spec);
  return make_granular_bed(spec);
}

std::unique_ptr<clinker::dem::Simulation> make(bool chute, bool ledger, int particles,
                                               int threads = 1) {
  Variant v;
  v.track_energy = ledger && threads > 1;
  return make(chute, ledger, particles, threads, v);
}

// FNV-1a over the bytes of scalars (never of padded structs).
struct Digest {
  uint64_t h = 1469598103934665603ull;
  template <class T>
  void add(T value) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    for (unsigned char c : b) h = (h ^ c) * 1099511628211ull;
  }
  void add(clinker::dem::Vec3 v) {
    add(v.x);
    add(v.y);
    add(v.z);
  }
};

int digest(int particles, int steps) {
  using namespace clinker::dem;
  for (const bool chute : {false, true}) {
    for (const bool split : {false, true}) {
      for (const bool energy : {false, true}) {
        for (const int threads : {1, 2}) {
          for (const bool batched : {true, false}) {
            Digest records;
            int64_t count = 0;
            Variant v;
            v.track_energy = energy;
            v.batched = batched;
            if (split) v.max_duration = 40e-6;
            v.consumer = [&](std::span<const CollisionRecord> rs) {
              for (const CollisionRecord& r : rs) {
                ++count;
                records.add(r.id_a);
                records.add(r.id_b);
                records.add(r.group_a);
                records.add(r.group_b);
                records.add(r.start_time);
                records.add(r.end_time);
                records.add(r.max_overlap);
                records.add(r.impact_normal_speed);
                records.add(r.impact_tangential_speed);
                records.add(r.normal_dissipated);
                records.add(r.shear_dissipated);
                records.add(uint8_t(r.continued));
              }
            };
            auto sim = make(chute, true, particles, threads, v);
            Digest state, account;
            for (int k = 0; k < steps; ++k) {
              sim->step();
              account.add(sim->last_step_dissipation());
              account.add(sim->live_dissipation());
            }
            const Particles& p = sim->particles();
            for (std::size_t i = 0; i < p.size(); ++i) {
              state.add(p.id[i]);
              state.add(p.position[i]);
              state.add(p.velocity[i]);
              state.add(p.angular_velocity[i]);
            }
            const EnergyAccount& a = sim->energy();
            for (double x : {a.kinetic, a.elastic, a.normal_dissipated, a.shear_dissipated,
                             a.gravity_work, a.wall_work})
              account.add(x);
            fmt::print(
                "{} split={} energy={} threads={} batched={}: records={} records_digest={:016x} "
                "state_digest={:016x} account_digest={:016x}\n",
                chute ? "chute" : "bed", int(split), int(energy), threads, int(batched), count,
                records.h, state.h, account.h);
          }
        }
      }
    }
  }
  return 0;
}

double step_cpu(bool chute, bool ledger, int particles, int steps, bool energy_only = false) {
  Variant v;
  v.track_energy = energy_only;
  auto sim = make(chute, ledger, particles, 1, v);
  sim->run(1);  // set-up: the first list build and force evaluation
  const double start = thread_cpu_seconds();
  sim->run(steps);
  return (thread_cpu_seconds() - start) / steps;
}

// Two simulations of one case from the same start (`a` and `b`: "off", "energy" for the energy
// account alone, "ledger", "both") advance in alternating segments of 10 steps, each segment timed
// by the thread's CPU clock, so that a change of the machine's load hits both alike; which one
// goes first alternates too. Returns their CPU seconds per step.
std::unique_ptr<clinker::dem::Simulation> make_mode(bool chute, const std::string& mode,
                                                    int particles) {
  Variant v;
  v.track_energy = mode == "energy" || mode == "both";
  if (mode.rfind("skin=", 0) == 0) v.skin = std::atof(mode.c_str() + 5);
  return make(chute, mode == "ledger" || mode == "both", particles, 1, v);
}

std::pair<double, double> paired_step_cpu(bool chute, const std::string& a, const std::string& b,
                                          int particles, int steps) {
  auto sa = make_mode(chute, a, particles);
  auto sb = make_mode(chute, b, particles);
  sa->run(1);  // set-up: the first list build and force evaluation
  sb->run(1);
  return clinker::bench::paired_step_cpu(*sa, *sb, steps);
}

// Prints <name>_step_cpu_s_<a>=, <name>_step_cpu_s_<b>= (least of the repeats), <name>_<label>=
// (b's extra share of its step, from those) and each repeat's share.
void compare(bool chute, const std::string& a, const std::string& b, const std::string& label,
             int particles, int steps, int repeats) {
  double least_a = std::numeric_limits<double>::infinity(), least_b = least_a;
  std::string each;
  for (int r = 0; r < repeats; ++r) {
    const auto [ta, tb] = paired_step_cpu(chute, a, b, particles, steps);
    least_a = std::min(least_a, ta);
    least_b = std::min(least_b, tb);
    each += fmt::format("{}{:.3f}", r ? "," : "", (tb - ta) / tb);
  }
  const char* name = chute ? "chute" : "bed";
  fmt::print("{}_step_cpu_s_{}={:.4e}\n{}_step_cpu_s_{}={:.4e}\n{}_{}={:.3f}\n", name, a, least_a,
             name, b, least_b, name, label, (least_b - least_a) / least_b);
  fmt::print("{}_{}_each_repeat={}\n", name, label, each);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "digest") {
    return digest(argc > 2 ? std::atoi(argv[2]) : 2000, argc > 3 ? std::atoi(argv[3]) : 300);
  }
  if (argc > 4 && std::string(argv[1]) == "pair") {
    compare(std::string(argv[2]) == "chute", argv[3], argv[4], "extra",
            argc > 5 ? std::atoi(argv[5]) : 10000, argc > 6 ? std::atoi(argv[6]) : 300,
            argc > 7 ? std::atoi(argv[7]) : 3);
    return 0;
  }
  if (argc > 3 && std::string(argv[1]) == "profile") {
    const bool chute = std::string(argv[2]) == "chute";
    const bool ledger = std::string(argv[3]) == "on";
    const bool energy = std::string(argv[3]) == "energy";
    const int particles = argc > 4 ? std::atoi(argv[4]) : 10000;
    const int steps = argc > 5 ? std::atoi(argv[5]) : 300;
    fmt::print("step_cpu_s={:.4e}\n", step_cpu(chute, ledger, particles, steps, energy));
    return 0;
  }
  const int particles = argc > 1 ? std::atoi(argv[1]) : 20000;
  const int steps = argc > 2 ? std::atoi(argv[2]) : 1000;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 3;
  if (particles < 1 || steps < 1 || repeats < 1) {
    fmt::print(stderr, "usage: dem_ledger_bench [particles >= 1] [steps >= 1] [repeats >= 1]\n");
    return 1;
  }
  for (const bool chute : {false, true}) {
    compare(chute, "off", "ledger", "ledger_cost", particles, steps, repeats);
  }
  if (argc > 4 && std::string(argv[4]) == "nomemory") return 0;
  for (const bool chute : {false, true}) {
    for (const int threads : {1, 2}) {
      auto sim = make(chute, true, particles, threads);
      sim->run(steps);
      const double budget =
          400.0 * double(sim->particles().size()) + 128.0 * double(sim->neighbors().n_touching());
      fmt::print("{}_memory_of_budget_{}={:.3f}\n", chute ? "chute" : "bed", threads,
                 double(sim->memory_use().total()) / budget);
    }
  }
  return 0;
}
