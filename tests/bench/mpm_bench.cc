// mpm_bench: engine throughput. Prints ms per substep (median), particle-substeps per second
// and the split into binning, P2G, grid update and G2P, for 1 and 2 threads, on
//   seed     scenes/seed.json (41,379 vertex particles, 128^3)
//   dam      scenes/dam-break.json (1,048,576 fluid particles: 64 x 128 x 128 at dx / 2, 256^3)
//   seed512  the seed scene's particles in a 512^3 domain of 4 m (same dx)
//   seed-late  the seed scene after --seed-frames frames (default 60: the fluid has splashed
//            over the floor, the costliest phase of the animation)
//   seed-anim  the whole 300-frame seed animation with 2 threads: total and mean per substep
//   seed+rock, seed-late+rock  the same states with a mesh collider added (spot.obj fitted
//            into 0.3 m, on the floor at the centre, where seed-late's fluid has spread): the
//            collider's cost per substep against the line before it; also prints the time
//            its signed distance field takes to build
//   materials  the seed scene's particles with every object made of one model in turn (elastic,
//            snow, fluid, viscous fluid, sand, plasticine, neo_hookean): the cost of a particle
//            of each model, and its ratio to an elastic one's in the same run
// Usage: mpm_bench [--scenario seed|seed-late|seed-anim|dam|seed512|rock|materials|all] [--warmup N]
//                  [--substeps N] [--threads 1,2] [--mesh-path DIR] [--scenes DIR]
//                  [--seed-frames N] [--state-cache FILE] [--split]
// By default P2G, the grid update and G2P run as one pass, as in the solver ("transfers");
// --split runs them as three stages so that P2G, grid update and G2P are timed apart.
// --state-cache keeps the seed-late starting state in FILE (a checkpoint): written when FILE is
// missing, read when present, so A/B runs of two builds skip the warm-up and start alike.
// "all" runs every scenario but seed-anim.
// Never asserts time; compare figures from one run on one machine.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "base/atomic_file.h"
#include "core/distance_grid.h"
#include "core/solver.h"
#include "core/validation.h"
#include "scene/scene_builder.h"
#include "scene/scene_json.h"
#include "session/checkpoint.h"

namespace {

struct Options {
  std::string scenario = "all";
  int warmup = 20;
  int substeps = 40;
  std::vector<int> threads{1, 2};
  std::vector<std::string> mesh_path;
  std::string scenes_dir = MPM_SCENES_DIR;
  int seed_frames = 60;  // frames run before measuring "seed-late"
  std::string state_cache;  // checkpoint of the seed-late start, reused when present
  bool split = false;       // time the grid update as its own stage
};

// "[bin B  p2g P  grid G  g2p Q ms]" with --split, else "[bin B  transfers P ms]" (ms).
std::string StageSplit(bool split, double bin, double p2g, double grid, double g2p) {
  char text[160];
  if (split)
    std::snprintf(text, sizeof text, "[bin %.3f  p2g %.3f  grid %.3f  g2p %.3f ms]", bin, p2g, grid, g2p);
  else
    std::snprintf(text, sizeof text, "[bin %.3f  transfers %.3f ms]", bin, p2g);
  return text;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Times `setup` for each thread count of opt; `ms`, when given, receives the median ms per
// substep of each.
int Run(const char* name, const mpm::SceneSetup& setup, const Options& opt,
        std::vector<double>* ms_out = nullptr) {
  if (mpm::Status s = mpm::ValidateModel(setup.model); !s.ok()) {
    std::fprintf(stderr, "%s: %s\n", name, s.ToString().c_str());
    return 1;
  }
  const double dt = setup.model.time_step.dt;
  for (int threads : opt.threads) {
    omp_set_num_threads(threads);
    mpm::State state = setup.state;
    mpm::Workspace ws;
    ws.fuse_transfers = !opt.split;
    mpm::SortParticlesByBlock(setup.model, &state, &ws);  // as AdvanceFrame does per frame
    for (int i = 0; i < opt.warmup; ++i)
      if (mpm::Status s = mpm::Step(setup.model, dt, &state, &ws); !s.ok()) {
        std::fprintf(stderr, "%s: %s\n", name, s.ToString().c_str());
        return 1;
      }
    std::vector<double> total, bin, p2g, grid, g2p;
    for (int i = 0; i < opt.substeps; ++i) {
      ws.times.Reset();
      if (mpm::Status s = mpm::Step(setup.model, dt, &state, &ws); !s.ok()) {
        std::fprintf(stderr, "%s: %s\n", name, s.ToString().c_str());
        return 1;
      }
      total.push_back(ws.times.total() * 1e3);
      bin.push_back(ws.times.bin * 1e3);
      p2g.push_back(ws.times.p2g * 1e3);
      grid.push_back(ws.times.grid * 1e3);
      g2p.push_back(ws.times.g2p * 1e3);
    }
    const double n = double(state.particles.size());
    const double ms = Median(total);
    if (ms_out) ms_out->push_back(ms);
    std::printf(
        "%-8s threads=%d particles=%.0f blocks=%d pblocks=%zu  %.3f ms/substep  %.2f M particle-substeps/s"
        "  %s\n",
        name, threads, n, ws.grid.num_blocks(), ws.grid.particle_blocks().size(), ms,
        n / (ms * 1e-3) / 1e6,
        StageSplit(opt.split, Median(bin), Median(p2g), Median(grid), Median(g2p)).c_str());
    std::fflush(stdout);
  }
  return 0;
}

// Reads a cached state; false (and a note) when there is none or it does not decode.
bool LoadCachedState(const std::string& path, mpm::State* state) {
  if (path.empty()) return false;
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (mpm::Status s = mpm::DecodeCheckpoint(std::move(bytes), path, state); !s.ok()) {
    std::fprintf(stderr, "mpm_bench: ignoring %s\n", s.ToString().c_str());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "mpm_bench: %s needs a value\n", a.c_str());
        std::exit(1);
      }
      return argv[++i];
    };
    if (a == "--scenario") opt.scenario = next();
    else if (a == "--warmup") opt.warmup = std::atoi(next().c_str());
    else if (a == "--substeps") opt.substeps = std::atoi(next().c_str());
    else if (a == "--mesh-path") opt.mesh_path.push_back(next());
    else if (a == "--scenes") opt.scenes_dir = next();
    else if (a == "--seed-frames") opt.seed_frames = std::atoi(next().c_str());
    else if (a == "--state-cache") opt.state_cache = next();
    else if (a == "--split") opt.split = true;
    else if (a == "--threads") {
      opt.threads.clear();
      std::stringstream s(next());
      for (std::string t; std::getline(s, t, ',');) opt.threads.push_back(std::atoi(t.c_str()));
    } else {
      std::fprintf(stderr, "mpm_bench: unknown argument %s\n", a.c_str());
      return 1;
    }
  }
  const bool all = opt.scenario == "all";
  auto wants = [&](const char* name) { return opt.scenario == name || (all && std::strcmp(name, "seed-anim") != 0); };
  int rc = 0;
  // Loads scenes/<file>; `scale_domain` > 1 enlarges the domain (same dx, same particles);
  // `edit`, when given, changes the scene before it is built.
  auto load = [&](const char* file, int scale_domain, mpm::SceneSetup* setup,
                  const std::function<void(mpm::v1::Scene*)>& edit = nullptr) {
    const std::string path = opt.scenes_dir + "/" + file;
    mpm::v1::Scene spec;
    mpm::Status s = mpm::LoadSceneFile(path, &spec);
    if (s.ok() && edit) edit(&spec);
    if (s.ok() && scale_domain > 1) {
      auto* d = spec.mutable_domain();
      d->mutable_extent()->set_x(d->extent().x() * scale_domain);
      d->mutable_extent()->set_y(d->extent().y() * scale_domain);
      d->mutable_extent()->set_z(d->extent().z() * scale_domain);
      d->set_resolution(d->resolution() * scale_domain);
    }
    mpm::SceneBuildOptions build;
    build.scene_dir = opt.scenes_dir;
    build.mesh_path = mpm::DefaultMeshPath(opt.scenes_dir, opt.mesh_path);
    std::vector<std::string> warnings;
    if (s.ok()) s = mpm::BuildScene(spec, build, setup, &warnings);
    if (!s.ok()) {
      std::fprintf(stderr, "mpm_bench: %s: %s\n", path.c_str(), s.ToString().c_str());
      std::exit(1);
    }
  };
  auto load_seed = [&](int resolution, mpm::SceneSetup* seed) { load("seed.json", resolution / 128, seed); };
  // The seed scene with a mesh collider on the floor (the "+rock" scenarios).
  auto load_rock = [&](mpm::SceneSetup* setup) {
    load("seed.json", 1, setup, [](mpm::v1::Scene* spec) {
      mpm::v1::Collider* c = spec->add_colliders();
      c->set_name("rock");
      c->mutable_mesh()->set_path("spot.obj");
      c->mutable_transform()->mutable_fit()->set_size(0.3);
      c->mutable_transform()->mutable_translation()->set_x(0.5);
      c->mutable_transform()->mutable_translation()->set_y(0.1);
      c->mutable_transform()->mutable_translation()->set_z(0.5);
    });
  };
  const bool rocks = all || opt.scenario == "rock";  // "rock": seed, seed-late and their +rock
  for (const char* name : {"seed", "seed512", "seed-late"}) {
    const bool with_rock = rocks && std::strcmp(name, "seed512") != 0;
    if (!wants(name) && !with_rock) continue;
    mpm::SceneSetup seed;
    load_seed(std::strcmp(name, "seed512") == 0 ? 512 : 128, &seed);
    if (std::strcmp(name, "seed-late") == 0 && !LoadCachedState(opt.state_cache, &seed.state)) {
      mpm::Workspace ws;
      for (int f = 0; f < opt.seed_frames; ++f)
        if (mpm::Status s = mpm::AdvanceFrame(seed.model, &seed.state, &ws); !s.ok()) return 1;
      if (!opt.state_cache.empty())
        if (mpm::Status s = mpm::WriteFileAtomic(opt.state_cache, mpm::EncodeCheckpoint(seed.state));
            !s.ok())
          std::fprintf(stderr, "mpm_bench: %s\n", s.ToString().c_str());
    }
    rc |= Run(name, seed, opt);
    if (with_rock) {
      mpm::SceneSetup rock;
      const auto t0 = std::chrono::steady_clock::now();
      load_rock(&rock);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const mpm::DistanceGrid& field = *rock.model.colliders.back().distance;
      std::printf("rock: seed scene + mesh collider built in %.3f s (field %dx%dx%d bricks, %.1f MiB)\n",
                  secs, field.bricks.x(), field.bricks.y(), field.bricks.z(),
                  double(field.bytes()) / (1 << 20));
      rock.state = seed.state;
      rc |= Run((std::string(name) + "+rock").c_str(), rock, opt);
    }
  }
  if (wants("seed-anim")) {
    mpm::SceneSetup seed;
    load_seed(128, &seed);
    omp_set_num_threads(opt.threads.back());
    mpm::Workspace ws;
    ws.fuse_transfers = !opt.split;
    const auto t0 = std::chrono::steady_clock::now();
    for (int f = 0; f < 300; ++f)
      if (mpm::Status s = mpm::AdvanceFrame(seed.model, &seed.state, &ws); !s.ok()) return 1;
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double per = 1e3 / double(ws.times.substeps);  // s in total -> ms per substep
    std::printf("seed-anim threads=%d 300 frames, %lld substeps in %.1f s: %.3f ms/substep mean  %s\n",
                opt.threads.back(), static_cast<long long>(seed.state.substep), secs,
                1e3 * secs / double(seed.state.substep),
                StageSplit(opt.split, per * ws.times.bin, per * ws.times.p2g, per * ws.times.grid,
                           per * ws.times.g2p).c_str());
  }
  if (wants("materials")) {
    // Every object of the seed scene made of the built-in material `model` (or "honey", a fluid
    // with viscosity 0.05 Pa s, below its fixed dt's bound): same particles, same substeps.
    std::vector<double> elastic_ms;
    for (const char* model : {"elastic", "snow", "fluid", "honey", "sand", "plasticine", "neo_hookean"}) {
      mpm::SceneSetup setup;
      load("seed.json", 1, &setup, [&](mpm::v1::Scene* spec) {
        mpm::v1::Material* honey = spec->add_materials();
        honey->set_name("honey");
        honey->mutable_fluid()->set_viscosity(0.05);
        for (mpm::v1::Object& o : *spec->mutable_objects()) {
          o.set_material(model);
          o.clear_material_overrides();
        }
      });
      std::vector<double> ms;
      rc |= Run((std::string("mat-") + model).c_str(), setup, opt, &ms);
      if (elastic_ms.empty()) elastic_ms = ms;
      for (std::size_t t = 0; t < ms.size() && t < elastic_ms.size(); ++t)
        std::printf("  %s threads=%d: %.2f x an elastic particle's cost\n", model, opt.threads[t],
                    ms[t] / elastic_ms[t]);
    }
  }
  if (wants("dam")) {
    mpm::SceneSetup dam;
    load("dam-break.json", 1, &dam);
    rc |= Run("dam", dam, opt);
  }
  return rc;
}
