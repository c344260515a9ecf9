// The one table of scene defaults: the value of each scene setting that a scene leaves out.
//
// Everything takes its defaults from here: the scene builder and validation (server/scene),
// the members of Model (core/model.h), SceneSetup (scene/scene_setup.h) and MesherOptions
// (surface/mesher.h). proto/mpm/v1/scene.proto documents the same values in its comments;
// tests/scene/scene_defaults_test.cc checks that they agree. "Seed" refers to the seed
// document (../shared/seed/MLS-MPM-README.txt, its section numbers) and its program.
// Material constants live with the materials (core/material.h, seed section 2.1).
#pragma once

namespace mpm::defaults {

// Domain.
inline constexpr double kExtent = 1;         // m, each axis of the domain box (seed: unit cube)
inline constexpr int kResolution = 128;      // cells along the longest axis (seed: 128^3)
inline constexpr int kBoundaryCells = 3;     // wall thickness in cells (seed: `bound` = 3)
inline constexpr double kGravityY = -9.8;    // m/s^2, gravity is (0, kGravityY, 0) (seed)

// Time.
inline constexpr double kFrameDuration = 1.0 / 120;  // s, one frame (seed: 1/120)
inline constexpr int kFrames = 300;                  // frames to simulate (seed animation: 300)
inline constexpr double kFixedDt = 1e-4;             // s, fixed substep bound (seed: 1e-4)
inline constexpr double kCfl = 0.5;                  // CFL number on particle speed, CFL mode
inline constexpr double kWaveCfl = 0.5;  // CFL number on the elastic / acoustic wave speed, CFL
                                         // mode (a fluid dropped at 32^3 blows up at 0.64, is
                                         // stable at 0.5)
inline constexpr double kDtMax = 1e-3;   // s, upper bound of a CFL-mode substep

// Materials and sampling.
inline constexpr double kDensity = 1;  // kg/m^3, of a material (seed: rho = 1)
// Particle spacing in cells: dx / 2, 8 particles per cell. VERTICES sampling gives each particle
// the volume of this spacing cubed, the seed's p_vol = (dx / 2)^3.
inline constexpr double kSpacingCells = 0.5;
inline constexpr double kJitter = 0;  // lattice jitter, fraction of the spacing
inline constexpr double kScale = 1;   // uniform scale of an object's shape
inline constexpr bool kFitKeepAspect = true;  // transform.fit scales uniformly
inline constexpr bool kColliderOutputMesh = true;  // a collider's surface goes out with frames

// Output: surface meshes (surface/mesher.h; the seed's kernel: section 3.1).
inline constexpr int kMeshResolution = 176;  // mesh cells along the longest axis (seed 3.1)
// The particle kernel (surface/mesher.h): on scenes/default.json these keep the fluid one sheet
// (9 components at frame 120, 43 at frame 60) with its volume (0.99 of sum V0 J at frame 120);
// a resting lattice's surface then sits about 0.3 spacings outside its particles' volume.
inline constexpr double kSurfaceRadius = 1.75;  // kernel node spacing, multiple of the particle spacing
inline constexpr double kSurfaceIso = 0.3;      // iso level, fraction of the rest density
inline constexpr double kIsoLevel = 0.125;   // rho_base of the seed's kernel (seed 3.1)
inline constexpr int kMeshSmoothing = 0;     // Taubin iterations; 0 = off
inline constexpr double kTaubinLambda = 0.5;  // Taubin smoothing step, > 0
inline constexpr double kTaubinMu = -0.53;    // Taubin inflation step, < -lambda

}  // namespace mpm::defaults
