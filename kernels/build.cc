#include "kernels/build.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/error.h"
#include "core/mpi_session.h"
#include "core/output_path.h"
#include "core/progress.h"
#include "kernels/case_run.h"
#include "kernels/kernel_file.h"

namespace clinker::kernels {
namespace {

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text_atomic(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::path tmp = p;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw FileError(fmt::format("{}: cannot write", tmp.string()));
  }
  std::filesystem::rename(tmp, p);
}

std::size_t count_case_files(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("case_") && name.ends_with(".h5")) ++n;
  }
  return n;
}

// Rank 0: the case directory for this campaign, or the reason it cannot be used.
void prepare_directory(const BuildRequest& q, const Campaign& c, const std::filesystem::path& dir) {
  const std::filesystem::path stamp = dir / "campaign.toml";
  std::filesystem::create_directories(dir);
  const std::size_t existing = count_case_files(dir);
  if (std::filesystem::exists(stamp)) {
    const std::string old = read_text(stamp);
    const bool same = old == c.resolved_toml;
    if (q.resume && !same) {
      throw ConfigError(fmt::format(
          "clinker kernels build --resume: the config differs from the one of the interrupted "
          "campaign in {} (hash {:016x} now, {:016x} then); resume with the same config, or "
          "start again with --fresh",
          dir.string(), c.hash, fnv1a(old)));
    }
    if (!q.resume && !q.fresh && existing > 0) {
      throw ConfigError(fmt::format(
          "clinker kernels build: {} holds {} finished case(s) of an earlier run; pass --resume "
          "to continue it or --fresh to discard them",
          dir.string(), existing));
    }
  } else if (q.resume && existing > 0) {
    throw ConfigError(fmt::format(
        "clinker kernels build --resume: {} has cases but no campaign.toml; cannot tell which "
        "config they belong to (use --fresh)",
        dir.string()));
  }
  if (q.fresh) {
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name.starts_with("case_")) std::filesystem::remove(e.path());
    }
  }
  write_text_atomic(stamp, c.resolved_toml);
}

void print_summary(const Campaign& c, const std::vector<ModeResult>& modes,
                   const std::filesystem::path& out) {
  std::cout << fmt::format("kernel {}: {} mode(s), {} sizes x {} energies x {} replicas\n",
                           out.string(), modes.size(), c.sizes.size(), c.energies.size(),
                           c.replicas);
  for (const auto& m : modes) {
    const auto& t = m.tables;
    std::cout << fmt::format("  {}: P by size (rows) and energy (columns)\n", mode_name(t.mode));
    for (std::size_t d = 0; d < t.sizes; ++d) {
      std::cout << fmt::format("    {:>7.1f} um:", c.sizes[d] * 1e6);
      for (std::size_t e = 0; e < t.energies; ++e) {
        std::cout << fmt::format(" {:.2f}", t.probability[t.point(d, e)]);
      }
      std::cout << '\n';
    }
    if (!t.case_dt.empty()) {
      const auto [lo, hi] = std::minmax_element(t.case_dt.begin(), t.case_dt.end());
      const LoadingOptions& l = c.loading(t.mode);
      std::cout << fmt::format(
          "    time step {}\n",
          l.dt_auto ? fmt::format("{:.4g} to {:.4g} s (dt = \"auto\": {} of the smallest period)",
                                  *lo, *hi, l.dt_fraction)
                    : fmt::format("{:.4g} s (fixed)", *lo));
    }
    for (const PowerLawCsn* pl : {&m.fits.power_law, &m.fits.power_law_all}) {
      const std::string what =
          pl == &m.fits.power_law ? "clusters >= 2 elements" : "all small fragments";
      if (pl->converged) {
        std::cout << fmt::format(
            "    small-fragment alpha, {}: {:.3f} [{:.3f}, {:.3f}] (k_min {})\n", what,
            pl->exponent, pl->lower, pl->upper, pl->x_min);
      } else {
        std::cout << fmt::format("    small-fragment power law, {}: {}\n", what, pl->message);
      }
    }
  }
}

}  // namespace

void build_kernels(const BuildRequest& q) {
  auto doc = config::Document::from_file(q.config);
  for (const auto& o : q.overrides) doc.apply_override(o);
  const Campaign campaign = read_campaign(doc);
  if (q.print_config) {
    std::cout << campaign.resolved_toml << '\n';
    return;
  }
  if (q.output.empty()) throw ConfigError("clinker kernels build: -o OUTPUT is required");
  if (q.resume && q.fresh)
    throw ConfigError("clinker kernels build: --resume or --fresh, not both");
  if (q.threads < 1) throw ConfigError("clinker kernels build: --threads must be >= 1");
  check_output_directory(q.output);
  const std::filesystem::path out = std::filesystem::absolute(q.output);
  std::filesystem::path dir = out;
  dir += ".cases";

  MpiSession mpi;
  std::string failure;
  if (mpi.rank() == 0) {
    try {
      prepare_directory(q, campaign, dir);
    } catch (const std::exception& e) {
      failure = e.what();
    }
  }
  if (mpi.broadcast(failure.empty() ? 0 : 1) != 0) {
    if (mpi.rank() == 0) throw ConfigError(failure);
    throw Error("stopped: rank 0 could not prepare the case directory");
  }

  const std::vector<Case> cases = case_list(campaign);
  std::vector<std::size_t> mine;
  for (std::size_t k = std::size_t(mpi.rank()); k < cases.size(); k += std::size_t(mpi.size())) {
    mine.push_back(k);
  }
  std::size_t skipped = 0;
  std::vector<std::size_t> todo;
  for (std::size_t k : mine) {
    CaseResult r;
    std::string why;
    if (q.resume && read_case(case_path(dir, k), campaign, cases[k], &r, &why)) {
      ++skipped;
    } else {
      todo.push_back(k);
    }
  }
  if (mpi.rank() == 0) {
    spdlog::info("{} cases on {} rank(s); rank 0 runs {} ({} already finished)", cases.size(),
                 mpi.size(), todo.size(), skipped);
  }
  int failed = 0;
  {
    Progress progress(mpi.size() > 1 ? fmt::format("cases (rank {})", mpi.rank()) : "cases",
                      todo.size());
    std::vector<double> work;
    for (std::size_t k : todo) work.push_back(expected_cost(campaign, cases[k]));
    progress.expect_work(std::move(work));
    for (std::size_t k : todo) {
      try {
        const CaseResult r = run_case(campaign, cases[k], q.threads);
        write_case(case_path(dir, k), campaign, r);
      } catch (const std::exception& e) {
        spdlog::error("case {}: {}", k, e.what());
        failed = 1;
        break;
      }
      progress.advance();
    }
  }
  const int failures = mpi.sum(failed);
  mpi.barrier();
  if (failures > 0) {
    throw Error(
        fmt::format("clinker kernels build: {} rank(s) failed a case (see above); the "
                    "finished cases are kept, rerun with --resume",
                    failures));
  }
  if (mpi.rank() != 0) return;

  std::vector<CaseResult> results(cases.size());
  double wall = 0;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    std::string why;
    if (!read_case(case_path(dir, k), campaign, cases[k], &results[k], &why)) {
      throw FileError(fmt::format("{}: {}", case_path(dir, k).string(), why));
    }
    wall += results[k].seconds;
  }
  std::vector<ModeResult> modes;
  for (Mode m : campaign.modes) {
    ModeResult r;
    r.tables = make_tables(campaign, m, results);
    r.fits = fit_mode(campaign, r.tables);
    modes.push_back(std::move(r));
  }
  write_kernel_file(out, campaign, modes, wall, mpi.size());
  print_summary(campaign, modes, out);
}

}  // namespace clinker::kernels
