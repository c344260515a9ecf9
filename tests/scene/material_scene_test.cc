// The new materials in motion, with answers known in advance: a plasticine cube dropped on the
// floor stays flattened and at rest where an elastic one of the same modulus bounces back; a
// Neo-Hookean ball bounces and returns to its rest shape; a viscous shear wave decays at
// nu k^2 (nu = mu / rho); a viscous column spreads slower than an inviscid one; and a scene of
// every model is bitwise the same for any thread count and through a checkpoint.
#include <algorithm>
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
using test::MeanPosition;
using test::MeanVelocity;
using test::Simulate;

// Extent of the particles along y, m.
double Height(const Particles& ps) {
  Real lo = ps.x[0].y(), hi = lo;
  for (const Vec3& x : ps.x) {
    lo = std::min(lo, x.y());
    hi = std::max(hi, x.y());
  }
  return double(hi - lo);
}

// A 0.25 m cube of `material_json` (one "materials" entry named "m") falling 0.38 m onto the
// floor of a 1 m box at 32^3, CFL steps.
std::string DropScene(const std::string& material_json, const std::string& shape, int frames) {
  return R"({"domain": {"resolution": 32}, "time": {"frames": )" + std::to_string(frames) +
         R"(, "cfl": {}}, "materials": [)" + material_json + R"(],
    "objects": [{"name": "o", "material": "m", )" + shape + R"(,
                 "transform": {"translation": {"x": 0.5, "y": 0.6, "z": 0.5}}}]})";
}
const char* kCube = R"("box": {"size": {"x": 0.25, "y": 0.25, "z": 0.25}})";

struct DropResult {
  double height0 = 0, height = 0;  // m, at the start and the end
  double impact_speed = 0;         // m/s, the largest downward mean speed
  double rebound_speed = 0;        // m/s, the largest upward mean speed after it
  double end_speed = 0;            // m/s, mean particle speed at the end
};

DropResult Drop(const std::string& json, int frames) {
  SceneSetup s = BuildJson(json);
  DropResult r;
  r.height0 = Height(s.state.particles);
  Workspace ws;
  for (int f = 0; f < frames; ++f) {
    Simulate(&s, 1, &ws);
    const double vy = MeanVelocity(s.state.particles).y();
    if (r.rebound_speed == 0 && vy < 0) r.impact_speed = std::max(r.impact_speed, -vy);
    if (r.impact_speed > 0 && vy > 0) r.rebound_speed = std::max(r.rebound_speed, vy);
  }
  r.height = Height(s.state.particles);
  double speed = 0;
  for (const Vec3& v : s.state.particles.v) speed += v.norm();
  r.end_speed = speed / double(s.state.particles.size());
  return r;
}

TEST(MaterialSceneTest, PlasticineCubeStaysFlattenedWhereAnElasticOneBouncesBack) {
  // E = 2000 Pa, rho = 1: the impact at 2.7 m/s stresses it by about rho c v = 140 Pa, far
  // above the plasticine's 10 Pa yield stress, and its kinetic energy (rho v^2 / 2 = 3.7 J/m^3)
  // suffices for a plastic strain of about 0.37; its own weight (rho g h = 2.5 Pa) is below it.
  const int frames = 96;  // 0.8 s
  const DropResult clay = Drop(DropScene(R"({"name": "m", "plasticine": {"youngs_modulus": 2000,
      "poisson_ratio": 0.3, "yield_stress": 10}})", kCube, frames), frames);
  const DropResult rubber = Drop(DropScene(R"({"name": "m", "elastic": {"youngs_modulus": 2000,
      "poisson_ratio": 0.3}})", kCube, frames), frames);
  std::printf("plasticine: height %.3f of %.3f m, impact %.2f m/s, rebound %.2f m/s, end speed %.3f m/s\n",
              clay.height, clay.height0, clay.impact_speed, clay.rebound_speed, clay.end_speed);
  std::printf("elastic:    height %.3f of %.3f m, impact %.2f m/s, rebound %.2f m/s, end speed %.3f m/s\n",
              rubber.height, rubber.height0, rubber.impact_speed, rubber.rebound_speed,
              rubber.end_speed);
  EXPECT_GT(clay.impact_speed, 2.4);
  EXPECT_LT(clay.height, 0.9 * clay.height0);
  EXPECT_LT(clay.end_speed, 0.05);
  EXPECT_LT(clay.rebound_speed, 0.1 * clay.impact_speed);
  EXPECT_GT(rubber.rebound_speed, 0.5 * rubber.impact_speed);
  EXPECT_GT(rubber.height, 0.95 * rubber.height0);
}

// RMS over particles of | |x - c| - |x0 - c0| | / R: how far the body is from the shape it
// started in (c the centre of mass), as a fraction of `radius`. Ignores rotation.
double ShapeError(const Particles& ps, const std::vector<Vec3>& x0, double radius) {
  const Vec3d c = MeanPosition(ps);
  Vec3d c0 = Vec3d::Zero();
  for (const Vec3& x : x0) c0 += x.cast<double>();
  c0 /= double(x0.size());
  double sum = 0;
  for (std::size_t i = 0; i < x0.size(); ++i) {
    // Particles stay in block order within a frame, and the test compares by id.
    const double d = (ps.x[i].cast<double>() - c).norm();
    const double d0 = (x0[ps.id[i]].cast<double>() - c0).norm();
    sum += (d - d0) * (d - d0);
  }
  return std::sqrt(sum / double(x0.size())) / radius;
}

TEST(MaterialSceneTest, NeoHookeanBallBouncesAndReturnsToItsRestShape) {
  // A 0.15 m ball (E = 500 Pa, rho = 1) dropped 0.26 m: it hits the floor at 2.2 m/s,
  // squashes, and leaves it again; in flight it must be back in its rest shape within 2%.
  const double radius = 0.15;
  SceneSetup s = BuildJson(DropScene(R"({"name": "m", "neo_hookean": {"youngs_modulus": 500,
      "poisson_ratio": 0.3}})", R"("sphere": {"radius": 0.15})", 60));
  std::vector<Vec3> x0(s.state.particles.size());
  for (std::size_t i = 0; i < x0.size(); ++i) x0[s.state.particles.id[i]] = s.state.particles.x[i];
  Workspace ws;
  double impact = 0, rebound = 0, squash = 0, in_flight = 0, last_vy = 0;
  bool flying = false;  // off the floor again: rising and slowing down under gravity alone
  for (int f = 0; f < 60; ++f) {
    Simulate(&s, 1, &ws);
    const double vy = MeanVelocity(s.state.particles).y();
    const double error = ShapeError(s.state.particles, x0, radius);
    squash = std::max(squash, error);
    if (rebound == 0 && vy < 0) impact = std::max(impact, -vy);
    if (vy > 0) rebound = std::max(rebound, vy);
    flying |= vy > 0 && vy < last_vy;
    if (flying) in_flight = std::max(in_flight, error);
    last_vy = vy;
  }
  std::printf("neo-hookean ball: impact %.2f m/s, rebound %.2f m/s, largest shape error %.3f, "
              "in flight after the bounce %.4f\n", impact, rebound, squash, in_flight);
  EXPECT_GT(impact, 2);
  EXPECT_TRUE(flying);
  EXPECT_GT(rebound, 0.8 * impact);
  EXPECT_GT(squash, 0.02);  // it did deform
  EXPECT_LT(in_flight, 0.02);
}

// A fluid slab (viscosity mu, rho = 1, no gravity) 0.5 m long in x, at dx = 1/64, between
// sticky walls whose nodes y <= 2 dx and y >= 30 dx hold v = 0, set moving as
// u_x = u0 sin(k (y - 2 dx)), k = pi / (28 dx): its amplitude decays as exp(-nu k^2 t),
// nu = mu / rho. The fluid fills the walls' cells too, so the no-slip plane is the last wall
// node's with fluid on both sides (fluid that stopped short of the walls would couple to them
// only through their nodes' small weights and slip along them).
// Returns the measured decay rate (1/s) of the amplitude in the slab's middle third.
double ShearWaveDecayRate(double viscosity, double* k_out) {
  const double dx = 1.0 / 64, y_b = 2 * dx, k = M_PI / (28 * dx), u0 = 0.05;
  char json[1024];
  std::snprintf(json, sizeof json, R"({
    "domain": {"extent": {"x": 1, "y": 0.5, "z": 0.15625}, "resolution": 64,
               "walls": {"behavior": "SLIP"},
               "faces": {"y_min": {"behavior": "STICKY"}, "y_max": {"behavior": "STICKY"}}},
    "time": {"frames": 48, "cfl": {}}, "gravity": {},
    "materials": [{"name": "m", "fluid": {"bulk_modulus": 100, "viscosity": %.17g}}],
    "objects": [{"name": "slab", "material": "m", "box": {"size": {"x": 0.5, "y": %.17g, "z": %.17g}},
                 "transform": {"translation": {"x": 0.5, "y": 0.25, "z": 0.078125}}}]})",
                viscosity, 30 * dx, 4 * dx);
  SceneSetup s = BuildJson(json);
  *k_out = k;
  Particles& ps = s.state.particles;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    const double y = std::clamp(ps.x[p].y() - y_b, 0.0, M_PI / k);
    ps.v[p] = Vec3(Real(u0 * std::sin(k * y)), 0, 0);
    ps.c[p] = Mat3::Zero();
    ps.c[p](0, 1) = Real(u0 * k * std::cos(k * y));  // du_x / dy
  }
  // ln(amplitude) against time, least squares over frames 8..48 (after the start-up).
  Workspace ws;
  double st = 0, sa = 0, stt = 0, sta = 0;
  int n = 0;
  for (int f = 1; f <= 48; ++f) {
    Simulate(&s, 1, &ws);
    double num = 0, den = 0;
    for (std::size_t p = 0; p < ps.size(); ++p) {
      if (std::abs(ps.x[p].x() - 0.5) > 0.25 / 3) continue;
      const double mode = std::sin(k * std::clamp(ps.x[p].y() - y_b, 0.0, M_PI / k));
      num += ps.v[p].x() * mode;
      den += mode * mode;
    }
    if (f < 8) continue;
    const double t = s.state.time, a = std::log(num / den);
    st += t, sa += a, stt += t * t, sta += t * a, ++n;
  }
  return -(n * sta - st * sa) / (n * stt - st * st);
}

TEST(MaterialSceneTest, ViscousShearWaveDecaysAtNuKSquared) {
  double k = 0;
  const double mu = 0.02;  // Pa s, rho = 1 kg/m^3: nu = 0.02 m^2/s, nu k^2 = 2.6 / s
  const double rate = ShearWaveDecayRate(mu, &k);
  const double inviscid = ShearWaveDecayRate(0, &k);
  std::printf("shear wave: decay rate %.3f / s, nu k^2 = %.3f / s (inviscid: %.3f / s)\n", rate,
              mu * k * k, inviscid);
  EXPECT_NEAR(rate, mu * k * k, 0.1 * mu * k * k);
  EXPECT_LT(std::abs(inviscid), 0.1 * mu * k * k);
}

// How far (m) a 0.2 x 0.4 x 0.4 m fluid column standing against the x- wall of a 1 m box
// (32^3) has spread along x after 0.3 s, for dynamic viscosity `viscosity` (rho = 1).
double ColumnSpread(double viscosity) {
  char json[1024];
  std::snprintf(json, sizeof json, R"({"domain": {"resolution": 32}, "time": {"frames": 36, "cfl": {}},
    "materials": [{"name": "m", "fluid": {"viscosity": %.17g}}],
    "objects": [{"name": "column", "material": "m", "box": {"size": {"x": 0.2, "y": 0.4, "z": 0.4}},
                 "transform": {"translation": {"x": 0.19375, "y": 0.29375, "z": 0.5}}}]})",
                viscosity);
  SceneSetup s = BuildJson(json);
  auto front = [&] {
    Real x = 0;
    for (const Vec3& p : s.state.particles.x) x = std::max(x, p.x());
    return double(x);
  };
  const double start = front();
  Simulate(&s, 36);
  return front() - start;
}

TEST(MaterialSceneTest, ViscousColumnSpreadsSlowerThanAnInviscidOne) {
  // nu = 0.05 m^2/s: a Reynolds number sqrt(g h) h / nu of about 16.
  const double inviscid = ColumnSpread(0), viscous = ColumnSpread(0.05);
  std::printf("column spread after 0.3 s: inviscid %.3f m, viscosity 0.05 Pa s %.3f m\n", inviscid,
              viscous);
  EXPECT_GT(inviscid, 0.2);
  EXPECT_LT(viscous, 0.7 * inviscid);
  EXPECT_GT(viscous, 0.02);  // it still flows
}

// Every new model in one box: sand, plasticine, Neo-Hookean and a viscous fluid falling
// together at 32^3.
std::string EveryModelScene() {
  return R"({"domain": {"resolution": 32}, "time": {"frames": 10, "cfl": {}},
    "materials": [{"name": "honey", "fluid": {"viscosity": 0.05}},
                  {"name": "clay", "plasticine": {"yield_stress": 20, "hardening": 100}}],
    "objects": [
      {"name": "sand", "material": "sand", "box": {"size": {"x": 0.3, "y": 0.2, "z": 0.3}},
       "transform": {"translation": {"x": 0.3, "y": 0.2, "z": 0.5}}},
      {"name": "clay", "material": "clay", "box": {"size": {"x": 0.2, "y": 0.2, "z": 0.2}},
       "transform": {"translation": {"x": 0.7, "y": 0.2, "z": 0.5}}, "velocity": {"x": -1}},
      {"name": "jelly", "material": "neo_hookean", "sphere": {"radius": 0.1},
       "transform": {"translation": {"x": 0.35, "y": 0.5, "z": 0.5}}},
      {"name": "honey", "material": "honey", "box": {"size": {"x": 0.2, "y": 0.2, "z": 0.2}},
       "transform": {"translation": {"x": 0.7, "y": 0.6, "z": 0.5}}}]})";
}

TEST(MaterialSceneTest, EveryModelIsBitwiseTheSameForOneAndTwoThreads) {
  SceneSetup one, two;
  test::RunOnOneAndTwoThreads(EveryModelScene(), 10, &one, &two);
  test::ExpectSameParticles(one.state.particles, two.state.particles);
  // The plastic models did yield: their plastic state moved.
  int yielded = 0;
  for (const Real jp : one.state.particles.jp) yielded += jp != 1;
  EXPECT_GT(yielded, 100);
}

TEST(MaterialSceneTest, EveryModelResumesACheckpointBitForBit) {
  SceneSetup straight, resumed;
  test::RunStraightAndResumed(EveryModelScene(), 4, 6, &straight, &resumed);
  test::ExpectSameParticles(straight.state.particles, resumed.state.particles);
}

}  // namespace
}  // namespace mpm
