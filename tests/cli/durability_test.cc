// --data-dir with real processes: kill -9 the daemon mid-run, restart it on the same data dir;
// the frames written before the kill are intact, the session resumes from its checkpoint and
// completes with frames equal to an uninterrupted run bit for bit, a `mpmctl frames` stream cut
// by the kill reconnects and writes every frame exactly once, and a flipped byte in a stored
// frame is caught (DATA_LOSS), never served.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include "support/process.h"

namespace mpm {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::CommandResult;
using testing::Process;
using testing::RunCommand;

const std::string kMpmd = MPMD_PATH;
const std::string kMpmctl = MPMCTL_PATH;

std::string Scene(int frames) {
  return R"({"name": "durable", "domain": {"extent": {"x": 1, "y": 1, "z": 1}, "resolution": 24},
  "time": {"frames": )" + std::to_string(frames) + R"(, "cfl": {}},
  "objects": [
    {"name": "jelly", "material": "elastic", "box": {"size": {"x": 0.2, "y": 0.2, "z": 0.2}},
     "transform": {"translation": {"x": 0.3, "y": 0.6, "z": 0.5}}},
    {"name": "water", "material": "fluid", "box": {"size": {"x": 0.2, "y": 0.3, "z": 0.2}},
     "transform": {"translation": {"x": 0.7, "y": 0.4, "z": 0.5}}}],
  "output": {"attributes": ["VELOCITY"]}})";
}

std::map<std::string, std::string> Files(const fs::path& dir, const std::string& suffix) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().string().ends_with(suffix)) out[e.path().filename().string()] = testing::ReadAll(e.path());
  return out;
}

class DurabilityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mpm_durability_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    port_ = testing::FreePort();
  }
  void TearDown() override {
    daemon_.reset();
    fs::remove_all(dir_);
  }
  void StartDaemon(const std::string& extra = "") {
    std::vector<std::string> argv = {kMpmd, "--listen", "127.0.0.1:" + std::to_string(port_), "--data-dir",
                                     (dir_ / "data").string(), "--checkpoint-every", "5",
                                     "--require-session-metadata"};
    if (!extra.empty()) argv.push_back(extra);
    daemon_ = std::make_unique<Process>(argv, (dir_ / ("mpmd" + std::to_string(starts_++) + ".log")).string());
    for (int i = 0; i < 100; ++i) {
      if (RunCommand(Ctl("--timeout 1 health")).exit_code == 0) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    FAIL() << "mpmd did not start";
  }
  std::string Ctl(const std::string& args) const {
    return kMpmctl + " --server 127.0.0.1:" + std::to_string(port_) + " " + args;
  }

  fs::path dir_;
  int port_ = 0;
  int starts_ = 0;
  std::unique_ptr<Process> daemon_;
};

TEST_F(DurabilityTest, KillNineRestartResumesBitForBitAndStreamsReconnect) {
  constexpr int kFrames = 100;
  const fs::path scene = dir_ / "scene.json";
  std::ofstream(scene) << Scene(kFrames);
  StartDaemon();
  CommandResult r = RunCommand(Ctl("--json submit " + scene.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("\"id\":\"(s-[0-9a-z-]+)\"")));
  const std::string id = m[1];
  const fs::path stored = dir_ / "data" / "sessions" / id / "frames";
  const fs::path out = dir_ / "out";
  Process fetch({kMpmctl, "--server", "127.0.0.1:" + std::to_string(port_), "-q", "frames", id, "--out",
                 out.string()},
                (dir_ / "fetch.log").string());
  for (int i = 0; i < 1200 && !fs::exists(stored / "000030.mpmf"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  daemon_->Kill(SIGKILL);
  const auto before = Files(stored, ".mpmf");
  ASSERT_GE(before.size(), 31u);
  ASSERT_LT(before.size(), kFrames + 1u) << "the run ended before the kill";

  StartDaemon();
  r = RunCommand(Ctl("watch " + id));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  ASSERT_TRUE(fetch.WaitFor(std::chrono::seconds(60)));
  EXPECT_EQ(fetch.exit_code(), 0) << testing::ReadAll(dir_ / "fetch.log");
  // Every frame file from before the kill is intact (recomputed ones are identical).
  const auto after = Files(stored, ".mpmf");
  EXPECT_EQ(after.size(), kFrames + 1u);
  for (const auto& [name, bytes] : before) EXPECT_TRUE(after.at(name) == bytes) << name;
  // The fetch wrote each frame once, and they equal an uninterrupted local run bit for bit.
  r = RunCommand(Ctl("frames " + id + " --out " + out.string()));
  EXPECT_THAT(r.out, HasSubstr("wrote 0 frames to " + out.string() + " (" + std::to_string(kFrames + 1) + " already there)"));
  const fs::path local = dir_ / "local";
  ASSERT_EQ(RunCommand(Ctl("-q run " + scene.string() + " --out " + local.string())).exit_code, 0);
  const auto a = Files(out, ".ply"), b = Files(local, ".ply");
  ASSERT_EQ(a.size(), kFrames + 1u);
  for (const auto& [name, bytes] : b) EXPECT_TRUE(a.at(name) == bytes) << name << " differs from the uninterrupted run";
  EXPECT_THAT(testing::ReadAll(dir_ / "mpmd1.log"), HasSubstr("recovered at frame"));

  // After another restart the finished session is listed and streams from disk; a flipped
  // byte in one stored frame is caught and reported, never served.
  daemon_->Kill(SIGTERM);
  {
    std::fstream f(stored / "000010.mpmf", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    const char c = static_cast<char>(f.peek());
    f.seekp(200);
    f.put(static_cast<char>(c ^ 0x40));
  }
  StartDaemon();
  r = RunCommand(Ctl("list --state COMPLETED"));
  EXPECT_THAT(r.out, HasSubstr(id));
  r = RunCommand(Ctl("frames " + id + " --out " + (dir_ / "again").string() + " --to 9"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = RunCommand(Ctl("frames " + id + " --out " + (dir_ / "again").string() + " --from 10 --to 10"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("DATA_LOSS"));
  EXPECT_THAT(r.err, HasSubstr("000010.mpmf"));
}

TEST_F(DurabilityTest, PausedAndQueuedSessionsSurviveARestart) {
  const fs::path scene = dir_ / "scene.json";
  std::ofstream(scene) << Scene(20);
  StartDaemon("--max-running=1");
  CommandResult r = RunCommand(Ctl("--json submit --paused " + scene.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("\"id\":\"(s-[0-9a-z-]+)\"")));
  const std::string id = m[1];
  daemon_->Kill(SIGKILL);
  StartDaemon();
  r = RunCommand(Ctl("status " + id));
  EXPECT_THAT(r.out, HasSubstr("state: PAUSED"));
  ASSERT_EQ(RunCommand(Ctl("resume " + id)).exit_code, 0);
  EXPECT_EQ(RunCommand(Ctl("watch " + id)).exit_code, 0);
  r = RunCommand(Ctl("delete " + id));
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir_ / "data" / "sessions" / id));
}

// A full disk (a small tmpfs; needs root, skipped otherwise) fails the session with a clear
// error and leaves no torn or temporary frame file.
TEST_F(DurabilityTest, FullDiskFailsTheSessionWithoutTornFrames) {
  const fs::path small = dir_ / "small";
  fs::create_directories(small);
  if (RunCommand("mount -t tmpfs -o size=400k tmpfs " + small.string()).exit_code != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (not root?)";
  fs::create_directories(dir_ / "data");
  std::vector<std::string> argv = {kMpmd, "--listen", "127.0.0.1:" + std::to_string(port_), "--data-dir",
                                   small.string()};
  daemon_ = std::make_unique<Process>(argv, (dir_ / "full.log").string());
  for (int i = 0; i < 100 && RunCommand(Ctl("--timeout 1 health")).exit_code != 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const fs::path scene = dir_ / "scene.json";
  std::ofstream(scene) << Scene(200);
  CommandResult r = RunCommand(Ctl("--json submit --watch " + scene.string()));
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;  // FAILED while watched
  EXPECT_THAT(r.out, HasSubstr("FAILED"));
  EXPECT_THAT(r.out, HasSubstr("No space left on device"));
  std::uintmax_t size = 0;
  int frames = 0;
  for (const auto& e : fs::recursive_directory_iterator(small)) {
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
    if (e.path().extension() != ".mpmf") continue;
    ++frames;
    if (size == 0) size = e.file_size();
    EXPECT_EQ(e.file_size(), size) << e.path() << " is torn";
  }
  EXPECT_GT(frames, 0);
  daemon_.reset();
  RunCommand("umount " + small.string());
}

TEST_F(DurabilityTest, RetentionRemovesOldestFinishedSessions) {
  const fs::path scene = dir_ / "scene.json";
  std::ofstream(scene) << Scene(3);
  StartDaemon("--retain-age=1.5");
  const auto submit = [&] {
    CommandResult r = RunCommand(Ctl("--json submit --watch " + scene.string()));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::smatch m;
    EXPECT_TRUE(std::regex_search(r.out, m, std::regex("\"id\":\"(s-[0-9a-z-]+)\"")));
    return m[1].str();
  };
  const std::string old_id = submit();
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  const std::string new_id = submit();  // its completion applies the policy
  EXPECT_EQ(RunCommand(Ctl("status " + old_id)).exit_code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "data" / "sessions" / old_id));
  EXPECT_EQ(RunCommand(Ctl("status " + new_id)).exit_code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "data" / "sessions" / new_id / "frames" / "000003.mpmf"));
}

}  // namespace
}  // namespace mpm
