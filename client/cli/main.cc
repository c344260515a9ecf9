// mpmctl: the command-line client of mpm-service (CLI11). Global options, then one
// subcommand; exit codes 0 ok, 1 usage, 2 RPC or server error, 3 session FAILED/CANCELLED.
#include <cstdio>
#include <cstdlib>

#include <CLI/CLI.hpp>

#include "cli/connection.h"
#include "cli/frames_command.h"
#include "cli/run_command.h"
#include "cli/session_commands.h"
#include "cli/view_server.h"
#include "mpm_version.h"

int main(int argc, char** argv) {
  using namespace mpm::cli;
  CLI::App app{"mpmctl: submit MLS-MPM simulations to mpmd, watch them, and fetch their frames", "mpmctl"};
  app.require_subcommand(1);
  app.fallthrough();  // global options may follow the subcommand too
  app.set_version_flag("--version", std::string("mpmctl ") + mpm::kVersion);

  GlobalOptions g;
  if (const char* env = std::getenv("MPM_SERVER")) g.server = env;
  if (const char* env = std::getenv("MPM_TOKEN")) g.token = env;
  app.add_option("--server", g.server, "Daemon address host:port (env MPM_SERVER)")->capture_default_str();
  app.add_option("--token", g.token, "Bearer token (env MPM_TOKEN)");
  app.add_option("--tls-ca", g.tls_ca, "CA certificate (PEM) to verify the daemon; enables TLS");
  app.add_option("--tls-cert", g.tls_cert, "Client certificate (PEM) for mutual TLS");
  app.add_option("--tls-key", g.tls_key, "Client private key (PEM) for mutual TLS");
  app.add_option("--timeout", g.timeout, "Seconds per call (streams: to connect)")->capture_default_str();
  app.add_flag("--json", g.json, "Machine-readable output (JSON, one object per line)");
  app.add_flag("--progress", g.progress, "Progress bars even when stdout is not a terminal");
  app.add_flag("--quiet,-q", g.quiet, "Only errors and results");

  SubmitOptions submit;
  CLI::App* submit_cmd = app.add_subcommand("submit", "Submit a scene (meshes embedded) to the daemon");
  submit_cmd->add_option("scene", submit.scene_file, "Scene file (JSON, mpm.v1.Scene)")->required();
  submit_cmd->add_flag("--paused", submit.paused, "Create it PAUSED");
  submit_cmd->add_option("--label", submit.labels, "Label key=value (repeatable)");
  submit_cmd->add_flag("--watch", submit.watch, "Follow its progress to the end");
  submit_cmd->add_option("--out", submit.out_dir, "Stream its frames into this folder as they come");
  submit_cmd->add_option("--format", submit.format, "Mesh file format with --out")
      ->capture_default_str()->check(CLI::IsMember({"obj", "ply", "glb"}));
  submit_cmd->add_option("--mesh-path", submit.mesh_path, "Folder searched for relative mesh paths (repeatable)");

  std::string list_state;
  CLI::App* list_cmd = app.add_subcommand("list", "List sessions, newest first");
  list_cmd->add_option("--state", list_state, "Only sessions in this state (e.g. RUNNING)");

  std::string id;
  CLI::App* status_cmd = app.add_subcommand("status", "Show one session");
  status_cmd->add_option("id", id, "Session id")->required();
  CLI::App* watch_cmd = app.add_subcommand("watch", "Follow a session's progress to its end");
  watch_cmd->add_option("id", id, "Session id")->required();
  std::vector<std::pair<std::string, CLI::App*>> controls;
  for (const char* verb : {"pause", "resume", "cancel", "delete"}) {
    CLI::App* cmd = app.add_subcommand(verb, std::string(verb) + " a session");
    cmd->add_option("id", id, "Session id")->required();
    controls.emplace_back(verb, cmd);
  }

  FramesOptions frames;
  std::int64_t to = -1;
  CLI::App* frames_cmd = app.add_subcommand("frames", "Fetch a session's frames into files (resumable)");
  frames_cmd->add_option("id", frames.session_id, "Session id")->required();
  frames_cmd->add_option("--out", frames.out_dir, "Output folder")->required();
  frames_cmd->add_option("--from", frames.from, "First frame")->check(CLI::NonNegativeNumber);
  frames_cmd->add_option("--to", to, "Last frame (inclusive)")->check(CLI::NonNegativeNumber);
  frames_cmd->add_option("--stride", frames.stride, "Every k-th frame")->check(CLI::PositiveNumber);
  frames_cmd->add_flag("--particles", frames.particles, "Particle PLY files");
  frames_cmd->add_flag("--meshes", frames.meshes, "Mesh files of objects and colliders (default: both when the session has them)");
  frames_cmd->add_option("--format", frames.format, "Mesh file format")
      ->capture_default_str()->check(CLI::IsMember({"obj", "ply", "glb"}));

  ViewOptions view;
  CLI::App* view_cmd = app.add_subcommand("view", "Serve the live viewer: a web page of the daemon's sessions and frames");
  view_cmd->add_option("id", view.session_id, "Open straight into this session");
  view_cmd->add_option("--listen", view.listen, "host:port of the page")->capture_default_str();

  RunOptions run;
  CLI::App* run_cmd = AddRunCommand(&app, &run);
  CLI::App* health_cmd = app.add_subcommand("health", "Ask the daemon's grpc.health.v1 service");
  CLI::App* version_cmd = app.add_subcommand("version", "Print mpmctl's version (and the daemon's health)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (version_cmd->parsed()) {
    std::printf(g.json ? "{\"mpmctl\":\"%s\"}\n" : "mpmctl %s\n", mpm::kVersion);
    return kExitOk;
  }
  if (run_cmd->parsed()) {
    run.quiet = g.quiet;
    run.json = g.json;
    return RunLocal(run);
  }
  Connection connection;
  std::string error;
  if (!connection.Open(g, &error)) {
    std::fprintf(stderr, "mpmctl: %s\n", error.c_str());
    return kExitUsage;
  }
  if (to >= 0) frames.to = to;
  if (submit_cmd->parsed()) return Submit(connection, submit);
  if (list_cmd->parsed()) return List(connection, list_state);
  if (status_cmd->parsed()) return ShowStatus(connection, id);
  if (watch_cmd->parsed()) return Watch(connection, id);
  for (const auto& [verb, cmd] : controls)
    if (cmd->parsed()) return Control(connection, verb, id);
  if (frames_cmd->parsed()) return FetchFrames(connection, frames);
  if (health_cmd->parsed()) return Health(connection);
  if (view_cmd->parsed()) return RunView(connection, view);
  return kExitUsage;
}
