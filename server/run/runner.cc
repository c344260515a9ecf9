#include "run/runner.h"

#include <chrono>

#include "core/solver.h"
#include "run/frame_builder.h"

namespace mpm {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

RunResult Cancelled(Status status, std::int64_t frame) {
  return {RunEnd::kCancelled, std::move(status), frame};
}

Status OverMemory(std::size_t bytes, std::size_t limit) {
  return {StatusCode::kResourceExhausted,
          "memory: the run holds " + std::to_string(bytes) +
              " bytes (particles, grid, one frame), above the limit " + std::to_string(limit)};
}

}  // namespace

RunResult RunFrames(SceneSetup* scene, const RunnerOptions& options, const FrameFn& on_frame) {
  State& state = scene->state;
  FrameBuilder builder(*scene);
  Workspace workspace;
  // The interrupt check, timed: `blocked` sums the seconds it took since the last reset.
  double blocked = 0;
  CancelFn check;
  if (options.cancelled)
    check = [&] {
      const auto t0 = Clock::now();
      const bool stop = options.cancelled();
      blocked += SecondsSince(t0);
      return stop;
    };

  // Builds the state's frame and hands it over; false when the run ends here (*end says why).
  const auto produce = [&](FrameReport report, RunResult* end) {
    auto frame = std::make_shared<Frame>();
    if (Status s = builder.Build(state, frame.get(), check); !s.ok()) {
      *end = s.code() == StatusCode::kCancelled ? Cancelled(s, state.frame)
                                                : RunResult{RunEnd::kFailed, s, state.frame};
      return false;
    }
    const std::int64_t index = frame->index;
    report.memory_bytes = state.particles.bytes() + workspace.bytes() + frame->Bytes();
    report.frame = std::move(frame);
    report.state = &state;
    report.checkpoint_due = options.checkpoint_every > 0 && index > 0 &&
                            index % options.checkpoint_every == 0 && index < options.last_frame;
    if (!on_frame(report)) {
      *end = RunResult{RunEnd::kStopped, Status::Ok(), index};
      return false;
    }
    if (options.max_memory_bytes == 0 || report.memory_bytes <= options.max_memory_bytes) return true;
    *end = RunResult{RunEnd::kFailed, OverMemory(report.memory_bytes, options.max_memory_bytes), index + 1};
    return false;
  };

  RunResult end;
  if (Interrupted(check))
    return Cancelled(CancelledError("cancelled before the run"),
                     state.frame + (options.skip_first_frame ? 1 : 0));
  if (!options.skip_first_frame && !produce(FrameReport{}, &end)) return end;
  while (state.frame < options.last_frame) {
    const std::int64_t next = state.frame + 1;
    if (Interrupted(check)) return Cancelled(CancelledError("cancelled before a frame"), next);
    const std::int64_t substeps_before = state.substep;
    blocked = 0;
    const auto t0 = Clock::now();
    const Status s = AdvanceFrame(scene->model, &state, &workspace, check);
    if (s.code() == StatusCode::kCancelled) return Cancelled(s, next);
    if (!s.ok()) return {RunEnd::kFailed, s, next};
    FrameReport report;
    report.advanced = true;
    report.advance_seconds = SecondsSince(t0) - blocked;
    report.substeps = state.substep - substeps_before;
    if (!produce(report, &end)) return end;
  }
  return {RunEnd::kLastFrame, Status::Ok(), state.frame};
}

}  // namespace mpm
