// surface_bench: particles -> meshes (density splat + marching cubes, smoothing optional).
// Prints, per scenario and thread count, the meshes' particles, vertices and triangles, and
// the median / min ms per frame over --reps repetitions (after 2 warm-up frames), the median
// CPU ms per frame (all threads; on a busy machine it excludes the waits for a core), and the
// split into group sort, splat, marching cubes and smoothing (medians of wall time). Scenarios:
//   seed       scenes/seed.json at t = 0: 3 objects (41,379 vertex particles), one mesh per
//              object at the scene's mesh_resolution (176) and iso_level (0.125)
//   seed-late  the same after --seed-frames frames of simulation (default 60)
//   ball       ~560k particles (radius 0.2 at the centre of the unit cube, lattice spacing
//              1/256), one mesh at 256^3
//   export     not meshing but writing: a radius 0.36 lattice ball (3.3M particles) meshed
//              once at 256^3 (~164k vertices, ~328k triangles), then EncodeMesh to OBJ, PLY
//              and GLB: median / min ms and median CPU ms over --reps encodes (after 1
//              warm-up; each into a new string, as WriteMesh does) and the bytes
// Usage: surface_bench [--scenario seed|seed-late|ball|export|all] [--reps N] [--threads 1,2]
//                      [--smoothing N] [--mesh-path DIR] [--scenes DIR] [--seed-frames N]
// Meshes are looked up as mpm_bench does (--mesh-path, $MPM_MESH_PATH, ../shared/meshes);
// $MPM_MESH_DIR is added to the path. The first line is the CPU model. Never asserts time;
// compare figures from one run.
#include <omp.h>

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "bench_common.h"
#include "core/solver.h"
#include "export/mesh_export.h"
#include "scene/scene_builder.h"
#include "scene/scene_json.h"
#include "surface/mesh_measure.h"
#include "surface/mesher.h"

namespace {

struct Options {
  std::string scenario = "all";
  int reps = 20;
  std::vector<int> threads{1, 2};
  int smoothing = 0;
  std::vector<std::string> mesh_path;
  std::string scenes_dir = MPM_SCENES_DIR;
  int seed_frames = 60;
  std::vector<std::string> kernels{"particles", "seed"};
};

// CPU seconds used by this process (all threads): on a busy shared machine the wall time
// includes waiting for a core, this does not.
double CpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

using mpm::bench::Median;

struct Input {
  mpm::Vec3 extent;
  mpm::MesherOptions mesher;
  std::vector<mpm::Vec3> x;
  std::vector<std::uint16_t> group;  // empty: one mesh of all particles
  int groups = 1;
  std::vector<std::string> names;
};

const char* KernelName(mpm::SurfaceKernel k) {
  return k == mpm::SurfaceKernel::kSeed ? "seed" : k == mpm::SurfaceKernel::kAnisotropic ? "aniso" : "particles";
}

void RunKernel(const char* name, const Input& in, const Options& opt) {
  for (int threads : opt.threads) {
    omp_set_num_threads(threads);
    mpm::Mesher mesher(in.extent, in.mesher);
    std::vector<mpm::SurfaceMesh> meshes(in.groups);
    std::vector<double> total, cpu, sort, splat, resample, mc, smooth;
    for (int r = 0; r < opt.reps + 2; ++r) {
      const double t0 = omp_get_wtime(), c0 = CpuSeconds();
      if (in.group.empty())
        mesher.Build(in.x, &meshes[0]);
      else
        mesher.BuildGroups(in.x, in.group, in.groups, &meshes);
      const double t = omp_get_wtime() - t0, c = CpuSeconds() - c0;
      if (r < 2) continue;  // warm-up: first touch of every buffer
      total.push_back(t * 1e3);
      cpu.push_back(c * 1e3);
      sort.push_back(mesher.times().group_sort * 1e3);
      splat.push_back(mesher.times().splat * 1e3);
      resample.push_back(mesher.times().resample * 1e3);
      mc.push_back(mesher.times().marching_cubes * 1e3);
      smooth.push_back(mesher.times().smoothing * 1e3);
    }
    std::printf("%-9s %-9s threads=%d resolution=%d  median %.3f ms  min %.3f ms  cpu %.3f ms"
                "  [sort %.3f  splat %.3f  resample %.3f  mc %.3f  smooth %.3f ms]\n",
                name, KernelName(in.mesher.kernel),
                threads, in.mesher.resolution, Median(total),
                *std::min_element(total.begin(), total.end()), Median(cpu), Median(sort),
                Median(splat), Median(resample), Median(mc), Median(smooth));
    if (threads == opt.threads.front())
      for (int g = 0; g < in.groups; ++g) {
        const std::size_t particles =
            in.group.empty() ? in.x.size()
                             : std::count(in.group.begin(), in.group.end(), std::uint16_t(g));
        const mpm::MeshMeasure m = mpm::Measure(meshes[g]);
        std::printf("    %-10s particles=%zu vertices=%zu triangles=%zu area=%.6g volume=%.6g"
                    " components=%zu\n", in.names[g].c_str(), particles, meshes[g].vertices.size(),
                    meshes[g].triangles.size(), m.area, m.volume, m.components);
      }
    std::fflush(stdout);
  }
}

// Each kernel of --kernels in turn, the same input.
void Run(const char* name, Input in, const Options& opt) {
  for (const std::string& k : opt.kernels) {
    in.mesher.kernel = k == "seed"          ? mpm::SurfaceKernel::kSeed
                       : k == "anisotropic" ? mpm::SurfaceKernel::kAnisotropic
                                            : mpm::SurfaceKernel::kParticles;
    RunKernel(name, in, opt);
  }
}

bool LoadSeed(const Options& opt, int frames, Input* in) {
  const std::string path = opt.scenes_dir + "/seed.json";
  mpm::v1::Scene spec;
  mpm::Status s = mpm::LoadSceneFile(path, &spec);
  mpm::SceneBuildOptions build;
  build.scene_dir = opt.scenes_dir;
  build.mesh_path = mpm::DefaultMeshPath(opt.scenes_dir, opt.mesh_path);
  mpm::SceneSetup setup;
  std::vector<std::string> warnings;
  if (s.ok()) s = mpm::BuildScene(spec, build, &setup, &warnings);
  mpm::Workspace ws;
  for (int f = 0; s.ok() && f < frames; ++f) s = mpm::AdvanceFrame(setup.model, &setup.state, &ws);
  if (!s.ok()) {
    std::fprintf(stderr, "surface_bench: %s: %s\n", path.c_str(), s.ToString().c_str());
    return false;
  }
  in->extent = setup.model.Extent();
  in->mesher.resolution = setup.output.mesh_resolution;
  in->mesher.iso_level = setup.output.iso_level;
  in->mesher.smoothing_iterations = opt.smoothing;
  in->x = setup.state.particles.x;
  in->group = setup.state.particles.object;
  in->groups = static_cast<int>(setup.object_names.size());
  in->mesher.group_spacing = mpm::GroupSpacing(setup.state.particles.vol0, in->group, in->groups);
  in->names = setup.object_names;
  return true;
}

// Particles on the lattice of `spacing` inside a ball of `radius` at the centre of the unit
// cube, meshed at `resolution`^3.
Input LatticeBall(double radius, double spacing, int resolution, const Options& opt) {
  Input in;
  in.extent = mpm::Vec3(1, 1, 1);
  in.mesher.resolution = resolution;
  in.mesher.smoothing_iterations = opt.smoothing;
  in.mesher.particle_spacing = spacing;
  const int n = static_cast<int>(radius / spacing);
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k)
        if ((i * i + j * j + k * k) * spacing * spacing <= radius * radius)
          in.x.push_back(mpm::Vec3(mpm::Real(0.5 + i * spacing), mpm::Real(0.5 + j * spacing),
                                   mpm::Real(0.5 + k * spacing)));
  in.names = {"ball"};
  return in;
}

// The export scenario: one mesh of `in`, encoded in every format --reps times on this thread.
void RunExport(const Input& in, const Options& opt) {
  mpm::Mesher mesher(in.extent, in.mesher);
  mpm::SurfaceMesh mesh;
  mesher.Build(in.x, &mesh);
  std::printf("export    particles=%zu vertices=%zu triangles=%zu\n", in.x.size(),
              mesh.vertices.size(), mesh.triangles.size());
  for (mpm::MeshFormat format : {mpm::MeshFormat::kObj, mpm::MeshFormat::kPly, mpm::MeshFormat::kGlb}) {
    std::string bytes;
    std::vector<double> ms, cpu;
    for (int r = 0; r < opt.reps + 1; ++r) {
      bytes = std::string();  // a new string each time, as WriteMesh has
      const double t0 = omp_get_wtime(), c0 = CpuSeconds();
      const mpm::Status s = mpm::EncodeMesh(mesh, format, "ball", "fluid", &bytes);
      const double t = omp_get_wtime() - t0, c = CpuSeconds() - c0;
      if (!s.ok()) {
        std::fprintf(stderr, "surface_bench: %s\n", s.ToString().c_str());
        std::exit(1);
      }
      if (r == 0) continue;  // warm-up
      ms.push_back(t * 1e3);
      cpu.push_back(c * 1e3);
    }
    std::printf("    %-4s median %.3f ms  min %.3f ms  cpu %.3f ms  bytes=%zu  (reps=%d)\n",
                std::string(mpm::MeshFormatName(format)).c_str(), Median(ms),
                *std::min_element(ms.begin(), ms.end()), Median(cpu), bytes.size(), opt.reps);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "surface_bench: %s needs a value\n", a.c_str());
        std::exit(1);
      }
      return argv[++i];
    };
    if (a == "--scenario") opt.scenario = next();
    else if (a == "--reps") opt.reps = std::max(1, std::atoi(next().c_str()));
    else if (a == "--smoothing") opt.smoothing = std::atoi(next().c_str());
    else if (a == "--mesh-path") opt.mesh_path.push_back(next());
    else if (a == "--scenes") opt.scenes_dir = next();
    else if (a == "--seed-frames") opt.seed_frames = std::atoi(next().c_str());
    else if (a == "--kernels") {
      opt.kernels.clear();
      std::stringstream s(next());
      for (std::string k; std::getline(s, k, ',');) opt.kernels.push_back(k);
    } else if (a == "--threads") {
      opt.threads.clear();
      std::stringstream s(next());
      for (std::string t; std::getline(s, t, ',');) opt.threads.push_back(std::atoi(t.c_str()));
    } else {
      std::fprintf(stderr, "surface_bench: unknown argument %s\n", a.c_str());
      return 1;
    }
  }
  if (const char* dir = std::getenv("MPM_MESH_DIR")) opt.mesh_path.push_back(dir);
  mpm::bench::PrintCpuModel();
  auto wants = [&](const char* name) { return opt.scenario == "all" || opt.scenario == name; };
  int rc = 0;
  if (wants("seed")) {
    Input in;
    if (LoadSeed(opt, 0, &in)) Run("seed", in, opt); else rc = 1;
  }
  if (wants("seed-late")) {
    Input in;
    if (LoadSeed(opt, opt.seed_frames, &in)) Run("seed-late", in, opt); else rc = 1;
  }
  if (wants("ball")) Run("ball", LatticeBall(0.2, 1.0 / 256, 256, opt), opt);
  if (wants("export")) RunExport(LatticeBall(0.36, 1.0 / 256, 256, opt), opt);
  return rc;
}
