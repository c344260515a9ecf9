// Three mpmd processes of one service on loopback (README "Many daemons"), each with its node
// id, its data dir, the same --peers list and the same tokens, driven by mpmctl: session ids
// name their node; `mpmctl list` on any node shows the caller's sessions of all three and
// none of another client's; after kill -9 of one node a list on another still answers within
// seconds with the rest and names the dead node, a call for the dead node's session answers
// UNAVAILABLE naming it, and the others' sessions keep running; restarted on its data dir,
// the node's sessions are back, in every node's list.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <map>
#include <set>

#include "support/process.h"

namespace mpm {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::CommandResult;
using testing::Process;
using testing::RunCommand;
using namespace std::chrono_literals;

const std::string kMpmd = MPMD_PATH;
const std::string kMpmctl = MPMCTL_PATH;
const std::string kAlice = "alice-token-0123456789", kBob = "bob-token-0123456789";

std::string Scene(int frames) {
  return R"({"name": "cluster", "domain": {"extent": {"x": 1, "y": 1, "z": 1}, "resolution": 16},
  "time": {"frames": )" + std::to_string(frames) + R"(, "cfl": {}},
  "objects": [{"name": "water", "material": "fluid", "box": {"size": {"x": 0.3, "y": 0.3, "z": 0.3}},
               "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}}}]})";
}

// The session ids in mpmctl --json output, in order.
std::vector<std::string> JsonIds(const std::string& out) {
  std::vector<std::string> ids;
  const std::regex id("\"id\":\"(s-[0-9a-z-]+)\"");
  for (auto it = std::sregex_iterator(out.begin(), out.end(), id); it != std::sregex_iterator(); ++it)
    ids.push_back((*it)[1]);
  return ids;
}

std::set<std::string> Set(const std::vector<std::string>& v) { return {v.begin(), v.end()}; }

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class ClusterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mpm_cluster_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "tokens") << kAlice << " alice\n" << kBob << " bob\n";
    std::ofstream(dir_ / "short.json") << Scene(2);
    std::ofstream(dir_ / "long.json") << Scene(60);
    for (int node = 1; node <= 3; ++node) {
      ports_[node] = testing::FreePort();
      peers_ += (node > 1 ? "," : "") + Node(node) + "=127.0.0.1:" + std::to_string(ports_[node]);
    }
    for (int node = 1; node <= 3; ++node) StartNode(node);
  }
  void TearDown() override {
    daemons_.clear();
    fs::remove_all(dir_);
  }
  static std::string Node(int node) { return "n" + std::to_string(node); }

  // The node's mpmd: every node gets the same --peers (its own entry is skipped).
  void StartNode(int node) {
    daemons_[node] = std::make_unique<Process>(
        std::vector<std::string>{kMpmd, "--listen", "127.0.0.1:" + std::to_string(ports_[node]), "--node-id",
                                 Node(node), "--peers", peers_, "--peer-timeout-ms", "1000", "--auth-tokens",
                                 (dir_ / "tokens").string(), "--data-dir", (dir_ / Node(node)).string(),
                                 "--require-session-metadata", "--threads", "1", "--log-level", "warning"},
        (dir_ / (Node(node) + "-" + std::to_string(starts_++) + ".log")).string());
    for (int i = 0; i < 100; ++i) {
      if (RunCommand(Ctl(node, "--timeout 1 health")).exit_code == 0) return;
      std::this_thread::sleep_for(100ms);
    }
    FAIL() << Node(node) << " did not start";
  }
  std::string Ctl(int node, const std::string& args, const std::string& token = kAlice) const {
    return kMpmctl + " --server 127.0.0.1:" + std::to_string(ports_.at(node)) + " --token " + token + " " + args;
  }
  std::string Submit(int node, const std::string& args, const std::string& token = kAlice) const {
    const CommandResult r = RunCommand(Ctl(node, "--json submit " + args, token));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::vector<std::string> ids = JsonIds(r.out);
    return ids.empty() ? "" : ids[0];
  }
  std::vector<std::string> List(int node, const std::string& token = kAlice, std::string* err = nullptr) const {
    const CommandResult r = RunCommand(Ctl(node, "--json list", token));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    if (err) *err = r.err;
    return JsonIds(r.out);
  }

  fs::path dir_;
  std::map<int, int> ports_;
  std::string peers_;
  std::map<int, std::unique_ptr<Process>> daemons_;
  int starts_ = 0;
};

TEST_F(ClusterTest, EveryNodeListsAllSessionsAndADeadNodeIsNamedUntilItComesBack) {
  // alice: two paused sessions on each node, and a finished one on n2; bob: one on n3.
  std::map<int, std::vector<std::string>> alices;
  for (int node = 1; node <= 3; ++node)
    for (int i = 0; i < 2; ++i) {
      const std::string id = Submit(node, "--paused " + (dir_ / "short.json").string());
      EXPECT_EQ(id.rfind("s-" + Node(node) + "-", 0), 0u) << id;
      alices[node].push_back(id);
    }
  const std::string finished = Submit(2, "--watch " + (dir_ / "short.json").string());
  alices[2].push_back(finished);
  const std::string bobs = Submit(3, "--paused " + (dir_ / "short.json").string(), kBob);
  std::vector<std::string> all;
  for (const auto& [node, ids] : alices) all.insert(all.end(), ids.begin(), ids.end());

  // Every node lists all of alice's, newest first, and none of bob's; bob sees only his.
  for (int node = 1; node <= 3; ++node) {
    std::string err;
    const std::vector<std::string> listed = List(node, kAlice, &err);
    EXPECT_EQ(listed.size(), all.size()) << Node(node);
    EXPECT_EQ(Set(listed), Set(all)) << Node(node);
    EXPECT_EQ(listed.front(), finished) << Node(node);
    EXPECT_EQ(err, "");
    EXPECT_EQ(List(node, kBob), std::vector<std::string>{bobs}) << Node(node);
  }
  // Another client's session, on its own node: NOT_FOUND as ever.
  const CommandResult other = RunCommand(Ctl(1, "status " + alices[1][0], kBob));
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_THAT(other.err, HasSubstr("NOT_FOUND: session \"" + alices[1][0] + "\" not found"));

  // A session running on n3 while n2 dies.
  const std::string running = Submit(3, (dir_ / "long.json").string());
  daemons_[2]->Kill(SIGKILL);
  auto t0 = std::chrono::steady_clock::now();
  std::string err;
  const std::vector<std::string> listed = List(1, kAlice, &err);
  EXPECT_LT(Seconds(t0), 5);
  std::vector<std::string> alive = alices[1];
  alive.insert(alive.end(), alices[3].begin(), alices[3].end());
  alive.push_back(running);
  EXPECT_EQ(Set(listed), Set(alive));
  EXPECT_THAT(err, HasSubstr("mpmctl list: not reachable: node n2 (their sessions are not listed)"));
  const CommandResult plain = RunCommand(Ctl(3, "list"));
  EXPECT_EQ(plain.exit_code, 0);
  EXPECT_THAT(plain.out, HasSubstr(running));
  EXPECT_THAT(plain.out, Not(HasSubstr(finished)));
  EXPECT_THAT(plain.err, HasSubstr("not reachable: node n2"));

  // n2's sessions, asked of a live node (as a balancer sends them when n2 is down).
  for (const std::string& command : {"status " + finished, "pause " + alices[2][0]}) {
    t0 = std::chrono::steady_clock::now();
    const CommandResult r = RunCommand(Ctl(1, command));
    EXPECT_LT(Seconds(t0), 5);
    EXPECT_EQ(r.exit_code, 2) << command;
    EXPECT_THAT(r.err, HasSubstr("UNAVAILABLE: session " + (command[0] == 's' ? finished : alices[2][0]) +
                                 " belongs to node n2, which is not reachable through this front"));
  }
  // The others work on: n3's session runs to its end, n1's answer.
  EXPECT_EQ(RunCommand(Ctl(3, "watch " + running)).exit_code, 0);
  EXPECT_THAT(RunCommand(Ctl(1, "status " + alices[1][0])).out, HasSubstr("state: PAUSED"));

  // n2 back on its data dir: its sessions are there again, in every node's list.
  StartNode(2);
  EXPECT_THAT(RunCommand(Ctl(2, "status " + finished)).out, HasSubstr("state: COMPLETED"));
  EXPECT_THAT(RunCommand(Ctl(2, "status " + alices[2][0])).out, HasSubstr("state: PAUSED"));
  all.push_back(running);
  for (int node : {1, 3}) {
    std::vector<std::string> again;
    t0 = std::chrono::steady_clock::now();
    do {  // the node's peers reconnect within a second or so
      again = List(node, kAlice, &err);
    } while ((Set(again) != Set(all) || !err.empty()) && Seconds(t0) < 15);
    EXPECT_EQ(Set(again), Set(all)) << Node(node);
    EXPECT_EQ(err, "") << Node(node);
  }
  const CommandResult frames = RunCommand(Ctl(2, "-q frames " + finished + " --out " + (dir_ / "out").string()));
  EXPECT_EQ(frames.exit_code, 0) << frames.err;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "manifest.json"));
}

}  // namespace
}  // namespace mpm
