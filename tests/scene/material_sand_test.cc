// Sand (Drucker-Prager, core/constitutive/sand.h) in scenes with answers known from the lab.
// All are quasi-2D (plane strain): the material is 2 cells deep between two frictionless
// plane colliders normal to z (which, unlike the walls, also keep particles from creeping
// into the z slabs), the floor is sticky (rough) and the x_min wall frictionless, a mirror
// plane (the back wall of Lube's channel, the axis of a lifted cylinder), so only half of a
// heap is simulated. rho = 1 kg/m^3, E = 200 Pa, nu = 0.3: E / (rho g H) ~ 70, strains ~1 %.
//  - Angle of repose: a column 0.1 m x 0.3 m held by a gate; the gate rises at 0.1 m/s
//    (0.06 sqrt(g H)) and the sand runs out under it into a heap at rest whose flank
//    (least-squares line through the surface between 20 % and 80 % of its height) slopes
//    within 5 degrees of the friction angle phi, for 30 and 40 degrees (measured: 28.4 and 38.8
//    at 32 cells along x, 28.0 and 38.3 at 48; the fit over 6 to 11 columns scatters by about
//    3 degrees: at 40 cells the 40-degree heap measured 33.9). For reference: steady
//    plane shear of this cone (no dilatancy, dev tau along dev eps, s_zz = 0) stops at
//    tan(theta) = 2 sqrt(3) sin(phi) / (3 - sin(phi)), 34.7 and 43.4 degrees.
//  - Column collapse: released at once, a column of aspect ratio a = H0 / L0 = 1.5 runs out
//    less the higher its friction angle (25 vs 40 degrees); the normalised runout
//    (L - L0) / L0 is printed beside Lube et al. 2005 (Phys. Rev. E 72, 041301) for 2D
//    columns, 1.2 a for a < 2.3 (1.9 a^(2/3) above), and held within a factor 2 of it at 25.
//  - Determinism: bit for bit the same for 1 and 2 threads and across a checkpoint.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/solver.h"
#include "support/scene_run.h"

namespace mpm {
namespace {

using test::BuildJson;
using test::Simulate;

// Quasi-2D scene: x extent `width` m over `res` cells, y extent `height` m, 8 cells in z;
// walls 2 cells thick; a column of sand [2 dx, 2 dx + l0] x [2 dx, 2 dx + h0], `depth_cells`
// deep about z = 4 dx, on a sticky floor; optionally a frictionless gate (box collider) at its
// right face rising at `gate_speed`.
struct Column {
  double width = 0.6, height = 0.35;
  int res = 32;                    // cells along x
  double l0 = 0.1, h0 = 0.3;       // m
  double youngs = 200, nu = 0.3;   // Pa
  double phi = 30;                 // degrees
  double gate_speed = 0;           // m/s; 0: no gate
  double frame = 1.0 / 30;         // s
  int ppc = 8;
  double depth_cells = 2;          // material depth in z, cells
  double Dx() const { return width / res; }
  double Depth() const { return depth_cells * Dx(); }
};

std::string SandScene(const Column& s) {
  const double dx = s.Dx();
  const double zc = 4 * dx;  // mid-depth of the 8 z cells
  char walls[1024];  // SLIP planes bounding the material in z, which also hold particles back
  std::snprintf(walls, sizeof walls, R"(
    {"name": "front", "plane": {"point": {"z": %.17g}, "normal": {"z": 1}}, "behavior": "SLIP"},
    {"name": "back", "plane": {"point": {"z": %.17g}, "normal": {"z": -1}}, "behavior": "SLIP"})",
                zc - s.Depth() / 2, zc + s.Depth() / 2);
  std::string colliders = walls;
  if (s.gate_speed > 0) {
    char g[1024];
    const double t = 2 * dx;  // gate thickness, m
    std::snprintf(g, sizeof g, R"(,
    {"name": "gate", "box": {"size": {"x": %.17g, "y": %.17g, "z": %.17g}},
     "transform": {"translation": {"x": %.17g, "y": %.17g, "z": %.17g}},
     "motion": {"velocity": {"y": %.17g}}})",
                  t, 2 * s.h0, 16 * dx, 2 * dx + s.l0 + t / 2, s.h0, zc, s.gate_speed);
    colliders += g;
  }
  char json[4096];
  std::snprintf(json, sizeof json, R"({
    "domain": {"extent": {"x": %.17g, "y": %.17g, "z": %.17g}, "resolution": %d,
               "boundary_cells": 2, "walls": {"behavior": "SLIP"},
               "faces": {"y_min": {"behavior": "STICKY"}}},
    "time": {"frame_duration": %.17g, "cfl": {}},
    "materials": [{"name": "s", "sand": {"youngs_modulus": %.17g, "poisson_ratio": %.17g,
                                         "friction_angle_deg": %.17g}}],
    "objects": [{"name": "column", "material": "s", "sampling": {"particles_per_cell": %d},
                 "box": {"size": {"x": %.17g, "y": %.17g, "z": %.17g}},
                 "transform": {"translation": {"x": %.17g, "y": %.17g, "z": %.17g}}}],
    "colliders": [%s]
  })",
                s.width, s.height, 8 * dx, s.res, s.frame, s.youngs, s.nu, s.phi, s.ppc, s.l0,
                s.h0, s.Depth(), 2 * dx + s.l0 / 2, 2 * dx + s.h0 / 2, zc, colliders.c_str());
  return json;
}

// Height of the free surface above the floor per x column of width dx (the highest
// particle's y - 2 dx), -1 where a column holds no particle.
std::vector<double> SurfaceHeights(const Particles& ps, double dx, int columns) {
  std::vector<double> h(columns, -1);
  for (const Vec3& x : ps.x) {
    const int i = std::clamp(int(x.x() / dx), 0, columns - 1);
    h[i] = std::max(h[i], double(x.y()) - 2 * dx);
  }
  return h;
}

double MeanSpeed(const Particles& ps) {
  double sum = 0;
  for (const Vec3& v : ps.v) sum += v.norm();
  return sum / double(ps.size());
}

struct Slope {
  double angle_deg = 0;  // of the least-squares line h(x), downhill positive
  int points = 0;
};

// Least-squares line through the flank: the columns right of the peak whose height lies in
// [0.2, 0.8] of the peak's (leaving out the rounded top and the toe).
Slope FlankSlope(const std::vector<double>& h, double dx) {
  const int peak = int(std::max_element(h.begin(), h.end()) - h.begin());
  const double top = h[peak];
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (int i = peak; i < int(h.size()); ++i) {
    if (h[i] < 0.2 * top || h[i] > 0.8 * top) continue;
    const double x = (i + 0.5) * dx;
    sx += x, sy += h[i], sxx += x * x, sxy += x * h[i], ++n;
  }
  Slope s;
  s.points = n;
  if (n >= 2) s.angle_deg = -std::atan((n * sxy - sx * sy) / (n * sxx - sx * sx)) * 180 / M_PI;
  return s;
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Runs `s` for `seconds` (whole frames) and returns the scene.
SceneSetup RunFor(const Column& s, double seconds) {
  SceneSetup scene = BuildJson(SandScene(s));
  Simulate(&scene, int(std::ceil(seconds / s.frame - 1e-9)));
  return scene;
}

// Farthest particle from the back wall (x = 2 dx), m.
double Front(const Particles& ps, double dx) {
  Real right = 0;
  for (const Vec3& x : ps.x) right = std::max(right, x.x());
  return double(right) - 2 * dx;
}

class AngleOfRepose : public testing::TestWithParam<double> {};

TEST_P(AngleOfRepose, AGateRaisedSlowlyLeavesAHeapAtTheFrictionAngle) {
  Column s;
  s.phi = GetParam();
  s.gate_speed = 0.1;
  const auto t0 = std::chrono::steady_clock::now();
  // Until the gate's bottom is past the column's top (3 s), then 0.5 s to settle.
  const SceneSetup scene = RunFor(s, s.h0 / s.gate_speed + 0.5);
  const Particles& ps = scene.state.particles;
  const std::vector<double> h = SurfaceHeights(ps, s.Dx(), s.res);
  const Slope slope = FlankSlope(h, s.Dx());
  std::printf("repose phi %.0f: flank %.1f deg over %d columns, peak %.3f m, mean speed %.2e m/s, "
              "%zu particles, %lld substeps, %.2f s wall\n",
              s.phi, slope.angle_deg, slope.points, *std::max_element(h.begin(), h.end()),
              MeanSpeed(ps), ps.size(), (long long)scene.state.substep, Seconds(t0));
  EXPECT_GE(slope.points, 5);
  EXPECT_NEAR(slope.angle_deg, s.phi, 5);
  EXPECT_LT(MeanSpeed(ps), 0.01);  // at rest: 1 cm/s, against about 1 m/s while it flows
}

INSTANTIATE_TEST_SUITE_P(FrictionAngles, AngleOfRepose, testing::Values(30.0, 40.0));

TEST(ColumnCollapse, AHigherFrictionAngleRunsOutLess) {
  const auto t0 = std::chrono::steady_clock::now();
  Column s;
  s.res = 48;
  s.l0 = 0.1, s.h0 = 0.15;  // a = 1.5
  const double a = s.h0 / s.l0, lube = a < 2.3 ? 1.2 * a : 1.9 * std::pow(a, 2.0 / 3);
  double runout[2];
  const double phis[2] = {25, 40};
  for (int i = 0; i < 2; ++i) {
    s.phi = phis[i];
    const SceneSetup scene = RunFor(s, 1.0);
    runout[i] = (Front(scene.state.particles, s.Dx()) - s.l0) / s.l0;
    std::printf("collapse a = %.1f, phi %.0f: (L - L0) / L0 = %.2f (Lube 2005: %.2f), mean speed %.2e m/s\n",
                a, s.phi, runout[i], lube, MeanSpeed(scene.state.particles));
  }
  std::printf("collapse: %.2f s wall\n", Seconds(t0));
  // The front is resolved to a cell, dx / L0 = 0.125; ask for twice that.
  EXPECT_LT(runout[1], runout[0] - 0.25);
  // Lube's sands had friction angles near 30 degrees; the 25-degree column is held to within
  // a factor 2 of his fit (the 40-degree one, stronger than his sands, is only printed).
  EXPECT_GT(runout[0], lube / 2);
  EXPECT_LT(runout[0], lube * 2);
}

// A column behind a rising gate at 32 cells, 12 frames (0.4 s, the gate still moving).
Column SmallGate() {
  Column s;
  s.res = 32;
  s.gate_speed = 0.3;
  return s;
}

TEST(SandDeterminism, BitwiseTheSameForOneAndTwoThreads) {
  SceneSetup one, two;
  test::RunOnOneAndTwoThreads(SandScene(SmallGate()), 12, &one, &two);
  test::ExpectSameParticles(one.state.particles, two.state.particles);
  EXPECT_GT(MeanSpeed(one.state.particles), 0.01);  // it did flow
}

TEST(SandDeterminism, ARebuiltSceneResumesACheckpointBitForBit) {
  SceneSetup straight, resumed;
  test::RunStraightAndResumed(SandScene(SmallGate()), 5, 7, &straight, &resumed);
  test::ExpectSameParticles(straight.state.particles, resumed.state.particles);
}

}  // namespace
}  // namespace mpm
