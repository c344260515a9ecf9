// admission_bench: the scenes of tests/support/hostile_scenes.h sent to an in-process daemon
// (--threads 1) on loopback. Prints, per refused request, the answer, the reply time and the
// growth of the process's peak RSS (VmHWM in /proc/self/status); per accepted one, the same at
// the reply, then the build in the session: seconds until RUNNING with the CPU-seconds the
// process spent meanwhile (--threads 1: about one per second), and, on a second copy, how long
// CancelSession takes once it has been BUILDING for 0.3 s. Figures only, no assertion.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "base/log.h"
#include "mpm/v1/simulation.grpc.pb.h"
#include "scene/scene_json.h"
#include "service/daemon.h"
#include "support/hostile_scenes.h"

namespace {

using Stub = mpm::v1::Simulation::Stub;
using SteadyClock = std::chrono::steady_clock;

// Peak resident set size (KiB) of this process so far.
long PeakRssKib() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double MsSince(SteadyClock::time_point t) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t).count();
}

mpm::v1::Session Get(Stub* stub, const std::string& id) {
  mpm::v1::GetSessionRequest r;
  r.set_session_id(id);
  mpm::v1::Session s;
  grpc::ClientContext c;
  stub->GetSession(&c, r, &s);
  return s;
}

// Polls every millisecond until the session is in `state` (or finished); false if it finished.
bool WaitState(Stub* stub, const std::string& id, mpm::v1::SessionState state) {
  for (;;) {
    const mpm::v1::Session s = Get(stub, id);
    if (s.state() == state) return true;
    if (s.state() >= mpm::v1::COMPLETED && s.state() <= mpm::v1::CANCELLED) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void Act(Stub* stub, const std::string& id, bool cancel) {
  mpm::v1::SessionRequest r;
  r.set_session_id(id);
  grpc::ClientContext c;
  if (cancel) {
    mpm::v1::Session s;
    stub->CancelSession(&c, r, &s);
  } else {
    mpm::v1::DeleteSessionResponse d;
    stub->DeleteSession(&c, r, &d);
  }
}

}  // namespace

int main() {
  mpm::SetLogLevel(mpm::LogLevel::kError);
  mpm::DaemonOptions o;
  o.listen = "127.0.0.1:0";
  o.sessions.threads = 1;
  std::unique_ptr<mpm::Daemon> daemon;
  if (mpm::Status s = mpm::Daemon::Start(o, &daemon); !s.ok()) {
    std::fprintf(stderr, "admission_bench: %s\n", s.message().c_str());
    return 1;
  }
  auto stub = mpm::v1::Simulation::NewStub(grpc::CreateChannel(
      "127.0.0.1:" + std::to_string(daemon->port()), grpc::InsecureChannelCredentials()));
  const std::pair<const char*, const char*> scenes[] = {
      {"huge-box", mpm::test::kHugeBoxScene},   {"cube-1024", mpm::test::kEmbeddedCubeScene},
      {"nff-outside", mpm::test::kNffOutsideScene}, {"big-box", mpm::test::kBigBoxScene},
      {"big-cube-mesh", mpm::test::kBigCubeMeshScene}};
  std::printf("%-14s %-5s %9s %14s %11s %9s %12s %10s\n", "scene", "code", "reply_ms", "peak_rss_+MiB",
              "state", "build_s", "build_cpu_s", "cancel_ms");
  for (const auto& [name, json] : scenes) {
    mpm::v1::CreateSessionRequest request;
    if (!mpm::ParseSceneJson(json, name, request.mutable_scene()).ok()) return 1;
    mpm::v1::Session session;
    grpc::ClientContext context;
    const long before = PeakRssKib();
    const auto start = SteadyClock::now();
    const double cpu_start = CpuSeconds();
    const grpc::Status st = stub->CreateSession(&context, request, &session);
    const double reply_ms = MsSince(start);
    std::printf("%-14s %-5d %9.1f %14.1f %11s", name, int(st.error_code()), reply_ms,
                (PeakRssKib() - before) / 1024.0,
                st.ok() ? mpm::v1::SessionState_Name(session.state()).c_str() : "-");
    if (!st.ok()) {
      std::printf("\n");
      continue;
    }
    // The whole build, then the run is cancelled and the session deleted.
    const bool running = WaitState(stub.get(), session.id(), mpm::v1::RUNNING);
    const double build_s = MsSince(start) / 1000, build_cpu = CpuSeconds() - cpu_start;
    Act(stub.get(), session.id(), /*cancel=*/false);
    // A second copy, cancelled 0.3 s into its build.
    grpc::ClientContext again;
    double cancel_ms = -1;
    if (stub->CreateSession(&again, request, &session).ok() &&
        WaitState(stub.get(), session.id(), mpm::v1::BUILDING)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      const auto cancel_start = SteadyClock::now();
      Act(stub.get(), session.id(), /*cancel=*/true);
      cancel_ms = MsSince(cancel_start);
      Act(stub.get(), session.id(), /*cancel=*/false);
    }
    std::printf(" %9.2f %12.2f %10.1f%s\n", build_s, build_cpu, cancel_ms, running ? "" : " (never RUNNING)");
  }
  daemon->Shutdown();
  daemon->Wait();
  return 0;
}
