// The shipped default kernel against a rebuild (slow; issue 5, "Shipped default"): a reduced
// campaign, the 30 and 50 um samples of data/kernels/campaign_default.toml in both modes (288 of
// its 432 cases: a case's seed depends on its mode, size index, energy index and replica, and
// dropping the last size keeps the others' indices, so these are the shipped cases' seeds), is
// rebuilt through the `clinker` executable and each of its (mode, size, energy) points is compared
// with data/kernels/clinker_default.h5. The 80 um cases are left out for time (its 80 um nips
// are most of the campaign's element-steps, data/kernels/README.md).
//
// Statistic: the mean largest-fragment fraction of the point (R = 4 replicas in each file), by
// Welch's t = (m_a - m_b) / sqrt(s_a^2/R_a + s_b^2/R_b) with the Welch-Satterthwaite degrees of
// freedom, two-sided, at a family-wise confidence of 99 % over the 72 points (2 modes x 2 sizes x
// 18 energies; Bonferroni: each point at 1 - 0.01/72). Each replica standard deviation is floored
// at one element's mass fraction (1/elements): the model cannot resolve less, and replicas that all
// stay whole have s = 0. With unchanged code the rebuilt cases are the shipped ones (same seeds);
// the test is there to say when the code has moved away from the shipped file by more than its
// noise.
#include <gsl/gsl_cdf.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/h5.h"

namespace clinker::kernels {
namespace {

namespace fs = std::filesystem;

struct Points {
  std::vector<double> mean, sd;
  std::vector<int64_t> replicas;
  std::vector<double> elements;  // mean elements per sample of the point
  std::size_t sizes = 0, energies = 0;
};

Points read_points(const fs::path& file, const std::string& mode, std::size_t sizes) {
  h5::Reader r(file, "clinker.kernel", 1);
  const std::string g = "/campaign/" + mode;
  std::vector<uint64_t> shape;
  const auto mean = r.read(g + "/largest_fraction_mean", "1", &shape);
  const auto sd = r.read(g + "/largest_fraction_std", "1");
  const auto n = r.read_integers(g + "/replicas");
  const auto case_size = r.read_integers(g + "/cases/size");
  const auto case_energy = r.read_integers(g + "/cases/energy_index");
  const auto elements = r.read_integers(g + "/cases/elements");
  Points p;
  p.sizes = sizes;
  p.energies = shape.at(1);
  p.elements.assign(sizes * p.energies, 0.0);
  for (std::size_t d = 0; d < sizes; ++d) {
    for (std::size_t e = 0; e < p.energies; ++e) {
      const std::size_t q = d * p.energies + e;
      p.mean.push_back(mean[q]), p.sd.push_back(sd[q]), p.replicas.push_back(n[q]);
    }
  }
  for (std::size_t k = 0; k < case_size.size(); ++k) {
    if (std::size_t(case_size[k]) >= sizes) continue;
    const std::size_t q = std::size_t(case_size[k]) * p.energies + std::size_t(case_energy[k]);
    p.elements[q] += double(elements[k]) / double(p.replicas[q]);
  }
  return p;
}

TEST(ShippedKernel, ReducedRebuildAgreesWithinTheStatisticalError) {
  const fs::path dir =
      fs::temp_directory_path() / ("clinker_kernels_reproduce_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path shipped = fs::path(CLINKER_SOURCE_DIR) / "data/kernels/clinker_default.h5";
  const fs::path config = fs::path(CLINKER_SOURCE_DIR) / "data/kernels/campaign_default.toml";
  const fs::path out = dir / "reduced.h5";
  const std::string command = std::string(CLINKER_EXE) + " --quiet kernels build " +
                              config.string() + " -o " + out.string() +
                              " --threads 1 --set 'campaign.sizes=[\"30 um\", \"50 um\"]' > " +
                              (dir / "build.log").string() + " 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;

  const std::size_t sizes = 2;
  int tested = 0, identical = 0;
  const double family = 0.01;
  const std::vector<std::string> modes = {"impact", "nip"};
  std::vector<Points> shipped_points, rebuilt_points;
  int points = 0;
  for (const std::string& mode : modes) {
    shipped_points.push_back(read_points(shipped, mode, sizes));
    rebuilt_points.push_back(read_points(out, mode, sizes));
    ASSERT_EQ(shipped_points.back().mean.size(), rebuilt_points.back().mean.size());
    points += int(shipped_points.back().mean.size());
  }
  ASSERT_EQ(points, 2 * int(sizes) * 18);  // the energies of campaign_default.toml
  for (std::size_t m = 0; m < modes.size(); ++m) {
    const std::string& mode = modes[m];
    const Points &a = shipped_points[m], &b = rebuilt_points[m];
    for (std::size_t q = 0; q < a.mean.size(); ++q) {
      ASSERT_GE(a.replicas[q], 2);
      ASSERT_EQ(a.replicas[q], b.replicas[q]);
      const double floor_a = 1.0 / a.elements[q], floor_b = 1.0 / b.elements[q];
      const double va = std::pow(std::max(a.sd[q], floor_a), 2) / double(a.replicas[q]);
      const double vb = std::pow(std::max(b.sd[q], floor_b), 2) / double(b.replicas[q]);
      const double t = (a.mean[q] - b.mean[q]) / std::sqrt(va + vb);
      const double dof =
          (va + vb) * (va + vb) /
          (va * va / double(a.replicas[q] - 1) + vb * vb / double(b.replicas[q] - 1));
      const double limit = gsl_cdf_tdist_Pinv(1 - family / (2.0 * points), dof);
      EXPECT_LE(std::abs(t), limit) << mode << " point " << q << ": shipped " << a.mean[q] << " ± "
                                    << a.sd[q] << ", rebuilt " << b.mean[q] << " ± " << b.sd[q];
      ++tested;
      identical += a.mean[q] == b.mean[q] && a.sd[q] == b.sd[q];
    }
  }
  EXPECT_EQ(tested, points);
  std::printf("[reproduce] %d points compared; %d identical to the shipped file\n", tested,
              identical);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace clinker::kernels
