// The clamped redundancy resolution and what it rests on: the Goldfarb-Idnani QP against brute-force enumeration
// of active sets, the fast evaluation path of the controller against an independent SVD evaluation of eq. (9),
// the joint limits held by the clamped input, no allocation in the clamped step, and the O(n) head velocity of
// the simulator against the model's A and B.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "snakecpp/control/two_point_controller.hpp"
#include "snakecpp/planar/simulator.hpp"
#include "snakecpp/control/mode_selection.hpp"
#include "snakecpp/planar/modes.hpp"
#include "snakecpp/control/redundancy.hpp"

// Counting allocator for this test binary: the step under test must not touch the heap.
#include "allocation_counter.hpp"
using snakecpp::test::allocations;
#include "paper_setting.hpp"

using namespace snakecpp;
using snakecpp::test::kL;
using snakecpp::test::paper_phi;

namespace {

// Brute force: the minimiser of 1/2 x'Gx + g'x over every subset S of at most dim constraints taken as
// equalities, kept if feasible and with non-negative multipliers; the best such point is the optimum.
bool brute_force_qp(const Eigen::MatrixXd& G, const Eigen::VectorXd& g, const Eigen::MatrixXd& C,
                    const Eigen::VectorXd& d, Eigen::VectorXd& best) {
  const int n = static_cast<int>(G.rows()), m = static_cast<int>(C.cols());
  double best_f = std::numeric_limits<double>::infinity();
  for (unsigned mask = 0; mask < (1u << m); ++mask) {
    std::vector<int> S;
    for (int j = 0; j < m; ++j)
      if (mask & (1u << j)) S.push_back(j);
    if (static_cast<int>(S.size()) > n) continue;
    const int q = static_cast<int>(S.size());
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + q, n + q);
    Eigen::VectorXd rhs(n + q);
    K.topLeftCorner(n, n) = G;
    rhs.head(n) = -g;
    for (int i = 0; i < q; ++i) {
      K.block(0, n + i, n, 1) = C.col(S[i]);
      K.block(n + i, 0, 1, n) = C.col(S[i]).transpose();
      rhs(n + i) = d(S[i]);
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (lu.rank() < n + q) continue;
    const Eigen::VectorXd sol = lu.solve(rhs);
    const Eigen::VectorXd x = sol.head(n);
    if ((C.transpose() * x - d).maxCoeff() > 1e-9) continue;
    if (q > 0 && sol.tail(q).minCoeff() < -1e-9) continue;  // G x + g + C_S lambda = 0 needs lambda >= 0
    const double f = 0.5 * x.dot(G * x) + g.dot(x);
    if (f < best_f) {
      best_f = f;
      best = x;
    }
  }
  return std::isfinite(best_f);
}
}  // namespace

TEST(SmallQP, MatchesBruteForceEnumerationOfActiveSets) {
  std::mt19937 rng(11);
  std::normal_distribution<double> N01(0, 1);
  int feasible_cases = 0, infeasible_cases = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 4, m = 1 + trial % 9;
    Eigen::MatrixXd R(n, n);
    for (int i = 0; i < n * n; ++i) R.data()[i] = N01(rng);
    const Eigen::MatrixXd G = R * R.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd g(n), d(m);
    Eigen::MatrixXd C(n, m);
    for (int i = 0; i < n; ++i) g(i) = 3 * N01(rng);
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i < n; ++i) C(i, j) = N01(rng);
      d(j) = N01(rng);
    }
    SmallQP qp;
    qp.reset(n);
    qp.hessian() = G;
    qp.linear() = g;
    for (int j = 0; j < m; ++j) ASSERT_TRUE(qp.add_constraint(C.col(j), d(j)));
    const bool ok = qp.solve();
    Eigen::VectorXd best;
    const bool exists = brute_force_qp(G, g, C, d, best);
    ASSERT_EQ(ok, exists) << "trial " << trial << " status " << static_cast<int>(qp.status());
    if (!ok) {
      EXPECT_EQ(qp.status(), QPStatus::infeasible);
      ++infeasible_cases;
      continue;
    }
    ++feasible_cases;
    const Eigen::VectorXd x = qp.solution();
    EXPECT_LT((x - best).norm(), 1e-7 * (1 + best.norm())) << "trial " << trial;
    EXPECT_LE((C.transpose() * x - d).maxCoeff(), 1e-9);
  }
  // The random problems cover both outcomes.
  EXPECT_GT(feasible_cases, 100);
  EXPECT_GT(infeasible_cases, 5);
}

TEST(SmallQP, DetectsContradictoryBoundsAndNonConvexity) {
  SmallQP qp;
  qp.reset(1);
  qp.set_identity_hessian();
  qp.linear() << 0;
  Eigen::Matrix<double, 1, 1> one;
  one << 1;
  qp.add_constraint(one, -1.0);   // x <= -1
  qp.add_constraint(-one, -1.0);  // x >= 1
  EXPECT_FALSE(qp.solve());
  EXPECT_EQ(qp.status(), QPStatus::infeasible);
  qp.reset(2);
  qp.hessian() << 1, 0, 0, -1;
  EXPECT_FALSE(qp.solve());
  EXPECT_EQ(qp.status(), QPStatus::not_convex);
}

// The fast path (k_{u,3} = 0) against eq. (9) evaluated independently with an SVD of Bt, and eta against
// finite differences of V_u.
TEST(Redundancy, FastPathIsEquation9) {
  for (int n : {8, 9, 11}) {
    PlanarModeld m(n, kL);
    ControllerGains g;
    g.u_lim = 0;
    TwoPointController c(m, n - 1, g);
    const auto modes = candidate_modes(n, n - 1, ModeRules{});
    std::mt19937 rng(5 + n);
    std::uniform_real_distribution<double> U(-1.3, 1.3);
    for (int trial = 0; trial < 20; ++trial) {
      VectorN<double> phi(n);
      for (int i = 0; i < n; ++i) phi(i) = U(rng);
      const Vector3<double> head(0.1, -0.2, U(rng));
      const Grounded mode = modes[(trial * 7) % modes.size()];
      Vector6<double> w_d = c.regulated(head, phi);
      w_d(1) += 0.01;
      w_d(5) -= 0.03;
      Vector6<double> w_d_dot;
      w_d_dot << -0.003, -0.003, -0.013, -0.016, -0.0036, 0.0087;
      const ControlInput in = c.input(head, phi, mode, w_d, w_d_dot);
      MatrixA6<double> At;
      MatrixBn<double> Bt;
      m.two_point_matrices(head, phi, mode, n - 1, At, Bt);
      const Eigen::MatrixXd B = Bt, A = At;
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const Eigen::MatrixXd pinv = svd.solve(Eigen::MatrixXd::Identity(B.rows(), B.rows()));
      VectorN<double> eta;
      c.subtask_cost(head, phi, mode, &eta);
      const Eigen::VectorXd r = w_d_dot + g.Kp.cwiseProduct(in.error);
      const Eigen::VectorXd eta_d = eta;
      const Eigen::VectorXd expect =
          pinv * A * r + (Eigen::MatrixXd::Identity(n, n) - pinv * B) * (g.kv * eta_d);
      ASSERT_EQ(in.status, InputStatus::ok);
      EXPECT_LT((Eigen::VectorXd(in.u) - expect).norm(), 1e-8 * (1 + expect.norm())) << "n " << n << " trial " << trial;
      EXPECT_NEAR(in.s_min_B, svd.singularValues().minCoeff(), 1e-10);
      EXPECT_NEAR(in.V_m, svd.singularValues().minCoeff(), 1e-10);
      const double h = 1e-6;
      for (int j = 0; j < n; ++j) {
        VectorN<double> e = VectorN<double>::Zero(n);
        e(j) = h;
        const double fd = (c.subtask_cost(head, phi + e, mode) - c.subtask_cost(head, phi - e, mode)) / (2 * h);
        EXPECT_NEAR(eta(j), fd, 1e-6 * std::max(1.0, std::abs(fd))) << "n " << n << " joint " << j;
      }
      // V_{u,2} = det(At^T At) is computed as det(A_sigma^T A_sigma) (a Schur complement) on the fast path; the
      // first version's way (an SVD of At, the model's derivative matrices) is taken when k_{u,3} > 0, here
      // negligibly small, and must give the same V_u and eta.
      ControllerGains g_svd = g;
      g_svd.ku(2) = 1e-300;
      TwoPointController c_svd(m, n - 1, g_svd);
      VectorN<double> eta_svd;
      const double V_svd = c_svd.subtask_cost(head, phi, mode, &eta_svd);
      EXPECT_NEAR(c.subtask_cost(head, phi, mode), V_svd, 1e-12 * std::max(1.0, std::abs(V_svd)));
      EXPECT_LT((eta - eta_svd).norm(), 1e-10 * std::max(1.0, eta_svd.norm())) << "n " << n << " trial " << trial;
    }
  }
}

// The two paths of eq. (9) side by side, through the steps of namespace two_point on two workspaces: where G is well
// conditioned, the fast path (Cholesky factor of G) and the SVD path (pseudo-inverse of Bt) give the same main input,
// redundant direction, V_u, eta and min s(Bt); with more grounded wheels than joints allow (n_sigma + 3 > n) the
// fast path refuses and the SVD path reports that Bt has no full row rank.
TEST(Redundancy, FastAndSvdPathsAgree) {
  const int n = 9;
  PlanarModeld m(n, kL);
  ControllerGains g;
  g.ku(2) = 0.4;  // V_{u,3} from det(G) on the fast path, from the singular values on the SVD path
  TwoPointControllerData fast(m), svd(m);
  const auto modes = candidate_modes(n, n - 1, ModeRules{});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.3, 1.3);
  Vector6<double> r;
  r << 0.02, -0.01, 0.05, -0.03, 0.01, 0.08;
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    VectorN<double> phi(n);
    for (int i = 0; i < n; ++i) phi(i) = U(rng);
    const Vector3<double> head(0.1, -0.2, U(rng));
    const Grounded mode = modes[(trial * 5) % modes.size()];
    // want_eta = true with k_{u,3} > 0 is the SVD path's own case (the first version's gradient), so eta is
    // compared with k_{u,3} = 0 below; here V_u with its V_{u,3} term.
    if (!two_point::evaluate_fast(m, n - 1, g, fast, head, phi, mode, false, false)) continue;
    two_point::evaluate_svd(m, n - 1, g, svd, head, phi, mode, false);
    ++compared;
    EXPECT_NEAR(fast.V_u, svd.V_u, 1e-10 * std::max(1.0, std::abs(svd.V_u))) << "trial " << trial;
    EXPECT_NEAR(fast.s_min_B, svd.s_min_B, 1e-10) << "trial " << trial;
    ControllerGains g0 = g;
    g0.ku(2) = 0;
    ASSERT_TRUE(two_point::evaluate_fast(m, n - 1, g0, fast, head, phi, mode, true, false));
    two_point::evaluate_svd(m, n - 1, g0, svd, head, phi, mode, true);
    EXPECT_LT((fast.eta - svd.eta).norm(), 1e-12 * std::max(1.0, svd.eta.norm())) << "trial " << trial;
    fast.rhs.noalias() = fast.At * r;
    svd.rhs.noalias() = svd.At * r;
    two_point::fast_input(fast, true);
    EXPECT_TRUE(two_point::svd_input(g0, svd, true)) << "trial " << trial;
    EXPECT_LT((fast.u0 - svd.u0).norm(), 1e-8 * (1 + svd.u0.norm())) << "trial " << trial;
    EXPECT_LT((fast.null - svd.null).norm(), 1e-8 * (1 + svd.null.norm())) << "trial " << trial;
    // The redundant direction lies in null(Bt).
    EXPECT_LT((svd.Bt * svd.null).norm(), 1e-9 * (1 + svd.eta.norm())) << "trial " << trial;
  }
  EXPECT_GT(compared, 20) << "the fast path must have been taken for the comparison to mean anything";

  Grounded all;
  for (int i = 0; i < n; ++i) all.set(i);
  const Vector3<double> head(0, 0, kPi<double>);
  EXPECT_FALSE(two_point::evaluate_fast(m, n - 1, g, fast, head, paper_phi(), all, true, false));
  EXPECT_FALSE(two_point::evaluate(m, n - 1, g, svd, head, paper_phi(), all, true, false));
  EXPECT_EQ(svd.s_min_B, 0.0);
  svd.rhs.noalias() = svd.At * r;
  EXPECT_FALSE(two_point::svd_input(g, svd, true));
}

// A target that drives the head sideways fast makes eq. (9) push joints past the limit; the clamped input keeps
// phi + u dt inside phi_lim - margin and, while the QP is feasible, still satisfies Bt u = At r exactly.
TEST(Redundancy, ClampedInputHoldsTheJointLimits) {
  PlanarModeld m(9, kL);
  ControllerGains paper, clamped;
  paper.u_lim = clamped.u_lim = 0;
  clamped.redundancy = Redundancy::clamped;
  clamped.limit_margin = 0.1;
  clamped.limit_gain = 10.0;
  TwoPointController cp(m, 8, paper), cc(m, 8, clamped);
  const auto modes = candidate_modes(9, 8, ModeRules{});
  const double dt = 0.05, reach = clamped.joint_limit - clamped.limit_margin;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-reach, reach), V(-0.05, 0.05);
  int bound_cases = 0, exact_cases = 0;
  for (int trial = 0; trial < 200; ++trial) {
    VectorN<double> phi(9);
    for (int i = 0; i < 9; ++i) phi(i) = U(rng);
    phi(trial % 9) = (trial % 2 ? 1 : -1) * (reach - 0.01);  // one joint close to its limit
    const Vector3<double> head(0, 0, 1.0);
    const Grounded mode = modes[trial % modes.size()];
    Vector6<double> w_d = cp.regulated(head, phi), w_d_dot;
    for (int i = 0; i < 6; ++i) w_d_dot(i) = V(rng);
    const ControlInput a = cp.input(head, phi, mode, w_d, w_d_dot);
    const ControlInput b = cc.input(head, phi, mode, w_d, w_d_dot);
    if (a.status != InputStatus::ok) continue;
    const VectorN<double> next = phi + dt * b.u;
    EXPECT_LE(next.cwiseAbs().maxCoeff(), reach + 1e-9) << "trial " << trial;
    if (b.active_limits == 0) {
      EXPECT_LT((b.u - a.u).norm(), 1e-12) << "no bound active: the clamped input is the paper's";
      continue;
    }
    ++bound_cases;
    if (b.status == InputStatus::ok) {
      ++exact_cases;
      MatrixA6<double> At;
      MatrixBn<double> Bt;
      m.two_point_matrices(head, phi, mode, 8, At, Bt);
      const Vector6<double> r = w_d_dot + paper.Kp.cwiseProduct(b.error);
      EXPECT_LT((Bt * b.u - At * r).norm(), 1e-9 * (1 + (At * r).norm())) << "trial " << trial;
    } else {
      EXPECT_EQ(b.status, InputStatus::limited);
    }
  }
  EXPECT_GT(bound_cases, 10);
  EXPECT_GT(exact_cases, 3);
}

TEST(Redundancy, ClampedStepDoesNotAllocate) {
  PlanarModeld m(9, kL);
  ControllerGains g;
  g.redundancy = Redundancy::clamped;
  g.kv = 0;              // no centring gradient that could satisfy the bounds by itself
  g.limit_margin = 1.4;  // phi_lim - margin = 0.17 rad: the paper's phi(0) is outside, every bound set binds
  TwoPointController c(m, 8, g);
  const auto modes = candidate_modes(9, 8, ModeRules{});
  VectorN<double> phi = paper_phi();
  const Vector3<double> head(0, 0, kPi<double>);
  Vector6<double> w_d = c.regulated(head, phi), w_d_dot;
  w_d_dot << 0.02, -0.02, 0.05, -0.05, 0.03, 0.1;
  c.input(head, phi, modes[0], w_d, w_d_dot);  // warm up
  const long before = allocations();
  int active = 0;
  for (const auto& mode : modes) active += c.input(head, phi, mode, w_d, w_d_dot).active_limits > 0;
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_GT(active, 0) << "the QP must have run for the check to mean anything";
  void* volatile probe = ::operator new(16);  // the counter is live in this executable
  ::operator delete(probe);
  EXPECT_GT(allocations() - before, 0);
}

// The paper's Section V start with the clamped resolution: whatever the controller does, no joint leaves
// phi_lim - margin (the paper's resolution passes pi/2 after about 16 s on this scenario).
TEST(Redundancy, ClampedLoopKeepsJointsInRangeOnSectionV) {
  PlanarModeld m(9, kL);
  ControllerGains g;
  g.redundancy = Redundancy::clamped;
  g.limit_margin = 0.05;
  TwoPointController c(m, 8, g);
  const auto modes = candidate_modes(9, 8, ModeRules{});
  KinematicSimulator sim(m, 4);
  RobotState s{Vector3<double>(0, 0, kPi<double>), paper_phi()};
  Vector6<double> w0 = c.regulated(s.head, s.phi);
  w0(2) = wrap_angle(w0(2));
  w0(5) = wrap_angle(w0(5));
  Vector6<double> w_e;
  w_e << -0.4, -0.4, kPi<double> / 2, -0.8, -0.4, -kPi<double> / 2;
  PiecewiseLinearTarget target(w0, {120.0}, {w_e});
  const double dt = 0.05;
  int mode = 0;
  double worst = 0;
  for (int k = 0; k < 800; ++k) {  // 40 s
    if (k % 40 == 0) mode = c.select_mode(s.head, s.phi, modes).first;
    Vector6<double> w_d, w_d_dot;
    target.at(k * dt, w_d, w_d_dot);
    const ControlInput in = c.input(s.head, s.phi, modes[mode], w_d, w_d_dot);
    sim.step(s, in.u, modes[mode], dt);
    worst = std::max(worst, s.phi.cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, g.joint_limit - g.limit_margin + 1e-9);
  EXPECT_GT(worst, g.joint_limit - g.limit_margin - 0.05) << "the limits must have been reached to be tested";
}

TEST(Redundancy, ScaledRedundantInputStaysUnderTheInputLimit) {
  PlanarModeld m(9, kL);
  ControllerGains g;
  g.c_phi = 0;
  g.ku(0) = 30;  // a joint-centring gradient far larger than u_lim
  g.scale_redundant = true;
  TwoPointController c(m, 8, g);
  ControllerGains g2 = g;
  g2.scale_redundant = false;
  TwoPointController c2(m, 8, g2);
  const auto modes = candidate_modes(9, 8, ModeRules{});
  const Vector3<double> head(0, 0, kPi<double>);
  const Vector6<double> w_d = c.regulated(head, paper_phi());
  const auto a = c.input(head, paper_phi(), modes[2], w_d, Vector6<double>::Zero());
  const auto b = c2.input(head, paper_phi(), modes[2], w_d, Vector6<double>::Zero());
  EXPECT_EQ(b.status, InputStatus::input_limit);  // unscaled, the centring term trips eq. (20) by itself
  EXPECT_EQ(a.status, InputStatus::ok);
  EXPECT_LE(a.u.norm(), g.u_lim);
  EXPECT_GT(a.u.norm(), 0.9 * g.u_lim);  // scaled into the headroom, not switched off
  // The scaled input is still a positive multiple of the paper's redundant direction.
  EXPECT_GT(a.u.dot(b.u_raw), 0.0);
}

// The simulator's O(n) rows of eq. (2) against the model's A and B.
TEST(KinematicSimulatorFast, HeadVelocityIsTheLeastSquaresSolutionOfEquation4) {
  for (int n : {4, 9, 13}) {
    PlanarModeld m(n, kL);
    KinematicSimulator sim(m, 1);
    std::mt19937 rng(n);
    std::uniform_real_distribution<double> U(-1.5, 1.5);
    for (int trial = 0; trial < 30; ++trial) {
      VectorN<double> phi(n), u(n);
      for (int i = 0; i < n; ++i) {
        phi(i) = U(rng);
        u(i) = U(rng);
      }
      const Vector3<double> head(U(rng), U(rng), U(rng));
      Grounded g;
      for (int i = 0; i < n; ++i)
        if ((i + trial) % 3 != 0) g.set(i);  // at least 3 grounded wheels for n >= 4
      MatrixN3<double> A;
      MatrixNN<double> B;
      m.head_constraints(head, phi, A, B);
      Eigen::MatrixXd As(g.count(), 3);
      Eigen::VectorXd bs(g.count());
      for (int i = 0, r = 0; i < n; ++i)
        if (g.test(i)) {
          As.row(r) = A.row(i);
          bs(r++) = B.row(i).dot(u);
        }
      const Eigen::Vector3d expect = As.completeOrthogonalDecomposition().solve(bs);
      double slip = 0;
      const Vector3<double> v = sim.head_velocity(head, phi, g, u, &slip);
      EXPECT_LT((v - expect).norm(), 1e-9 * (1 + expect.norm())) << "n " << n << " trial " << trial;
      EXPECT_NEAR(slip, (As * expect - bs).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
}
