// Checkpoints through the `clinker` executable (regression): `fragment impact` and `mill run`
// killed with SIGKILL after a checkpoint and continued with --restart write the same file as an
// uninterrupted run (same h5::content_digest); a restart with another config is refused and
// leaves the checkpoint alone.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/h5_digest.h"

namespace clinker {
namespace {

namespace fs = std::filesystem;

// One directory per process: ctest runs each test of this file in its own process.
const fs::path kDir =
    fs::temp_directory_path() / ("clinker_restart_cli_test_" + std::to_string(::getpid()));

int run(const std::string& command, std::string* out = nullptr) {
  const fs::path log = kDir / "command.log";
  const int status = std::system((command + " > " + log.string() + " 2>&1").c_str());
  if (out) {
    std::ifstream in(log);
    std::ostringstream s;
    s << in.rdbuf();
    *out = s.str();
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string join(const std::vector<std::string>& args) {
  std::string s = CLINKER_EXE;
  for (const auto& a : args) s += " '" + a + "'";
  return s;
}

// Starts `clinker args`, kills it with SIGKILL once `checkpoint` exists; false if the process
// ended first.
bool kill_after_checkpoint(const std::vector<std::string>& args, const fs::path& checkpoint) {
  const pid_t child = fork();
  if (child == 0) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(CLINKER_EXE));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execv(CLINKER_EXE, argv.data());
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int status = 0;
  while (!fs::exists(checkpoint) && std::chrono::steady_clock::now() < deadline) {
    if (waitpid(child, &status, WNOHANG) == child) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(child, SIGKILL);
  waitpid(child, &status, 0);
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

class RestartCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(kDir);
    fs::create_directories(kDir);
  }
  static void TearDownTestSuite() { fs::remove_all(kDir); }
};

TEST_F(RestartCli, ImpactKilledAfterACheckpointRestartsToTheSameFile) {
  const std::string sample = (kDir / "sample.h5").string();
  std::string out;
  ASSERT_EQ(run(join({"--quiet", "fragment", "build", FRACTURE_CONFIG, "--set",
                      "sample.diameter=40um", "--set", "grains.mean_diameter=20um", "-o", sample}),
                &out),
            0)
      << out;
  // 250 m/s for 0.2 us (2000 steps): beams break from the first few hundred steps on.
  const std::vector<std::string> impact = {"--quiet",    "fragment", "impact",       sample,
                                           "--velocity", "250m/s",   "--time-limit", "0.2us"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = impact;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const fs::path reference = kDir / "impact_reference.h5", killed = kDir / "impact_killed.h5";
  const fs::path checkpoint = kDir / "impact_killed.h5.checkpoint";
  ASSERT_TRUE(kill_after_checkpoint(
      with({"-o", killed.string(), "--checkpoint-every", "200 steps"}), checkpoint))
      << "the impact finished before the kill";
  ASSERT_FALSE(fs::exists(killed));
  ASSERT_TRUE(fs::exists(checkpoint));

  // Another config (friction) is refused, naming the checkpoint; the checkpoint stays.
  EXPECT_EQ(run(join(with({"-o", killed.string(), "--friction", "0.5", "--restart",
                           checkpoint.string()})),
                &out),
            1);
  EXPECT_NE(out.find(checkpoint.string() + ": the checkpoint was written for another config"),
            std::string::npos)
      << out;
  ASSERT_TRUE(fs::exists(checkpoint));

  // The same config with other threads continues it to the same file.
  ASSERT_EQ(run(join(with({"-o", killed.string(), "--threads", "2", "--checkpoint-every",
                           "200 steps", "--restart", checkpoint.string()})),
                &out),
            0)
      << out;
  // It did continue from the checkpoint (a fresh start would give the same file too).
  EXPECT_NE(out.find("continued from " + checkpoint.string() + " at step "), std::string::npos)
      << out;
  EXPECT_EQ(out.find("at step 0\n"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(checkpoint));  // removed once the output is written
  // The uninterrupted run (threads are in /meta/config; everything else must agree bit for bit
  // whatever the threads of each part).
  ASSERT_EQ(run(join(with({"-o", reference.string(), "--threads", "2"})), &out), 0) << out;
  EXPECT_EQ(h5::content_digest(reference), h5::content_digest(killed));
}

TEST_F(RestartCli, MillRunKilledAfterACheckpointRestartsToTheSameFile) {
  // The small drum of the library's restart test: 1.3 revolutions, about 7000 steps.
  const fs::path config = CLINKER_TESTS_DATA_DIR "/restart_drum.toml";
  const std::vector<std::string> mill = {"--quiet", "mill", "run", config.string()};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = mill;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const fs::path reference = kDir / "mill_reference.h5", killed = kDir / "mill_killed.h5";
  const fs::path checkpoint = kDir / "mill.checkpoint";
  std::string out;
  ASSERT_EQ(run(join(with({"-o", reference.string()})), &out), 0) << out;
  ASSERT_TRUE(kill_after_checkpoint(with({"-o", killed.string(), "--checkpoint-every", "0.2 s",
                                          "--checkpoint", checkpoint.string()}),
                                    checkpoint))
      << "the run finished before the kill";
  ASSERT_FALSE(fs::exists(killed));

  EXPECT_EQ(run(join(with({"-o", killed.string(), "--set", "contact.friction_ball=0.4", "--restart",
                           checkpoint.string()})),
                &out),
            1);
  EXPECT_NE(out.find(checkpoint.string() + ": the checkpoint was written for another config"),
            std::string::npos)
      << out;

  ASSERT_EQ(run(join(with({"-o", killed.string(), "--checkpoint-every", "0.2 s", "--checkpoint",
                           checkpoint.string(), "--restart", checkpoint.string()})),
                &out),
            0)
      << out;
  EXPECT_NE(out.find("continued from the checkpoint at step "), std::string::npos) << out;
  EXPECT_EQ(out.find("at step 0 of"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(checkpoint));
  EXPECT_EQ(h5::content_digest(reference), h5::content_digest(killed));
}

}  // namespace
}  // namespace clinker
