// P2G and G2P: conservation and APIC exactness (Jiang et al. 2015: affine fields are exact).
#include "core/transfer.h"

#include <cstring>
#include <map>
#include <random>
#include <tuple>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/bspline_weights.h"
#include "core/constitutive/corotated.h"
#include "core/constitutive/fluid.h"
#include "core/constitutive/neo_hookean.h"
#include "core/constitutive/plasticine.h"
#include "core/constitutive/sand.h"
#include "core/constitutive/snow.h"
#include "core/grid_update.h"
#include "core/sparse_grid.h"
#include "core/svd3.h"
#include "test_particles.h"

namespace mpm {
namespace {

// Random fluid particles (J = 1, so no stress) in the middle of a 32^3 domain.
Particles RandomParticles(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0.3, 0.7), vel(-1, 1), mass(0.5, 2);
  Particles ps;
  for (int i = 0; i < n; ++i) {
    const Real m = Real(mass(rng)) * 1e-5f;
    ps.Add(Vec3(Real(pos(rng)), Real(pos(rng)), Real(pos(rng))),
           Vec3(Real(vel(rng)), Real(vel(rng)), Real(vel(rng))), m, m, 0, 0);
  }
  return ps;
}

struct Totals {
  double mass = 0;
  Vec3d momentum = Vec3d::Zero();
};

// P2G, grid update, G2P on a freshly binned grid; false if any stage reported a fault.
bool RoundTrip(const Model& model, Real dt, Particles* ps) {
  SparseGrid grid;
  grid.Configure(model.resolution);
  grid.Rebuild(ps->x, model.dx);
  if (ParticleToGrid(model, dt, ps, &grid).any()) return false;
  UpdateGrid(model, dt, &grid);
  return !GridToParticle(model, dt, grid, ps).fault.any();
}

Totals GridTotals(const SparseGrid& grid) {
  Totals t;
  for (int s = 0; s < grid.num_blocks(); ++s)
    for (int n = 0; n < kBlockNodes; ++n) {
      const GridNode& node = grid.block_nodes(s)[n];
      t.mass += node.m;
      t.momentum += Vec3d(node.v[0], node.v[1], node.v[2]);
    }
  return t;
}

Totals ParticleTotals(const Particles& ps) {
  Totals t;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    t.mass += ps.mass[p];
    t.momentum += (ps.v[p] * ps.mass[p]).cast<double>();
  }
  return t;
}

TEST(TransferTest, P2GConservesMassAndMomentum) {
  const Model model = testing::WeightlessModel(32);
  Particles ps = RandomParticles(2000, 1);
  // Give the particles random affine matrices too: they must not create net momentum.
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-5, 5);
  for (auto& c : ps.c) c = Mat3::NullaryExpr([&] { return Real(u(rng)); });
  const Totals before = ParticleTotals(ps);
  SparseGrid grid;
  grid.Configure(model.resolution);
  grid.Rebuild(ps.x, model.dx);
  ASSERT_FALSE(ParticleToGrid(model, 1e-4f, &ps, &grid).any());
  const Totals after = GridTotals(grid);
  EXPECT_NEAR(after.mass, before.mass, 1e-6 * before.mass);
  EXPECT_LT((after.momentum - before.momentum).norm(), 1e-5 * before.mass);
}

TEST(TransferTest, RoundTripConservesMomentumWithoutForces) {
  const Model model = testing::WeightlessModel(32);
  Particles ps = RandomParticles(2000, 3);
  const Totals before = ParticleTotals(ps);
  ASSERT_TRUE(RoundTrip(model, 1e-4f, &ps));
  const Totals after = ParticleTotals(ps);
  EXPECT_EQ(after.mass, before.mass);
  EXPECT_LT((after.momentum - before.momentum).norm(), 1e-5 * before.mass);
}

// Every particle carries the affine field v(x) = A x + b with C = A; P2G then G2P must return
// v(x_p) and C = A for any sampling (the quadratic B-spline's D = dx^2 / 4 I).
void ExpectAffineFieldSurvives(const Mat3& a, const Vec3& b) {
  const Model model = testing::WeightlessModel(32);
  Particles ps = RandomParticles(500, 4);
  for (std::size_t p = 0; p < ps.size(); ++p) {
    ps.v[p] = a * ps.x[p] + b;
    ps.c[p] = a;
  }
  const std::vector<Vec3> x0 = ps.x;
  const Real dt = 1e-4f;
  ASSERT_TRUE(RoundTrip(model, dt, &ps));
  for (std::size_t p = 0; p < ps.size(); ++p) {
    const Vec3 expected_v = a * x0[p] + b;
    ASSERT_LT((ps.v[p] - expected_v).norm(), 2e-5f) << "particle " << p;
    ASSERT_LT((ps.c[p] - a).norm(), 2e-3f * (1 + a.norm())) << "particle " << p;
    ASSERT_LT((ps.x[p] - (x0[p] + dt * expected_v)).norm(), 1e-6f) << "particle " << p;
  }
}

TEST(TransferTest, UniformVelocityIsExact) {
  ExpectAffineFieldSurvives(Mat3::Zero(), Vec3(0.3f, -1.2f, 0.7f));
}

TEST(TransferTest, RigidRotationIsExact) {
  const Vec3 omega(0.5f, -2.0f, 1.0f), centre(0.5f, 0.5f, 0.5f);
  Mat3 skew;
  skew << 0, -omega(2), omega(1), omega(2), 0, -omega(0), -omega(1), omega(0), 0;
  ExpectAffineFieldSurvives(skew, -skew * centre);
}

TEST(TransferTest, UniformVelocityGivesZeroAffineMatrix) {
  const Model model = testing::WeightlessModel(32);
  Particles ps = RandomParticles(300, 5);
  for (auto& v : ps.v) v = Vec3(1, 2, 3);
  ASSERT_TRUE(RoundTrip(model, 1e-4f, &ps));
  for (std::size_t p = 0; p < ps.size(); ++p) {
    EXPECT_LT((ps.v[p] - Vec3(1, 2, 3)).norm(), 1e-5f);
    EXPECT_LT(ps.c[p].norm(), 2e-3f);
    EXPECT_NEAR(ps.j[p], 1, 1e-6f);  // tr C ~ 0 keeps the fluid's J
  }
}

TEST(TransferTest, FluidJFollowsTraceOfC) {
  // A uniform expansion v = e (x - c) has tr C = 3 e: J grows by (1 + 3 e dt) per step.
  const Model model = testing::WeightlessModel(32);
  Particles ps = RandomParticles(200, 6);
  const Real e = 0.5f, dt = 1e-3f;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    ps.v[p] = e * (ps.x[p] - Vec3::Constant(0.5f));
    ps.c[p] = e * Mat3::Identity();
  }
  ASSERT_TRUE(RoundTrip(model, dt, &ps));
  for (std::size_t p = 0; p < ps.size(); ++p) EXPECT_NEAR(ps.j[p], 1 + 3 * e * dt, 1e-5f);
}

TEST(TransferTest, NonFiniteVelocityIsReportedWithLowestParticle) {
  const Model model = testing::WeightlessModel(32);
  Particles ps = RandomParticles(300, 7);
  ps.v[17] = Vec3::Constant(std::numeric_limits<Real>::quiet_NaN());
  ps.v[250] = Vec3::Constant(std::numeric_limits<Real>::infinity());
  SparseGrid grid;
  grid.Configure(model.resolution);
  grid.Rebuild(ps.x, model.dx);
  ParticleToGrid(model, 1e-4f, &ps, &grid);
  UpdateGrid(model, 1e-4f, &grid);
  const GridToParticleResult r = GridToParticle(model, 1e-4f, grid, &ps);
  ASSERT_TRUE(r.fault.any());
  // The NaN spreads to neighbours through the grid; the lowest index among them is reported.
  EXPECT_LE(r.fault.particle, 17u);
  EXPECT_STREQ(r.fault.what, "non-finite velocity");
}

// Snow whose singular values lie inside the clamp band [1 - theta_c, 1 + theta_s] keeps F and
// Jp as they are (no SVD is spent on it); outside the band the clamp moves the excess into Jp.
TEST(TransferTest, SnowInsideTheBandKeepsFAndJpOutsideIsClamped) {
  const Model model = testing::WeightlessModel(32);
  const Material& snow = model.materials[2];
  ASSERT_EQ(snow.type, MaterialType::kSnow);
  Particles ps;
  const Real m = 1e-5f;
  ps.Add(Vec3(0.4f, 0.4f, 0.4f), Vec3::Zero(), m, m, 2, 0);
  ps.Add(Vec3(0.6f, 0.6f, 0.6f), Vec3::Zero(), m, m, 2, 0);
  const Mat3 r = Eigen::AngleAxis<Real>(Real(0.7), Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Mat3 inside = r * Vec3(1.002f, 0.99f, 0.98f).asDiagonal();
  ps.f[0] = inside;
  ps.f[1] = r * Vec3(1.02f, 1, 1).asDiagonal();
  ps.jp[0] = ps.jp[1] = Real(0.9);  // C = 0: F is not advanced, only projected
  SparseGrid grid;
  grid.Configure(model.resolution);
  grid.Rebuild(ps.x, model.dx);
  ASSERT_FALSE(ParticleToGrid(model, Real(1e-4), &ps, &grid).any());
  EXPECT_EQ(ps.f[0], inside);
  EXPECT_EQ(ps.jp[0], Real(0.9));
  const Svd3Result<Real> clamped = Svd3(ps.f[1]);
  EXPECT_NEAR(clamped.sigma(0), 1 + snow.theta_s, 1e-6);
  EXPECT_NEAR(clamped.sigma(2), 1, 1e-6);
  EXPECT_NEAR(ps.jp[1], 0.9 * 1.02 / (1 + double(snow.theta_s)), 1e-6);
}

// P2G's batched paths (stress across vector lanes, SVDs across lanes, one particle at a time)
// against the one-particle models evaluated here: particles of every model, mixed in the
// batches of one block, some snow outside its band and some elastic F inverted (the SVD
// fallbacks); the updated F and Jp and every node's mass and momentum.
TEST(TransferTest, P2GStressOfMixedBatchesIsEachModelsOwn) {
  Model model = testing::WeightlessModel(32);
  Material sand, plasticine, neo, honey = model.materials[0];
  sand.type = MaterialType::kSand;
  sand.cohesion = 20;
  plasticine.type = MaterialType::kPlasticine;
  plasticine.yield_stress = 30;
  neo.type = MaterialType::kNeoHookean;
  honey.viscosity = 0.5f;
  for (const Material& m : {sand, plasticine, neo, honey}) model.materials.push_back(m);
  const int kModels = static_cast<int>(model.materials.size());  // fluid, elastic, snow, ...
  std::mt19937 rng(11);
  std::uniform_real_distribution<Real> in_block(0.02f, 0.1f), small(-0.05f, 0.05f), rate(-20, 20);
  Particles ps;
  for (int i = 0; i < 70; ++i) {
    const Real m = 1e-5f * (1 + Real(i % 5) / 4);
    const auto material = static_cast<std::uint16_t>(i * 3 % kModels);
    ps.Add(Vec3(0.5f + in_block(rng), 0.5f + in_block(rng), 0.5f + in_block(rng)),
           Vec3(small(rng), small(rng), small(rng)), m, m * Real(1.1), material, 0);
    Mat3 f = Mat3::Identity(), c;
    for (int k = 0; k < 9; ++k) {
      f.data()[k] += 4 * small(rng);  // stretches up to about 20%: snow leaves its band
      c.data()[k] = rate(rng);
    }
    if (material == 1 && i % 3 == 0) f.col(0) = -f.col(0);  // inverted: the SVD fallback
    ps.f[std::size_t(i)] = f;
    ps.c[std::size_t(i)] = c;
    ps.jp[std::size_t(i)] = material == 2 ? Real(0.95) : Real(1);
    ps.j[std::size_t(i)] = 1 + small(rng);
  }
  const Particles before = ps;
  const Real dt = 1e-4f;
  SparseGrid grid;
  grid.Configure(model.resolution);
  grid.Rebuild(ps.x, model.dx);
  ASSERT_FALSE(ParticleToGrid(model, dt, &ps, &grid).any());

  // The reference, one particle at a time, in double where it adds up.
  std::map<std::tuple<int, int, int>, Eigen::Vector4d> nodes;
  int outside_band = 0;
  for (std::size_t p = 0; p < before.size(); ++p) {
    SCOPED_TRACE(p);
    const Material& mat = model.materials[before.material[p]];
    const Real mu = mat.Mu(), lambda = mat.Lambda();
    Mat3 f = (Mat3::Identity() + dt * before.c[p]) * before.f[p];
    Real jp = before.jp[p];
    Mat3 tau;
    if (mat.type == MaterialType::kFluid) {
      tau = fluid::KirchhoffStress(mat.bulk_modulus, before.j[p]) +
            fluid::ViscousStress(mat.viscosity, before.c[p], before.j[p]);
      f = before.f[p];
    } else if (mat.type == MaterialType::kNeoHookean) {
      tau = neo_hookean::KirchhoffStress(f, mu, lambda);
    } else {
      const Svd3Result<Real> svd = Svd3(f);
      Vec3 sigma = svd.sigma;
      if (mat.type == MaterialType::kSand) {
        tau = sand::ReturnMapping({mu, lambda, mat.SandAlpha(), mat.SandTipStrain()}, svd.u, sigma, svd.v, &f, &jp);
      } else if (mat.type == MaterialType::kPlasticine) {
        tau = plasticine::ReturnMapping({mu, lambda, mat.yield_stress, mat.plastic_hardening}, svd.u, sigma,
                                        svd.v, &f, &jp);
      } else {
        const Real h = mat.type == MaterialType::kSnow ? snow::Hardening(mat.hardening, jp) : Real(1);
        if (mat.type == MaterialType::kSnow) {
          const Real jp_before = jp;
          jp = snow::ProjectPlasticity(&sigma, jp, mat.theta_c, mat.theta_s);
          outside_band += jp != jp_before;
          f = svd.u * sigma.asDiagonal() * svd.v.transpose();
        }
        tau = corotated::KirchhoffStress(f, svd.u, sigma, svd.v, mu * h, lambda * h);
      }
    }
    const Real scale = 1 + f.norm();
    EXPECT_LT((ps.f[p] - f).norm(), 2e-5f * scale);
    EXPECT_NEAR(ps.jp[p], jp, 2e-5f * std::abs(jp));
    // Scatter: w (m v + (m C - 4 dt / dx^2 V0 tau) (x_i - x_p)).
    const Eigen::Matrix3d a = (before.mass[p] * before.c[p].cast<double>() -
                               (4.0 * dt / (model.dx * model.dx)) * before.vol0[p] * tau.cast<double>());
    const BSplineStencil st = QuadraticStencil(before.x[p] / model.dx);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) {
          const double w = double(st.w[0][i]) * st.w[1][j] * st.w[2][k];
          const Eigen::Vector3d offset =
              (Eigen::Vector3d(st.base(0) + i, st.base(1) + j, st.base(2) + k) * double(model.dx) -
               before.x[p].cast<double>());
          const Eigen::Vector3d mv = before.mass[p] * before.v[p].cast<double>() + a * offset;
          Eigen::Vector4d& node = nodes.try_emplace({st.base(0) + i, st.base(1) + j, st.base(2) + k},
                                                    Eigen::Vector4d::Zero()).first->second;
          node += w * Eigen::Vector4d(mv(0), mv(1), mv(2), before.mass[p]);
        }
  }
  EXPECT_GT(outside_band, 0);  // the snow clamp's path is taken
  double largest = 0;
  for (const auto& [key, node] : nodes) largest = std::max(largest, node.head<3>().cwiseAbs().maxCoeff());
  for (const auto& [key, node] : nodes) {
    const auto [i, j, k] = key;
    const int slot = grid.FindBlock(Vec3i(i, j, k));
    ASSERT_GE(slot, 0);
    const GridNode& g = grid.block_nodes(slot)[NodeInBlock(i % kBlockWidth, j % kBlockWidth, k % kBlockWidth)];
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(g.v[c], node(c), 1e-4 * largest) << i << " " << j << " " << k;
    EXPECT_NEAR(g.m, node(3), 1e-6 * node(3) + 1e-12);
  }
}

TEST(TransferTest, FusedStagesEqualSeparateStagesBitwise) {
  // Fluid under compression and an elastic box near the floor walls, with gravity.
  Model model = testing::WeightlessModel(32);
  model.gravity = Vec3(0, -9.8f, 0);
  // Materials 0 and 1: the seed's fluid and elastic (Model's defaults).
  Particles ps;
  testing::AddLatticeBox(Vec3(0.15f, 0.1f, 0.2f), Vec3(0.5f, 0.4f, 0.6f), 0.011f, 0, &ps);
  testing::AddLatticeBox(Vec3(0.55f, 0.1f, 0.3f), Vec3(0.85f, 0.3f, 0.7f), 0.013f, 1, &ps);
  for (std::size_t p = 0; p < ps.size(); ++p) {
    ps.j[p] = 0.97f;
    ps.v[p] = Vec3(0.3f, -1.2f, 0.1f);
    ps.f[p] = Mat3::Identity() * 1.01f;
  }
  SparseGrid separate, fused;
  for (SparseGrid* g : {&separate, &fused}) {
    g->Configure(model.resolution);
    g->Rebuild(ps.x, model.dx);
  }
  Particles a = ps, b = ps;
  ASSERT_FALSE(ParticleToGrid(model, 1e-4f, &a, &separate).any());
  UpdateGrid(model, 1e-4f, &separate);
  ASSERT_FALSE(ParticleToGrid(model, 1e-4f, &b, &fused, /*update_grid=*/true).any());
  ASSERT_EQ(separate.num_blocks(), fused.num_blocks());
  bool moving = false;
  for (int s = 0; s < separate.num_blocks(); ++s)
    for (int n = 0; n < kBlockNodes; ++n) {
      const GridNode &x = separate.block_nodes(s)[n], &y = fused.block_nodes(s)[n];
      ASSERT_EQ(0, std::memcmp(&x, &y, sizeof x)) << "block " << s << " node " << n;
      moving = moving || x.v[1] != 0;
    }
  EXPECT_TRUE(moving);

  // The one-pass transfers (P2G, grid update, G2P) equal the three stages, for the particles
  // and the grid.
  Particles c = ps;
  SparseGrid one_pass;
  one_pass.Configure(model.resolution);
  one_pass.Rebuild(ps.x, model.dx);
  GridToParticleResult g2p_one_pass;
  ASSERT_FALSE(ParticleToGridToParticle(model, 1e-4f, &c, &one_pass, &g2p_one_pass).any());
  const GridToParticleResult g2p = GridToParticle(model, 1e-4f, separate, &a);
  EXPECT_EQ(g2p.max_speed, g2p_one_pass.max_speed);
  EXPECT_FALSE(g2p_one_pass.fault.any());
  for (int s = 0; s < separate.num_blocks(); ++s)
    ASSERT_EQ(0, std::memcmp(separate.block_nodes(s), one_pass.block_nodes(s), sizeof(GridNode) * kBlockNodes));
  for (std::size_t p = 0; p < ps.size(); ++p) {
    ASSERT_EQ(a.x[p], c.x[p]) << p;
    ASSERT_EQ(a.v[p], c.v[p]) << p;
    ASSERT_EQ(a.c[p], c.c[p]) << p;
    ASSERT_EQ(a.f[p], c.f[p]) << p;
    ASSERT_EQ(a.j[p], c.j[p]) << p;
  }
  EXPECT_NE(a.x[0], ps.x[0]);  // G2P moved them
}

}  // namespace
}  // namespace mpm
