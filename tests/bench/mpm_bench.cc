// mpm_bench: engine throughput. Prints ms per substep (median), particle-substeps per second
// and the split into binning, P2G, grid update and G2P, for 1 and 2 threads, on
//   seed     the seed scene (41,379 vertex particles, 128^3)
//   dam      a 1M-particle fluid dam break (64 x 128 x 128 particles at dx / 2, 256^3)
//   seed512  the seed scene's particles in a 512^3 domain (same dx)
// Usage: mpm_bench [--scenario seed|dam|seed512|all] [--warmup N] [--substeps N]
//                  [--threads 1,2] [--mesh-dir DIR]
// Never asserts time; compare figures from one run on one machine.
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "core/solver.h"
#include "core/validation.h"
#include "scene/builtin_scenes.h"

namespace {

struct Options {
  std::string scenario = "all";
  int warmup = 20;
  int substeps = 40;
  std::vector<int> threads{1, 2};
  std::string mesh_dir;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

int Run(const char* name, const mpm::SceneSetup& setup, const Options& opt) {
  if (mpm::Status s = mpm::ValidateModel(setup.model); !s.ok()) {
    std::fprintf(stderr, "%s: %s\n", name, s.ToString().c_str());
    return 1;
  }
  const double dt = setup.model.time_step.dt;
  for (int threads : opt.threads) {
    omp_set_num_threads(threads);
    mpm::State state = setup.state;
    mpm::Workspace ws;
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
    std::printf(
        "%-8s threads=%d particles=%.0f blocks=%d  %.3f ms/substep  %.2f M particle-substeps/s"
        "  [bin %.3f  p2g %.3f  grid %.3f  g2p %.3f ms]\n",
        name, threads, n, ws.grid.num_blocks(), ms, n / (ms * 1e-3) / 1e6, Median(bin),
        Median(p2g), Median(grid), Median(g2p));
    std::fflush(stdout);
  }
  return 0;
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
    else if (a == "--mesh-dir") opt.mesh_dir = next();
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
  int rc = 0;
  if (all || opt.scenario == "seed" || opt.scenario == "seed512") {
    const std::string dir = mpm::SeedMeshDir(opt.mesh_dir);
    for (int res : {128, 512}) {
      if (!all && opt.scenario != (res == 128 ? "seed" : "seed512")) continue;
      mpm::SceneSetup seed;
      if (mpm::Status s = mpm::SeedScene(dir, &seed, res); !s.ok()) {
        std::fprintf(stderr, "mpm_bench: %s\n", s.ToString().c_str());
        return 1;
      }
      rc |= Run(res == 128 ? "seed" : "seed512", seed, opt);
    }
  }
  if (all || opt.scenario == "dam") rc |= Run("dam", mpm::DamBreak({64, 128, 128}, 256), opt);
  return rc;
}
