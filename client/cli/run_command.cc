#include "cli/run_command.h"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/diagnostics.h"
#include "core/solver.h"
#include "scene/scene_builder.h"
#include "scene/scene_json.h"

namespace mpm::cli {

CLI::App* AddRunCommand(CLI::App* app, RunOptions* o) {
  CLI::App* run = app->add_subcommand("run", "Run a scene file locally with the embedded engine");
  run->add_option("scene", o->scene_file, "Scene file (JSON, mpm.v1.Scene)")->required();
  run->add_option("--out", o->out_dir, "Output directory")->capture_default_str();
  run->add_option("--frames", o->frames, "Frames to run (0: the scene's time.frames)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--mesh-path", o->mesh_path,
                  "Folder searched for relative mesh paths after the scene's own (repeatable; "
                  "then $MPM_MESH_PATH, then ../shared/meshes)");
  run->add_option("--threads", o->threads, "Worker threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  run->add_flag("--quiet", o->quiet, "No per-frame lines on stdout");
  return run;
}

int RunLocal(const RunOptions& o) {
  v1::Scene spec;
  if (Status s = LoadSceneFile(o.scene_file, &spec); !s.ok()) {
    std::fprintf(stderr, "mpmctl run: %s\n", s.message().c_str());
    return 1;
  }
  SceneBuildOptions build;
  build.scene_dir = std::filesystem::path(o.scene_file).parent_path().string();
  build.mesh_path = DefaultMeshPath(build.scene_dir, o.mesh_path);
  SceneSetup scene;
  std::vector<std::string> warnings;
  const Status built = BuildScene(spec, build, &scene, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "mpmctl run: warning: %s\n", w.c_str());
  if (!built.ok()) {
    std::fprintf(stderr, "mpmctl run: %s: %s\n", o.scene_file.c_str(), built.message().c_str());
    return 1;
  }
  const std::int64_t frames = o.frames > 0 ? o.frames : scene.frames;
  if (o.threads > 0) omp_set_num_threads(o.threads);

  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  const std::string csv_path = o.out_dir + "/stats.csv";
  std::ofstream csv(csv_path);
  if (ec || !csv) {
    std::fprintf(stderr, "mpmctl run: cannot write %s\n", csv_path.c_str());
    return 1;
  }
  csv << "frame,time_s,substeps,wall_ms,object,particles,centroid_x,centroid_y,centroid_z,"
         "min_y,max_y,max_speed,kinetic_energy,mean_j\n";
  std::printf("%s: %zu particles, %lld frames of %.4g s -> %s\n", o.scene_file.c_str(),
              scene.state.particles.size(), static_cast<long long>(frames), scene.model.frame_dt,
              csv_path.c_str());

  Workspace ws;
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t f = 0; f < frames; ++f) {
    const std::int64_t substeps_before = scene.state.substep;
    const auto t0 = std::chrono::steady_clock::now();
    if (Status s = AdvanceFrame(scene.model, &scene.state, &ws); !s.ok()) {
      std::fprintf(stderr, "mpmctl run: frame %lld: %s\n", static_cast<long long>(f + 1),
                   s.ToString().c_str());
      return 2;
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const auto stats = ComputeObjectStats(scene.state, scene.object_names.size());
    for (std::size_t i = 0; i < stats.size(); ++i) {
      const ObjectStats& s = stats[i];
      char row[512];
      std::snprintf(row, sizeof(row), "%lld,%.6f,%lld,%.2f,%s,%zu,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6g,%.6f\n",
                    static_cast<long long>(scene.state.frame), scene.state.time,
                    static_cast<long long>(scene.state.substep - substeps_before), ms,
                    scene.object_names[i].c_str(), s.particles, s.centroid(0), s.centroid(1),
                    s.centroid(2), s.lo(1), s.hi(1), s.max_speed, s.kinetic_energy, s.mean_j);
      csv << row;
    }
    csv.flush();
    if (!o.quiet) {
      std::printf("frame %4lld  t=%.4f s  %3lld substeps  %7.1f ms ",
                  static_cast<long long>(scene.state.frame), scene.state.time,
                  static_cast<long long>(scene.state.substep - substeps_before), ms);
      for (std::size_t i = 0; i < stats.size(); ++i)
        std::printf(" %s y=%.3f", scene.object_names[i].c_str(), stats[i].centroid(1));
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("done: %lld frames, %lld substeps in %.1f s (%.3f ms per substep); statistics in %s\n",
              static_cast<long long>(frames), static_cast<long long>(scene.state.substep), total,
              1e3 * total / double(std::max<std::int64_t>(1, scene.state.substep)), csv_path.c_str());
  return 0;
}

}  // namespace mpm::cli
