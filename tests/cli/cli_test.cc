// mpmctl against a real mpmd process on loopback: every subcommand, identical files from
// `run` and `submit --out`, a resumed `frames`, and the one-line errors with their exit codes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <vector>

#include "support/process.h"

namespace mpm {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using testing::CommandResult;
using testing::Process;
using testing::RunCommand;

const std::string kMpmd = MPMD_PATH;
const std::string kMpmctl = MPMCTL_PATH;

// A small scene: an elastic box and a fluid box falling in a 24^3 box; meshes and attributes.
std::string SmallScene(int frames) {
  return R"({
  "name": "cli-test",
  "domain": {"extent": {"x": 1, "y": 1, "z": 1}, "resolution": 24},
  "time": {"frames": )" + std::to_string(frames) + R"(, "cfl": {}},
  "objects": [
    {"name": "jelly", "material": "elastic", "box": {"size": {"x": 0.2, "y": 0.2, "z": 0.2}},
     "transform": {"translation": {"x": 0.3, "y": 0.5, "z": 0.5}}},
    {"name": "water", "material": "fluid", "box": {"size": {"x": 0.2, "y": 0.3, "z": 0.2}},
     "transform": {"translation": {"x": 0.7, "y": 0.4, "z": 0.5}}}
  ],
  "output": {"attributes": ["VELOCITY", "MATERIAL", "OBJECT"], "meshing": true, "mesh_resolution": 48}
})";
}

std::map<std::string, std::string> ReadTree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files[e.path().filename().string()] = testing::ReadAll(e.path());
  return files;
}

class CliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("mpm_cli_test_" + std::to_string(getpid())));
    fs::create_directories(*dir_);
    std::ofstream(*dir_ / "tokens") << "# test tokens\nalice-token-0123456789 alice\nbob-token-0123456789abc bob\n";
    port_ = testing::FreePort();
    // --admission-wait-ms: a refused scene is submit's error even on a loaded machine.
    // --require-session-metadata: every session-scoped call of mpmctl must name its session in
    // x-mpm-session (for a balancer), or the daemon refuses it.
    daemon_ = new Process({kMpmd, "--listen", "127.0.0.1:" + std::to_string(port_), "--auth-tokens",
                           (*dir_ / "tokens").string(), "--admission-wait-ms", "20000",
                           "--require-session-metadata", "--log-level", "warning"},
                          (*dir_ / "mpmd.log").string());
    for (int i = 0; i < 100; ++i) {
      if (RunCommand(Ctl("health")).exit_code == 0) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    FAIL() << "mpmd did not become healthy: " << testing::ReadAll(*dir_ / "mpmd.log");
  }
  static void TearDownTestSuite() {
    delete daemon_;
    fs::remove_all(*dir_);
    delete dir_;
  }

  // An mpmctl command line against the test daemon as alice.
  static std::string Ctl(const std::string& args, const std::string& token = "alice-token-0123456789") {
    return kMpmctl + " --server 127.0.0.1:" + std::to_string(port_) + " --token " + token + " " + args;
  }
  static fs::path Scene(const std::string& name, int frames) {
    const fs::path p = *dir_ / (name + ".json");
    std::ofstream(p) << SmallScene(frames);
    return p;
  }
  // Submits and returns the session id from --json output.
  static std::string Submit(const std::string& args) {
    const CommandResult r = RunCommand(Ctl("--json submit " + args));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::smatch m;
    EXPECT_TRUE(std::regex_search(r.out, m, std::regex("\"id\":\"(s-[0-9a-z-]+)\""))) << r.out;
    return m.size() > 1 ? m[1].str() : "";
  }

  static fs::path* dir_;
  static int port_;
  static Process* daemon_;
};

fs::path* CliTest::dir_ = nullptr;
int CliTest::port_ = 0;
Process* CliTest::daemon_ = nullptr;

TEST_F(CliTest, HealthAndVersion) {
  CommandResult r = RunCommand(Ctl("health"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("SERVING"));
  r = RunCommand(Ctl("--json health"));
  EXPECT_THAT(r.out, HasSubstr("\"status\":\"SERVING\""));
  r = RunCommand(kMpmctl + " version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, MatchesRegex("mpmctl [0-9]+\\.[0-9]+\\.[0-9]+\n"));
}

TEST_F(CliTest, SubmitWatchStatusList) {
  const std::string id = Submit(Scene("watch", 6).string() + " --label team=cli --label run=1");
  ASSERT_FALSE(id.empty());
  CommandResult r = RunCommand(Ctl("watch " + id));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("7/7 frames"));  // plain lines (not a terminal)
  EXPECT_THAT(r.out, HasSubstr("COMPLETED"));
  r = RunCommand(Ctl("status " + id));
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("state: COMPLETED"));
  EXPECT_THAT(r.out, HasSubstr("label: team=cli"));
  EXPECT_THAT(r.out, HasSubstr("object: jelly (elastic, elastic,"));
  r = RunCommand(Ctl("--json status " + id));
  EXPECT_THAT(r.out, HasSubstr("\"state\":\"COMPLETED\""));
  r = RunCommand(Ctl("list --state COMPLETED"));
  EXPECT_THAT(r.out, HasSubstr(id));
  r = RunCommand(Ctl("list --state RUNNING"));
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr(id)));
  r = RunCommand(Ctl("list --state SLEEPING"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--state"));
  // Another client sees nothing of alice's.
  r = RunCommand(Ctl("status " + id, "bob-token-0123456789abc"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("NOT_FOUND"));
  EXPECT_EQ(RunCommand(Ctl("delete " + id)).exit_code, 0);
  r = RunCommand(Ctl("status " + id));
  EXPECT_EQ(r.exit_code, 2);
}

TEST_F(CliTest, PauseResumeCancelDelete) {
  const std::string id = Submit(Scene("control", 400).string() + " --paused");
  CommandResult r = RunCommand(Ctl("status " + id));
  EXPECT_THAT(r.out, HasSubstr("state: PAUSED"));
  r = RunCommand(Ctl("resume " + id));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::AnyOf(HasSubstr("RUNNING"), HasSubstr("BUILDING"), HasSubstr("QUEUED")));
  r = RunCommand(Ctl("pause " + id));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("PAUSED"));
  r = RunCommand(Ctl("cancel " + id));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("CANCELLED"));
  // Watching a cancelled session ends with exit code 3; cancelling it again is refused.
  EXPECT_EQ(RunCommand(Ctl("watch " + id)).exit_code, 3);
  r = RunCommand(Ctl("cancel " + id));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("FAILED_PRECONDITION"));
  r = RunCommand(Ctl("--json delete " + id));
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr(id));
}

TEST_F(CliTest, RunAndSubmitWriteIdenticalFiles) {
  const fs::path scene = Scene("same", 5);
  const fs::path local = *dir_ / "same_run", remote = *dir_ / "same_submit";
  CommandResult r = RunCommand(Ctl("-q run " + scene.string() + " --out " + local.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCommand(Ctl("submit " + scene.string() + " --watch --out " + remote.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = ReadTree(local), b = ReadTree(remote);
  // 6 frames x (particles + 2 meshes) + manifest.
  EXPECT_EQ(a.size(), 6u * 3 + 1);
  EXPECT_TRUE(a.count("frame_0005_jelly.obj"));
  EXPECT_TRUE(a.count("frame_0005_particles.ply"));
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs";
  }
}

// A jelly box without meshing between a box collider moving at (-0.5, 0, 0) m/s, a floor
// plane and a sphere that is not shown.
std::string ColliderScene(int frames) {
  return R"({
  "name": "cli-colliders",
  "domain": {"extent": {"x": 1, "y": 1, "z": 1}, "resolution": 24},
  "time": {"frames": )" + std::to_string(frames) + R"(, "frame_duration": 0.01, "cfl": {}},
  "objects": [
    {"name": "jelly", "material": "elastic", "box": {"size": {"x": 0.2, "y": 0.2, "z": 0.2}},
     "transform": {"translation": {"x": 0.4, "y": 0.5, "z": 0.5}}}
  ],
  "colliders": [
    {"name": "pusher", "box": {"size": {"x": 0.1, "y": 0.1, "z": 0.1}},
     "transform": {"translation": {"x": 0.8, "y": 0.5, "z": 0.5}}, "motion": {"velocity": {"x": -0.5}}},
    {"name": "floor", "plane": {"point": {"y": 0.1}, "normal": {"y": 1}}},
    {"name": "hidden", "sphere": {"radius": 0.05}, "transform": {"translation": {"x": 0.5, "y": 0.9, "z": 0.5}},
     "output_mesh": false}
  ]
})";
}

// The "v x y z" lines of an OBJ file.
std::vector<std::array<double, 3>> ObjVertices(const std::string& text) {
  std::vector<std::array<double, 3>> v;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::array<double, 3> x{};
    if (std::sscanf(line.c_str(), "v %lf %lf %lf", &x[0], &x[1], &x[2]) == 3) v.push_back(x);
  }
  return v;
}

TEST_F(CliTest, CollidersSurfacesAreWrittenByRunSubmitAndFramesMeshes) {
  const fs::path scene = *dir_ / "colliders.json";
  std::ofstream(scene) << ColliderScene(4);
  const fs::path local = *dir_ / "colliders_run", remote = *dir_ / "colliders_submit";
  CommandResult r = RunCommand(Ctl("-q run " + scene.string() + " --out " + local.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = ReadTree(local);
  // 5 frames x (particles + pusher + floor) + manifest; no file of the hidden sphere.
  EXPECT_EQ(a.size(), 5u * 3 + 1);
  ASSERT_TRUE(a.count("frame_0000_pusher.obj"));
  ASSERT_TRUE(a.count("frame_0004_floor.obj"));
  EXPECT_FALSE(a.count("frame_0000_hidden.obj"));
  EXPECT_THAT(a.at("manifest.json"), HasSubstr(R"("colliders": [
    {
      "name": "pusher",
      "shape": "box"
    },
    {
      "name": "floor",
      "shape": "plane"
    }
  ])"));
  // The box moved by v t = (-0.5 m/s) (0.04 s) in x.
  const auto v0 = ObjVertices(a.at("frame_0000_pusher.obj")), v4 = ObjVertices(a.at("frame_0004_pusher.obj"));
  // The box's 24 vertices (4 per face for its flat normals, collider_surface.h), as its PLY and
  // GLB have them: the OBJ writer keeps the mesh's vertices (obj_writer.h).
  ASSERT_EQ(v0.size(), 24u);
  ASSERT_EQ(v4.size(), 24u);
  for (std::size_t i = 0; i < v0.size(); ++i) {
    EXPECT_NEAR(v4[i][0], v0[i][0] - 0.02, 1e-5);
    EXPECT_NEAR(v4[i][1], v0[i][1], 1e-6);
  }
  for (const auto& x : ObjVertices(a.at("frame_0002_floor.obj"))) EXPECT_NEAR(x[1], 0.1, 1e-6);
  // The daemon streams the same surfaces: submit --out gives the same files byte for byte.
  r = RunCommand(Ctl("submit " + scene.string() + " --watch --out " + remote.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadTree(remote), a);
  // frames --meshes of a session without meshing: the colliders' surfaces alone.
  const std::string id = Submit(scene.string());
  ASSERT_EQ(RunCommand(Ctl("watch " + id)).exit_code, 0);
  const fs::path meshes = *dir_ / "colliders_meshes";
  r = RunCommand(Ctl("frames " + id + " --meshes --out " + meshes.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = ReadTree(meshes);
  EXPECT_EQ(m.size(), 5u * 2 + 1);
  EXPECT_EQ(m.at("frame_0003_pusher.obj"), a.at("frame_0003_pusher.obj"));
  EXPECT_FALSE(m.count("frame_0003_particles.ply"));
  r = RunCommand(Ctl("status " + id));
  EXPECT_THAT(r.out, HasSubstr("collider: pusher (box)\ncollider: floor (plane)\ncollider: hidden (sphere, not shown)\n"));
}

TEST_F(CliTest, InterruptedFramesResumesWithOnlyTheMissing) {
  const std::string id = Submit(Scene("resume", 16).string());
  ASSERT_EQ(RunCommand(Ctl("watch " + id)).exit_code, 0);
  const fs::path out = *dir_ / "resume_out";
  // A first fetch of frames 0..5, then damage one file: a rerun fetches exactly the rest.
  CommandResult r = RunCommand(Ctl("frames " + id + " --out " + out.string() + " --to 5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote 6 frames"));
  const auto kept_time = fs::last_write_time(out / "frame_0001_particles.ply");
  std::ofstream(out / "frame_0003_water.obj", std::ios::app) << "garbage";
  r = RunCommand(Ctl("frames " + id + " --out " + out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote 12 frames to " + out.string() + " (5 already there)"));
  EXPECT_EQ(fs::last_write_time(out / "frame_0001_particles.ply"), kept_time);
  r = RunCommand(Ctl("frames " + id + " --out " + out.string()));
  EXPECT_THAT(r.out, HasSubstr("wrote 0 frames to " + out.string() + " (17 already there)"));
  // The resumed folder equals one fetched in one go.
  const fs::path whole = *dir_ / "resume_whole";
  ASSERT_EQ(RunCommand(Ctl("frames " + id + " --out " + whole.string())).exit_code, 0);
  EXPECT_EQ(ReadTree(out), ReadTree(whole));
}

TEST_F(CliTest, KilledFramesResumes) {
  const std::string id = Submit(Scene("killed", 40).string());
  const fs::path out = *dir_ / "killed_out";
  {
    Process fetch({kMpmctl, "--server", "127.0.0.1:" + std::to_string(port_), "--token",
                   "alice-token-0123456789", "frames", id, "--out", out.string()});
    // Kill it once frames 0..4 are complete (frame 5's first file follows frame 4's manifest).
    for (int i = 0; i < 600 && !fs::exists(out / "frame_0005_particles.ply"); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    fetch.Kill(SIGKILL);
  }
  ASSERT_TRUE(fs::exists(out / "frame_0005_particles.ply"));
  CommandResult r = RunCommand(Ctl("frames " + id + " --out " + out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("wrote ([0-9]+) frames to .* \\(([0-9]+) already there\\)"))) << r.out;
  EXPECT_GE(std::stoi(m[2]), 5);
  EXPECT_EQ(std::stoi(m[1]) + std::stoi(m[2]), 41);
  for (int f = 0; f <= 40; ++f) {
    char name[64];
    std::snprintf(name, sizeof(name), "frame_%04d_particles.ply", f);
    EXPECT_TRUE(fs::exists(out / name)) << name;
  }
}

TEST_F(CliTest, SubmitRefusesUnknownEnumValuesBeforeSending) {
  const fs::path scene = *dir_ / "enum.json";
  std::ofstream(scene) << R"({"name": "enum", "domain": {"walls": {"behavior": 7}}, "output": {"attributes": [99]},
    "objects": [{"name": "a", "material": "fluid", "box": {"size": {"x": 0.1, "y": 0.1, "z": 0.1}}}]})";
  // A server that is not there: the refusal comes before any connection is tried.
  CommandResult r = RunCommand(kMpmctl + " --server 127.0.0.1:1 --timeout 3 submit " + scene.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "mpmctl submit: " + scene.string() +
                       ": domain.walls.behavior: 7 is not a known WallBehavior;"
                       "output.attributes[0]: 99 is not a known Attribute\n");
  r = RunCommand(Ctl("submit " + scene.string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("is not a known WallBehavior"));
}

TEST_F(CliTest, ClearErrorsAndExitCodes) {
  CommandResult r = RunCommand(Ctl("submit /nonexistent/scene.json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, MatchesRegex("mpmctl submit: [^\n]*/nonexistent/scene.json[^\n]*\n"));
  const fs::path bad = *dir_ / "bad.json";
  std::ofstream(bad) << "{\"name\": \"bad\", \"domain\": ";
  r = RunCommand(Ctl("submit " + bad.string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, MatchesRegex("mpmctl submit: [^\n]*bad.json[^\n]*\n"));
  // A scene the daemon refuses: INVALID_ARGUMENT naming the field, on one line.
  const fs::path invalid = *dir_ / "invalid.json";
  std::ofstream(invalid) << R"({"name": "x", "domain": {"resolution": 0}, "objects": [
    {"name": "a", "material": "lava", "box": {"size": {"x": 0.1, "y": 0.1, "z": 0.1}}}]})";
  r = RunCommand(Ctl("submit " + invalid.string()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, MatchesRegex("mpmctl submit: INVALID_ARGUMENT: [^\n]*\n"));
  EXPECT_THAT(r.err, HasSubstr("lava"));
  r = RunCommand(kMpmctl + " --server 127.0.0.1:1 --timeout 3 list");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, MatchesRegex("mpmctl list: UNAVAILABLE: [^\n]*\n"));
  r = RunCommand(Ctl("list", "wrong-token-0123456789"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, MatchesRegex("mpmctl list: UNAUTHENTICATED: [^\n]*\n"));
  r = RunCommand(kMpmctl + " --server 127.0.0.1:" + std::to_string(port_) + " list");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("UNAUTHENTICATED"));
  r = RunCommand(Ctl("frobnicate"));
  EXPECT_EQ(r.exit_code, 1);
  r = RunCommand(Ctl("status"));
  EXPECT_EQ(r.exit_code, 1);
}

}  // namespace
}  // namespace mpm

namespace mpm {
namespace {

// One object of each model beyond the seed's: mpmctl status and the manifest name them.
TEST_F(CliTest, StatusAndManifestNameTheNewMaterialModels) {
  const fs::path scene = *dir_ / "models.json";
  std::ofstream(scene) << R"({
  "name": "cli-models",
  "domain": {"resolution": 24},
  "time": {"frames": 2, "cfl": {}},
  "materials": [{"name": "honey", "fluid": {"viscosity": 0.05}},
                {"name": "clay", "plasticine": {"yield_stress": 50}}],
  "objects": [
    {"name": "pile", "material": "sand", "box": {"size": {"x": 0.2, "y": 0.2, "z": 0.2}},
     "transform": {"translation": {"x": 0.3, "y": 0.3, "z": 0.5}}},
    {"name": "lump", "material": "clay", "box": {"size": {"x": 0.2, "y": 0.2, "z": 0.2}},
     "transform": {"translation": {"x": 0.7, "y": 0.3, "z": 0.5}}},
    {"name": "ball", "material": "neo_hookean", "sphere": {"radius": 0.1},
     "transform": {"translation": {"x": 0.3, "y": 0.7, "z": 0.5}}},
    {"name": "drop", "material": "honey", "sphere": {"radius": 0.1},
     "transform": {"translation": {"x": 0.7, "y": 0.7, "z": 0.5}}}
  ]
})";
  const std::string id = Submit(scene.string());
  ASSERT_FALSE(id.empty());
  CommandResult r = RunCommand(Ctl("watch " + id));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = RunCommand(Ctl("status " + id));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("object: pile (sand, sand,"));
  EXPECT_THAT(r.out, HasSubstr("object: lump (clay, plasticine,"));
  EXPECT_THAT(r.out, HasSubstr("object: ball (neo_hookean, neo_hookean,"));
  EXPECT_THAT(r.out, HasSubstr("object: drop (honey, fluid,"));
  const fs::path out = *dir_ / "models_frames";
  r = RunCommand(Ctl("-q frames " + id + " --out " + out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string manifest = testing::ReadAll(out / "manifest.json");
  for (const char* type : {"sand", "plasticine", "neo_hookean", "fluid"})
    EXPECT_THAT(manifest, HasSubstr(std::string("\"material_type\": \"") + type + "\"")) << type;
  EXPECT_THAT(manifest, HasSubstr(R"("name": "clay",
      "type": "plasticine")"));
}

}  // namespace
}  // namespace mpm
