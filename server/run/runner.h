// The frame loop of one scene, as the daemon's session worker, `mpmctl run` and the tests run
// it: the first frame is the scene's state as it is (frame 0 of a new scene), every further
// frame one AdvanceFrame (core/solver.h); each frame is built (run/frame_builder.h: particles
// in scene order, meshes) and handed to a callback, which decides what it is for (the frame
// store, files, a test's copy) and may stop the run. No threads, no I/O, no clocks beyond the
// per-frame wall time it reports.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

#include "base/cancel.h"
#include "base/status.h"
#include "core/state.h"
#include "frame/frame.h"
#include "scene/scene_setup.h"

namespace mpm {

struct RunnerOptions {
  // The run ends once this frame has been produced (a session: frames_total - 1; `mpmctl run`:
  // --frames). A state already at or past it produces only its own frame (or none).
  std::int64_t last_frame = 0;
  // The state's own frame was produced before (a session resumed from a checkpoint whose frame
  // is on disk): the run starts with the next one.
  bool skip_first_frame = false;
  // FrameReport::checkpoint_due on frames with index % checkpoint_every == 0 and
  // 0 < index < last_frame; 0: never.
  int checkpoint_every = 0;
  // Interrupt check (empty: none), asked before the first frame, before each advance, between
  // substeps and within meshing. True ends the run CANCELLED; it may block (a session's pause).
  CancelFn cancelled;
  // Bytes the run may hold: the state's particle arrays, the solver's workspace (grid, sort
  // scratch) and the frame just built, counted by their allocations after each frame (the
  // mesher's buffers are not counted). Above it the run ends kFailed with RESOURCE_EXHAUSTED
  // once that frame has been handed over. 0: no limit.
  std::size_t max_memory_bytes = 0;
};

// One produced frame, as the callback sees it.
struct FrameReport {
  std::shared_ptr<const Frame> frame;  // built from *state; a new Frame for every frame
  const State* state = nullptr;        // the scene's state at this frame
  bool advanced = false;               // false for the run's first frame (the state as given)
  // Wall seconds of this frame's AdvanceFrame, less the time `cancelled` blocked in it (while
  // paused); and its substeps. Both 0 when !advanced.
  double advance_seconds = 0;
  std::int64_t substeps = 0;
  bool checkpoint_due = false;         // see RunnerOptions::checkpoint_every
  std::size_t memory_bytes = 0;        // what RunnerOptions::max_memory_bytes counts, now
};

// Returns false to stop the run after this frame (e.g. the frame store refused it, or the
// session completed with it).
using FrameFn = std::function<bool(const FrameReport&)>;

enum class RunEnd {
  kLastFrame,  // last_frame was produced and the callback did not stop the run
  kStopped,    // the callback returned false
  kCancelled,  // `cancelled` answered true
  kFailed,     // AdvanceFrame failed
};

struct RunResult {
  RunEnd end = RunEnd::kLastFrame;
  Status status;           // kFailed: the engine's error; kCancelled: CANCELLED; else OK
  // kCancelled, kFailed: the frame that was not produced; else the last one produced.
  std::int64_t frame = 0;
};

// Runs `scene` (its state advances in place) from scene->state.frame to options.last_frame,
// calling on_frame for each frame produced, in order. Results are those of AdvanceFrame and
// FrameBuilder alone: bit for bit the same with or without `cancelled` (when it never answers
// true) and whatever the callback does.
RunResult RunFrames(SceneSetup* scene, const RunnerOptions& options, const FrameFn& on_frame);

}  // namespace mpm
