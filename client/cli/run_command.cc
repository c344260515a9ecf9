#include "cli/run_command.h"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/diagnostics.h"
#include "core/solver.h"
#include "core/validation.h"
#include "scene/builtin_scenes.h"

namespace mpm::cli {

CLI::App* AddRunCommand(CLI::App* app, RunOptions* o) {
  CLI::App* run = app->add_subcommand("run", "Run a scene locally with the embedded engine");
  run->add_option("--scene", o->scene, "Built-in scene")
      ->check(CLI::IsMember({"default", "seed", "dam"}))
      ->capture_default_str();
  run->add_option("--out", o->out_dir, "Output directory")->capture_default_str();
  run->add_option("--frames", o->frames, "Frames to run (0: the scene's count)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--mesh-dir", o->mesh_dir, "Directory of the seed meshes")
      ->envname("MPM_MESH_DIR");
  run->add_option("--threads", o->threads, "Worker threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  run->add_flag("--quiet", o->quiet, "No per-frame lines on stdout");
  return run;
}

int RunLocal(const RunOptions& o) {
  SceneSetup scene;
  int frames = 120;
  if (o.scene == "seed") {
    if (Status s = SeedScene(SeedMeshDir(o.mesh_dir), &scene); !s.ok()) {
      std::fprintf(stderr, "mpmctl run: %s\n", s.message().c_str());
      return 1;
    }
    frames = 300;
  } else if (o.scene == "dam") {
    scene = DamBreak({64, 128, 128}, 256);
  } else {
    scene = DefaultScene();
  }
  if (o.frames > 0) frames = o.frames;
  if (o.threads > 0) omp_set_num_threads(o.threads);
  for (Status s : {ValidateModel(scene.model), ValidateState(scene.model, scene.state)})
    if (!s.ok()) {
      std::fprintf(stderr, "mpmctl run: scene %s: %s\n", o.scene.c_str(), s.message().c_str());
      return 1;
    }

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
  std::printf("scene %s: %zu particles, %d frames of %.4g s -> %s\n", o.scene.c_str(),
              scene.state.particles.size(), frames, scene.model.frame_dt, csv_path.c_str());

  Workspace ws;
  const auto start = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) {
    const std::int64_t substeps_before = scene.state.substep;
    const auto t0 = std::chrono::steady_clock::now();
    if (Status s = AdvanceFrame(scene.model, &scene.state, &ws); !s.ok()) {
      std::fprintf(stderr, "mpmctl run: frame %d: %s\n", f + 1, s.ToString().c_str());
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
  std::printf("done: %d frames, %lld substeps in %.1f s (%.3f ms per substep); statistics in %s\n",
              frames, static_cast<long long>(scene.state.substep), total,
              1e3 * total / double(std::max<std::int64_t>(1, scene.state.substep)), csv_path.c_str());
  return 0;
}

}  // namespace mpm::cli
