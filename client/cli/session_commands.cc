#include "cli/session_commands.h"

#include <algorithm>
#include <cstdio>
#include <thread>
#include <vector>

#include "cli/output.h"
#include "cli/scene_embed.h"
#include "scene/scene_validation.h"

namespace mpm::cli {
namespace {

void Print(const GlobalOptions& g, const v1::Session& s, bool details) {
  if (g.json) std::printf("%s\n", ToJson(s).c_str());
  else if (details) std::printf("%s", SessionDetails(s).c_str());
  else std::printf("%s\n", SessionLine(s).c_str());
}

int EndCode(const v1::Session& s) {
  return s.state() == v1::FAILED || s.state() == v1::CANCELLED ? kExitSessionFailed : kExitOk;
}

}  // namespace

int Watch(Connection& c, const std::string& id) {
  const GlobalOptions& g = c.options();
  v1::WatchSessionRequest request;
  request.set_session_id(id);
  auto context = c.SessionContext(id, /*unary=*/false);
  auto reader = c.sim().WatchSession(context.get(), request);
  ProgressDisplay display(!g.json && (g.progress || StdoutIsTerminal()));
  v1::SessionEvent event;
  v1::Session last;
  bool any = false;
  while (reader->Read(&event)) {
    last = event.session();
    any = true;
    if (g.json) std::printf("%s\n", ToJson(event).c_str()), std::fflush(stdout);
    else if (!g.quiet) display.Update(last);
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) return ReportRpcError("watch", status);
  if (!any) return kExitRpc;
  if (!g.json) display.Finish(last);
  return EndCode(last);
}

int Submit(Connection& c, const SubmitOptions& o) {
  const GlobalOptions& g = c.options();
  v1::CreateSessionRequest request;
  if (Status s = LoadSceneEmbedded(o.scene_file, o.mesh_path, request.mutable_scene()); !s.ok()) {
    std::fprintf(stderr, "mpmctl submit: %s\n", s.message().c_str());
    return kExitUsage;
  }
  // An enum value no daemon knows is refused here, before anything is sent; the daemon judges
  // the rest of the scene (its limits are its own).
  if (Status s = ValidateSceneEnums(request.scene()); !s.ok()) {
    std::string message = s.message();
    for (char& ch : message)
      if (ch == '\n') ch = ';';  // one line
    std::fprintf(stderr, "mpmctl submit: %s: %s\n", o.scene_file.c_str(), message.c_str());
    return kExitUsage;
  }
  for (const std::string& kv : o.labels) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::fprintf(stderr, "mpmctl submit: --label: \"%s\" is not key=value\n", kv.c_str());
      return kExitUsage;
    }
    (*request.mutable_labels())[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  request.set_start_paused(o.paused);
  v1::Session session;
  if (grpc::Status st = c.sim().CreateSession(c.Context().get(), request, &session); !st.ok())
    return ReportRpcError("submit", st);
  if (g.json) std::printf("%s\n", ToJson(session).c_str());
  else std::printf("submitted %s\n", SessionLine(session).c_str());
  std::fflush(stdout);
  if (o.out_dir.empty()) return o.watch ? Watch(c, session.id()) : kExitOk;

  FramesOptions frames;
  frames.session_id = session.id();
  frames.out_dir = o.out_dir;
  frames.format = o.format;
  frames.verbose = !o.watch;
  int watch_code = kExitOk;
  std::thread watcher;
  if (o.watch) watcher = std::thread([&] { watch_code = Watch(c, session.id()); });
  const int fetch_code = FetchFrames(c, frames);
  if (watcher.joinable()) watcher.join();
  if (fetch_code != kExitOk) return fetch_code;
  if (watch_code != kExitOk) return watch_code;
  v1::GetSessionRequest get;
  get.set_session_id(session.id());
  if (grpc::Status st = c.sim().GetSession(c.SessionContext(session.id()).get(), get, &session); !st.ok())
    return ReportRpcError("submit", st);
  if (!o.watch && !g.json) std::printf("%s\n", SessionLine(session).c_str());
  return EndCode(session);
}

int List(Connection& c, const std::string& state) {
  const GlobalOptions& g = c.options();
  v1::ListSessionsRequest request;
  if (!state.empty()) {
    v1::SessionState st;
    if (!v1::SessionState_Parse(state, &st) || st == v1::SESSION_STATE_UNSPECIFIED) {
      std::fprintf(stderr, "mpmctl list: --state: \"%s\" is not one of QUEUED, BUILDING, RUNNING, PAUSED, COMPLETED, FAILED, CANCELLED\n",
                   state.c_str());
      return kExitUsage;
    }
    request.add_states(st);
  }
  request.set_page_size(1000);
  std::size_t count = 0;
  std::vector<std::string> unreachable;  // nodes that did not answer the daemon, in order
  do {
    v1::ListSessionsResponse response;
    if (grpc::Status st = c.sim().ListSessions(c.Context().get(), request, &response); !st.ok())
      return ReportRpcError("list", st);
    for (const v1::Session& s : response.sessions()) Print(g, s, false), ++count;
    for (const std::string& node : response.unreachable_nodes())
      if (std::find(unreachable.begin(), unreachable.end(), node) == unreachable.end()) unreachable.push_back(node);
    request.set_page_token(response.next_page_token());
  } while (!request.page_token().empty());
  if (count == 0 && !g.json && !g.quiet) std::printf("no sessions\n");
  if (!unreachable.empty()) {
    std::string nodes;
    for (const std::string& node : unreachable) nodes += (nodes.empty() ? "" : ", ") + node;
    std::fprintf(stderr, "mpmctl list: not reachable: node%s %s (their sessions are not listed)\n",
                 unreachable.size() > 1 ? "s" : "", nodes.c_str());
  }
  return kExitOk;
}

int ShowStatus(Connection& c, const std::string& id) {
  v1::GetSessionRequest request;
  request.set_session_id(id);
  v1::Session session;
  if (grpc::Status st = c.sim().GetSession(c.SessionContext(id).get(), request, &session); !st.ok())
    return ReportRpcError("status", st);
  Print(c.options(), session, true);
  return kExitOk;
}

int Control(Connection& c, const std::string& verb, const std::string& id) {
  v1::SessionRequest request;
  request.set_session_id(id);
  v1::Session session;
  grpc::Status st;
  if (verb == "pause") st = c.sim().PauseSession(c.SessionContext(id).get(), request, &session);
  else if (verb == "resume") st = c.sim().ResumeSession(c.SessionContext(id).get(), request, &session);
  else if (verb == "cancel") st = c.sim().CancelSession(c.SessionContext(id).get(), request, &session);
  else {
    v1::DeleteSessionResponse response;
    st = c.sim().DeleteSession(c.SessionContext(id).get(), request, &response);
    if (!st.ok()) return ReportRpcError(verb.c_str(), st);
    if (c.options().json) std::printf("%s\n", ToJson(response).c_str());
    else std::printf("deleted %s\n", id.c_str());
    return kExitOk;
  }
  if (!st.ok()) return ReportRpcError(verb.c_str(), st);
  Print(c.options(), session, false);
  return kExitOk;
}

int Health(Connection& c) {
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status st = c.health().Check(c.Context().get(), request, &response);
  if (!st.ok()) return ReportRpcError("health", st);
  const bool serving = response.status() == grpc::health::v1::HealthCheckResponse::SERVING;
  const std::string name = grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status());
  if (c.options().json) std::printf("{\"server\":\"%s\",\"status\":\"%s\"}\n", c.options().server.c_str(), name.c_str());
  else std::printf("%s: %s\n", c.options().server.c_str(), name.c_str());
  return serving ? kExitOk : kExitRpc;
}

}  // namespace mpm::cli
