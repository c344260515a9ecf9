// The solver loop: determinism across thread counts, time stepping, blow-up detection,
// cancellation, and two physical scenes (a fluid settling, an elastic cube bouncing).
#include "core/solver.h"

#include <omp.h>

#include <cstring>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/svd3.h"
#include "core/validation.h"
#include "test_particles.h"

namespace mpm {
namespace {

using ::testing::HasSubstr;

// A fluid block, an elastic cube and a snow block in a 32^3 box, all falling.
State MixedScene(const Model& model) {
  State s;
  const Real h = model.dx / 2;
  testing::AddLatticeBox({0.15f, 0.1f, 0.15f}, {0.45f, 0.35f, 0.45f}, h, 0, &s.particles, 1, 0);
  testing::AddLatticeBox({0.55f, 0.3f, 0.3f}, {0.75f, 0.5f, 0.5f}, h, 1, &s.particles, 1, 1);
  testing::AddLatticeBox({0.3f, 0.55f, 0.55f}, {0.5f, 0.7f, 0.75f}, h, 2, &s.particles, 1, 2);
  return s;
}

Model SmallModel() {
  Model m;
  m.resolution = Vec3i::Constant(32);
  m.dx = Real(1) / 32;
  m.time_step.dt = 2e-4;
  return m;
}

bool BitwiseEqual(const Particles& a, const Particles& b) {
  auto same = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0;
  };
  return same(a.x, b.x) && same(a.v, b.v) && same(a.c, b.c) && same(a.f, b.f) &&
         same(a.jp, b.jp) && same(a.j, b.j);
}

TEST(SolverTest, BitwiseIdenticalForAnyThreadCount) {
  const Model model = SmallModel();
  ASSERT_TRUE(ValidateModel(model).ok());
  const State initial = MixedScene(model);
  ASSERT_TRUE(ValidateState(model, initial).ok());
  std::vector<State> results;
  // The last run takes P2G, the grid update and G2P as three stages instead of one pass.
  for (int threads : {1, 2, 4, 2, 2}) {
    omp_set_num_threads(threads);
    State s = initial;
    Workspace ws;
    ws.fuse_transfers = results.size() < 4;
    for (int i = 0; i < 100; ++i) ASSERT_TRUE(Step(model, model.time_step.dt, &s, &ws).ok());
    results.push_back(std::move(s));
  }
  omp_set_num_threads(omp_get_num_procs());
  // The particles really moved and deformed, and every run agrees to the bit.
  EXPECT_GT((results[0].particles.x[0] - initial.particles.x[0]).norm(), 1e-4f);
  for (std::size_t r = 1; r < results.size(); ++r)
    EXPECT_TRUE(BitwiseEqual(results[0].particles, results[r].particles)) << "run " << r;
}

TEST(SolverTest, FixedPolicySplitsFrameIntoEqualSubsteps) {
  Model model = SmallModel();
  model.time_step.dt = 1e-4;
  State s = MixedScene(model);
  Workspace ws;
  ASSERT_TRUE(AdvanceFrame(model, &s, &ws).ok());
  EXPECT_EQ(s.substep, 84);  // ceil((1/120) / 1e-4)
  EXPECT_EQ(s.frame, 1);
  EXPECT_EQ(s.time, 1.0 / 120);
  ASSERT_TRUE(AdvanceFrame(model, &s, &ws).ok());
  EXPECT_EQ(s.substep, 168);
  EXPECT_EQ(s.time, 2.0 / 120);
}

TEST(SolverTest, CflPolicyKeepsTheViscousBound) {
  Model model = SmallModel();
  model.time_step.mode = TimeStepMode::kCfl;
  State s = MixedScene(model);
  EXPECT_EQ(MaxKinematicViscosity(model, s), 0);  // no viscous fluid
  for (Material& m : model.materials)
    if (m.type == MaterialType::kFluid) m.viscosity = 3;
  // nu = mu V0 / m = mu / rho.
  const double rho = double(s.particles.mass[0]) / double(s.particles.vol0[0]);
  EXPECT_NEAR(MaxKinematicViscosity(model, s), 3 / rho, 1e-6 * 3 / rho);
  const double nu = 1;
  EXPECT_DOUBLE_EQ(CflTimeStep(model, 0, 0, nu), std::min(model.time_step.dt_max,
                                                          double(model.dx) * model.dx / (6 * nu)));
  EXPECT_DOUBLE_EQ(CflTimeStep(model, 0, 0, 1e-12), model.time_step.dt_max);
}

TEST(SolverTest, CflPolicyRespectsWaveSpeedAndLandsOnFrames) {
  Model model = SmallModel();
  model.time_step.mode = TimeStepMode::kCfl;
  State s = MixedScene(model);
  // Elastic P-wave speed sqrt((lambda + 2 mu) / rho) at rho = 1 bounds dt at rest.
  const double c = std::sqrt(double(model.materials[1].WaveModulus()));
  EXPECT_NEAR(MaxWaveSpeed(model, s), c, 1e-3 * c);
  EXPECT_DOUBLE_EQ(CflTimeStep(model, 0, c), model.time_step.wave_cfl * model.dx / c);
  EXPECT_DOUBLE_EQ(CflTimeStep(model, 1000, c), model.time_step.cfl * model.dx / 1000);
  Workspace ws;
  for (int f = 0; f < 3; ++f) ASSERT_TRUE(AdvanceFrame(model, &s, &ws).ok());
  EXPECT_EQ(s.time, 3 * model.frame_dt);
  const double dt_bound = model.time_step.wave_cfl * model.dx / c;
  EXPECT_GE(double(s.substep), 3 * model.frame_dt / dt_bound);
}

TEST(SolverTest, CancelStopsBetweenSubsteps) {
  const Model model = SmallModel();
  State s = MixedScene(model);
  Workspace ws;
  int calls = 0;
  const Status st = AdvanceFrame(model, &s, &ws, [&] { return ++calls > 3; });
  EXPECT_EQ(st.code(), StatusCode::kCancelled);
  EXPECT_EQ(s.substep, 3);
  EXPECT_EQ(s.frame, 0);
}

TEST(SolverTest, NonFiniteValueStopsWithStepMaterialAndParticle) {
  const Model model = SmallModel();
  State s = MixedScene(model);
  Workspace ws;
  ASSERT_TRUE(Step(model, model.time_step.dt, &s, &ws).ok());
  // Corrupt one elastic particle's deformation gradient.
  std::size_t victim = 0;
  while (s.particles.material[victim] != 1) ++victim;
  s.particles.f[victim](0, 0) = std::numeric_limits<Real>::quiet_NaN();
  const Status st = Step(model, model.time_step.dt, &s, &ws);
  EXPECT_EQ(st.code(), StatusCode::kAborted);
  EXPECT_THAT(st.message(), HasSubstr("substep 2"));
  EXPECT_THAT(st.message(), HasSubstr("particle " + std::to_string(victim)));
  EXPECT_THAT(st.message(), HasSubstr("material elastic"));
  EXPECT_THAT(st.message(), HasSubstr("non-finite deformation gradient"));
}

TEST(SolverTest, RunawayVelocityStops) {
  const Model model = SmallModel();
  State s = MixedScene(model);
  s.particles.v[5] = Vec3(1e5f, 0, 0);
  Workspace ws;
  const Status st = Step(model, model.time_step.dt, &s, &ws);
  EXPECT_EQ(st.code(), StatusCode::kAborted);
  EXPECT_THAT(st.message(), HasSubstr("runaway velocity"));
}

double KineticEnergy(const Particles& ps) {
  double e = 0;
  for (std::size_t p = 0; p < ps.size(); ++p) e += 0.5 * ps.mass[p] * ps.v[p].squaredNorm();
  return e;
}

TEST(SolverTest, FluidBlockSettlesOnTheFloorKeepingItsVolume) {
  Model model;
  model.resolution = Vec3i(16, 32, 16);
  model.dx = Real(1) / 32;  // a 0.5 x 1 x 0.5 m tank
  model.time_step.mode = TimeStepMode::kCfl;
  State s;
  const Real h = model.dx / 2;
  const Real floor = model.bound * model.dx;
  testing::AddLatticeBox({floor, 0.3f, floor}, {0.5f - floor, 0.5f, 0.5f - floor}, h, 0,
                         &s.particles);
  ASSERT_TRUE(ValidateState(model, s).ok());
  double volume0 = 0;
  for (Real v : s.particles.vol0) volume0 += v;
  Workspace ws;
  double peak = 0;
  for (int f = 0; f < 240; ++f) {  // 2 s
    const Status st = AdvanceFrame(model, &s, &ws);
    ASSERT_TRUE(st.ok()) << "frame " << f << ": " << st.ToString();
    peak = std::max(peak, KineticEnergy(s.particles));
  }
  double volume = 0, max_y = 0, min_y = 1;
  for (std::size_t p = 0; p < s.particles.size(); ++p) {
    volume += s.particles.vol0[p] * s.particles.j[p];
    max_y = std::max(max_y, double(s.particles.x[p](1)));
    min_y = std::min(min_y, double(s.particles.x[p](1)));
  }
  // At rest: kinetic energy a small fraction of the impact's, the layer on the floor.
  EXPECT_LT(KineticEnergy(s.particles), 0.02 * peak);
  EXPECT_NEAR(volume, volume0, 0.03 * volume0);
  EXPECT_GT(min_y, floor - model.dx);
  EXPECT_LT(max_y, floor + 0.2 * 1.15 + model.dx);  // 0.2 m layer, slightly compressed
}

TEST(SolverTest, ElasticCubeBouncesAndKeepsItsShape) {
  Model model = SmallModel();
  model.time_step.dt = 1e-4;
  State s;
  testing::AddLatticeBox({0.4f, 0.4f, 0.4f}, {0.6f, 0.6f, 0.6f}, model.dx / 2, 1, &s.particles);
  Workspace ws;
  auto centroid_velocity = [&] {
    double v = 0;
    for (const Vec3& pv : s.particles.v) v += pv(1);
    return v / double(s.particles.size());
  };
  bool fell = false, bounced = false;
  for (int f = 0; f < 60 && !bounced; ++f) {
    ASSERT_TRUE(AdvanceFrame(model, &s, &ws).ok());
    const double vy = centroid_velocity();
    fell = fell || vy < -1.0;
    bounced = fell && vy > 0.3;
  }
  EXPECT_TRUE(fell);
  EXPECT_TRUE(bounced);
  // After the bounce the cube is still a cube: F is near a rotation everywhere.
  for (int f = 0; f < 10; ++f) ASSERT_TRUE(AdvanceFrame(model, &s, &ws).ok());
  Real worst = 0;
  for (const Mat3& f : s.particles.f) {
    Mat3 u, v;
    Vec3 sigma;
    Svd3(f, &u, &sigma, &v);
    worst = std::max(worst, (sigma - Vec3::Ones()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 0.1f);
  Vec3 lo = Vec3::Constant(1), hi = Vec3::Zero();
  for (const Vec3& x : s.particles.x) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  const Vec3 size = hi - lo;
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(size(a), 0.2 - model.dx / 2, 0.02) << "axis " << a;
}

}  // namespace
}  // namespace mpm
