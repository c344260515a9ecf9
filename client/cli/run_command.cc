#include "cli/run_command.h"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cli/connection.h"
#include "core/diagnostics.h"
#include "export/frame_export.h"
#include "run/runner.h"
#include "scene/scene_builder.h"
#include "scene/scene_json.h"
#include "scene/scene_objects.h"

namespace mpm::cli {
namespace {

// The manifest of the run before any frame: the scene's objects as manifest objects, and the
// colliders whose surfaces frames carry.
ExportManifest RunManifestOf(const v1::Scene& spec, const SceneSetup& scene, std::int64_t frame_count) {
  std::vector<ManifestObject> objects;
  for (const SceneObject& o : DescribeObjects(scene)) objects.push_back({o.name, o.material, o.material_model});
  std::vector<ManifestCollider> colliders;
  for (const SceneCollider& c : DescribeColliders(scene))
    if (c.output_mesh) colliders.push_back({c.name, c.shape});
  return RunManifest(spec.name(), scene.model.frame_dt, frame_count, std::move(objects), std::move(colliders));
}

// stats.csv: one row per frame per object.
class StatsWriter {
 public:
  bool Open(const std::string& path) {
    out_.open(path);
    out_ << "frame,time_s,substeps,wall_ms,object,particles,centroid_x,centroid_y,centroid_z,"
            "min_y,max_y,max_speed,kinetic_energy,mean_j\n";
    return static_cast<bool>(out_);
  }
  void Write(const SceneSetup& scene, std::int64_t substeps, double ms) {
    const auto stats = ComputeObjectStats(scene.state, scene.object_names.size());
    for (std::size_t i = 0; i < stats.size(); ++i) {
      const ObjectStats& s = stats[i];
      char row[512];
      std::snprintf(row, sizeof(row), "%lld,%.6f,%lld,%.2f,%s,%zu,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6g,%.6f\n",
                    static_cast<long long>(scene.state.frame), scene.state.time,
                    static_cast<long long>(substeps), ms, scene.object_names[i].c_str(), s.particles,
                    s.centroid(0), s.centroid(1), s.centroid(2), s.lo(1), s.hi(1), s.max_speed,
                    s.kinetic_energy, s.mean_j);
      out_ << row;
    }
    out_.flush();
  }

 private:
  std::ofstream out_;
};

}  // namespace

CLI::App* AddRunCommand(CLI::App* app, RunOptions* o) {
  CLI::App* run = app->add_subcommand("run", "Run a scene locally with the embedded engine (no daemon)");
  run->add_option("scene", o->scene_file, "Scene file (JSON, mpm.v1.Scene)")->required();
  run->add_option("--out", o->out_dir, "Output folder")->capture_default_str();
  run->add_option("--frames", o->frames, "Frames to run (0: the scene's time.frames)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--mesh-path", o->mesh_path,
                  "Folder searched for relative mesh paths after the scene's own (repeatable; "
                  "then $MPM_MESH_PATH, then ../shared/meshes)");
  run->add_option("--threads", o->threads, "Worker threads (0: all cores)")->check(CLI::NonNegativeNumber);
  run->add_option("--format", o->format, "Mesh file format")
      ->capture_default_str()->check(CLI::IsMember({"obj", "ply", "glb"}));
  run->add_flag("--stats", o->stats, "Also write stats.csv (per-frame statistics per object)");
  return run;
}

int RunLocal(const RunOptions& o) {
  v1::Scene spec;
  if (Status s = LoadSceneFile(o.scene_file, &spec); !s.ok()) {
    std::fprintf(stderr, "mpmctl run: %s\n", s.message().c_str());
    return kExitUsage;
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
    return kExitUsage;
  }
  const std::int64_t frames = o.frames > 0 ? o.frames : scene.frames;
  if (o.threads > 0) omp_set_num_threads(o.threads);

  ExportSettings settings;
  settings.dir = o.out_dir;
  settings.particles = true;
  settings.meshes = scene.output.meshing;
  (void)ParseMeshFormat(o.format, &settings.mesh_format);
  FrameExporter exporter;
  const ExportManifest base = RunManifestOf(spec, scene, frames + 1);
  if (Status s = exporter.Open(settings, base); !s.ok()) {
    std::fprintf(stderr, "mpmctl run: %s\n", s.message().c_str());
    return kExitUsage;
  }
  StatsWriter stats;
  if (o.stats && !stats.Open(o.out_dir + "/stats.csv")) {
    std::fprintf(stderr, "mpmctl run: cannot write %s/stats.csv\n", o.out_dir.c_str());
    return kExitUsage;
  }
  if (!o.quiet)
    std::printf("%s: %zu particles, %lld frames of %.4g s -> %s\n", o.scene_file.c_str(),
                scene.state.particles.size(), static_cast<long long>(frames), scene.model.frame_dt,
                o.out_dir.c_str());

  RunnerOptions run;
  run.last_frame = frames;
  run.max_memory_bytes = build.limits.max_session_memory;
  int exit_code = kExitOk;
  const auto start = std::chrono::steady_clock::now();
  const RunResult result = RunFrames(&scene, run, [&](const FrameReport& r) {
    const double ms = r.advance_seconds * 1000;
    if (Status s = exporter.Write(*r.frame); !s.ok()) {
      std::fprintf(stderr, "mpmctl run: %s\n", s.message().c_str());
      exit_code = kExitUsage;
      return false;
    }
    if (o.stats) stats.Write(scene, r.substeps, ms);
    if (!o.quiet) {
      std::printf("frame %4lld  t=%.4f s  %3lld substeps  %7.1f ms\n",
                  static_cast<long long>(r.state->frame), r.state->time,
                  static_cast<long long>(r.substeps), ms);
      std::fflush(stdout);
    }
    return true;
  });
  if (exit_code != kExitOk) return exit_code;
  if (result.end == RunEnd::kFailed) {
    std::fprintf(stderr, "mpmctl run: frame %lld: %s\n", static_cast<long long>(result.frame),
                 result.status.ToString().c_str());
    return kExitSessionFailed;
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (o.json)
    std::printf("{\"out\":\"%s\",\"frames\":%lld,\"substeps\":%lld,\"seconds\":%.3f}\n", o.out_dir.c_str(),
                static_cast<long long>(frames + 1), static_cast<long long>(scene.state.substep), total);
  else if (!o.quiet)
    std::printf("done: %lld frames, %lld substeps in %.1f s; files and manifest.json in %s\n",
                static_cast<long long>(frames + 1), static_cast<long long>(scene.state.substep), total,
                o.out_dir.c_str());
  return kExitOk;
}

}  // namespace mpm::cli
