// `clinker mill sweep` through the executable: the same spectra with 1 rank and with 2
// (mpirun), finished cases kept on a rerun, and a bad value refused before anything runs. Also
// `clinker mill peaks` on a shipped spectrum, and `clinker mill shape` on a small drum's frames.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/h5.h"
#include "core/h5_digest.h"

namespace clinker::mill {
namespace {

namespace fs = std::filesystem;

const fs::path kDir =
    fs::temp_directory_path() / ("clinker_mill_sweep_test_" + std::to_string(::getpid()));

int run(const std::string& command, std::string* out) {
  fs::create_directories(kDir);
  const fs::path log = kDir / "command.log";
  const int status = std::system((command + " > " + log.string() + " 2>&1").c_str());
  std::ifstream in(log);
  std::ostringstream s;
  s << in.rdbuf();
  *out = s.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Two short P6 runs (3 sampled revolutions at a coarse step: seconds each).
std::string sweep(const std::string& dir, const std::string& values = "'250 rpm' '500 rpm'") {
  return std::string(CLINKER_EXE) + " --quiet mill sweep " + MILL_DATA_DIR +
         "/p6.toml --vary mill.disk_speed --values " + values +
         " --set run.sample_revolutions=3 --set "
         "run.time_step_fraction=0.04 -o " +
         (kDir / dir).string();
}

TEST(MillSweep, SameSpectraOnOneRankAndTwoKeptOnRerun) {
  std::string out;
  ASSERT_EQ(run(sweep("one"), &out), 0) << out;
  EXPECT_NE(out.find("2 case(s) run, 0 kept, 0 failed, on 1 rank(s)"), std::string::npos) << out;
  const std::string mpirun =
      "OMPI_MCA_rmaps_base_oversubscribe=1 mpirun --allow-run-as-root --oversubscribe -np 2 ";
  ASSERT_EQ(run(mpirun + sweep("two"), &out), 0) << out;
  EXPECT_NE(out.find("2 case(s) run, 0 kept, 0 failed, on 2 rank(s)"), std::string::npos) << out;
  for (const char* f : {"250rpm.h5", "500rpm.h5"}) {
    EXPECT_EQ(h5::content_digest(kDir / "one" / f), h5::content_digest(kDir / "two" / f)) << f;
  }
  ASSERT_EQ(run(sweep("one"), &out), 0) << out;
  EXPECT_NE(out.find("0 case(s) run, 2 kept"), std::string::npos) << out;
  fs::remove_all(kDir);
}

// A case that fails (here its file cannot be written: a directory holds the name of its
// temporary file) is reported, the other rank's case still runs and is written, and the sweep
// exits non-zero. Before, the failing rank left with its error and the other waited for it
// at the case count for ever.
TEST(MillSweep, FailedCaseIsReportedAndTheOthersAreWritten) {
  std::string out;
  fs::create_directories(kDir / "fail" / "250rpm.h5.tmp");
  // Bounded: without the fix the command never ends.
  const std::string mpirun =
      "OMPI_MCA_rmaps_base_oversubscribe=1 timeout 300 mpirun --allow-run-as-root "
      "--oversubscribe -np 2 ";
  EXPECT_NE(run(mpirun + sweep("fail"), &out), 0) << out;
  EXPECT_NE(out.find("case 1/2 (mill.disk_speed = 250 rpm) failed, no file written"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("1 case(s) run, 0 kept, 1 failed, on 2 rank(s)"), std::string::npos) << out;
  EXPECT_NE(out.find("1 of 2 case(s) failed"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(kDir / "fail" / "500rpm.h5"));
  EXPECT_FALSE(fs::exists(kDir / "fail" / "250rpm.h5"));
  fs::remove_all(kDir);
}

TEST(MillSweep, BadValueRunsNothing) {
  std::string out;
  EXPECT_NE(run(sweep("bad", "'250 rpm' '900 rpm'"), &out), 0) << out;
  EXPECT_NE(out.find("900 rpm"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(kDir / "bad" / "250rpm.h5"));
  fs::remove_all(kDir);
}

// The shipped linear-law P6 with clinker (data/spectra/p6_clinker_400rpm.h5) has two peaks in
// the total power of all kinds (docs/mill-studies.md, "P6 with clinker: every reading"):
// clinker-clinker at 1.5e-5 J and the balls' collisions at 0.017 J; its frequency of all kinds
// has one. A bad rule is refused before anything is printed.
TEST(MillPeaks, ReadsTheShippedClinkerSpectrumAndRefusesABadRule) {
  const std::string peaks = std::string(CLINKER_EXE) + " mill peaks " + MILL_DATA_DIR +
                            "/../spectra/p6_clinker_400rpm.h5";
  std::string out;
  ASSERT_EQ(run(peaks, &out), 0) << out;
  auto line_of = [&](const std::string& reading) {
    const auto at = out.find(reading);
    return at == std::string::npos ? std::string() : out.substr(at, out.find('\n', at) - at);
  };
  const std::string power = line_of("total  power     all kinds");
  EXPECT_NE(power.find("1.5e-05 (0.2, cc 48 %"), std::string::npos) << out;
  EXPECT_NE(power.find("0.017 (1, bb 59 %"), std::string::npos) << out;
  EXPECT_EQ(power.find("paper"), std::string::npos) << power;
  const std::string frequency = line_of("total  frequency all kinds");
  EXPECT_NE(frequency.find("6e-07 (1, cc 78 %"), std::string::npos) << out;
  // One peak: each peak prints its collisions as ", n ...".
  EXPECT_EQ(frequency.find(", n "), frequency.rfind(", n ")) << frequency;
  EXPECT_NE(power.find(", n "), power.rfind(", n ")) << power;
  EXPECT_NE(run(peaks + " --window 4", &out), 0);
  EXPECT_EQ(out.rfind("clinker: error: peak rule: window = 4", 0), 0u) << out;
  fs::remove_all(kDir);
}

// `clinker mill shape` on the snapshots of a small lifter drum (0.5 m, 20 mm balls, 75 % of
// critical; one revolution in all, its last quarter sampled: a few seconds, a minute in ASan): a
// row per frame with the speed line's R², the mean, the power line, and the speed profile pooled
// over the frames, from the shell inwards. Next to the lifters the charge turns with the shell (v_θ
// near Ω r_m, the line's value there the slip); the run's own final-state line gives the R² too;
// the profile's figure is written where -o says; a frame with no shape is named and left out.
TEST(MillShape, PrintsTheShapeAndTheSpeedProfileOfADrumsFrames) {
  const fs::path config = CLINKER_TESTS_DATA_DIR "/small_lifter_drum.toml";
  const fs::path spectrum = kDir / "drum.h5", frames = kDir / "frames";
  std::string out;
  ASSERT_EQ(run(std::string(CLINKER_EXE) + " --quiet mill run " + config.string() + " -o " +
                    spectrum.string() + " --snapshots " + frames.string() +
                    " --snapshots-per-revolution 16 --set run.warmup_revolutions_min=0.75 --set "
                    "run.warmup_revolutions_max=0.75 --set run.sample_revolutions=0.25",
                &out),
            0)
      << out;
  EXPECT_NE(out.find("the speed line's R²"), std::string::npos) << out;
  // The run's own shape is the mean over the sample's frames, 16 a revolution: 4 in a quarter
  // (3 if the frame interval rounds up), and the file says how many.
  const auto mean_at = out.find("mean of ");
  ASSERT_NE(mean_at, std::string::npos) << out;
  const int shape_frames = std::stoi(out.substr(mean_at + 8));
  EXPECT_GE(shape_frames, 3) << out;
  EXPECT_LE(shape_frames, 4) << out;
  EXPECT_EQ(out.find(" frames: charge shape: toe", mean_at), out.find(' ', mean_at + 8)) << out;
  EXPECT_EQ(h5::Reader(spectrum.string(), "clinker.spectrum", 1).read("/charge_shape/frames", "1"),
            std::vector<double>{double(shape_frames)});
  // Each frame's shape is in the file too, and `mill show` gives Morrell's power over them as
  // the run did.
  EXPECT_EQ(h5::Reader(spectrum.string(), "clinker.spectrum", 1)
                .read("/charge_shape/per_frame/toe_angle", "rad")
                .size(),
            std::size_t(shape_frames));
  const std::string spread = fmt::format("Morrell net over the {} frames' shapes", shape_frames);
  const auto spread_at = out.find(spread);
  ASSERT_NE(spread_at, std::string::npos) << out;
  const std::string run_spread = out.substr(spread_at, out.find('\n', spread_at) - spread_at);
  std::string shown;
  ASSERT_EQ(run(std::string(CLINKER_EXE) + " mill show " + spectrum.string() + " -o " +
                    (kDir / "show.svg").string(),
                &shown),
            0)
      << shown;
  EXPECT_NE(shown.find(fmt::format("(charge shape: mean of {} frames)", shape_frames)),
            std::string::npos)
      << shown;
  EXPECT_NE(shown.find(run_spread), std::string::npos) << run_spread << "\n" << shown;
  const fs::path figure = kDir / "profile.svg";
  ASSERT_EQ(run(std::string(CLINKER_EXE) + " mill shape " + spectrum.string() + " " +
                    frames.string() + " -o " + figure.string(),
                &out),
            0)
      << out;
  // The figure's data and script (the SVG itself needs gnuplot, which may be missing).
  EXPECT_TRUE(fs::exists(kDir / "profile.dat")) << out;
  EXPECT_TRUE(fs::exists(kDir / "profile.gp")) << out;
  EXPECT_NE(out.find("R²"), std::string::npos) << out;
  EXPECT_NE(out.find("mean shape: power per tonne of balls"), std::string::npos) << out;
  const auto at = out.find("speed profile of the charge's cells, all frames");
  ASSERT_NE(at, std::string::npos) << out;
  // The profile's rows: r [m], mass share, v_θ and the line, in units of Ω r_m.
  std::istringstream rows(out.substr(out.find('\n', out.find('\n', at) + 1) + 1));
  double r = 0, share = 0, v = 0, line = 0, shares = 0, previous_r = 1;
  int n = 0;
  while (rows >> r >> share >> v >> line) {
    EXPECT_LT(r, previous_r) << out;  // from the shell inwards
    if (n == 0) {
      EXPECT_NEAR(v, 1.0, 0.3) << out;  // turning with the shell at the lifters
      EXPECT_NEAR(line, 1.0, 0.3) << out;
    }
    previous_r = r;
    shares += share;
    ++n;
  }
  EXPECT_GE(n, 3) << out;
  EXPECT_NEAR(shares, 1.0, 0.01) << out;
  // A frame with no measurable shape (one ball at the bottom) is named and left out.
  std::ofstream(frames / "charge_99999.vtk")
      << "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\nPOINTS 1 double\n0 -0.23 0\n"
         "POINT_DATA 1\nSCALARS radius_m double 1\nLOOKUP_TABLE default\n0.01\n"
         "VECTORS velocity_m_per_s double\n0 0 0\nSCALARS group int 1\nLOOKUP_TABLE default\n0\n";
  ASSERT_EQ(run(std::string(CLINKER_EXE) + " mill shape " + spectrum.string() + " " +
                    frames.string() + " -o " + figure.string(),
                &out),
            0)
      << out;
  EXPECT_NE(out.find("charge_99999.vtk     no shape: charge shape:"), std::string::npos) << out;
  EXPECT_NE(out.find("1 of 5 frames have no shape and are left out"), std::string::npos) << out;
  fs::remove_all(kDir);
}

}  // namespace
}  // namespace clinker::mill
