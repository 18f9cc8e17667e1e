// Experiments behind docs/joint_limits.md, section 9: does planning further than the predictive selection keep
// the joints of Section V in range? Not part of the library and not built by CMake (it is a one-off study that
// takes minutes per run); build and run by hand:
//
//   g++ -O2 -std=c++17 -Icpp/include -I/usr/include/eigen3 bench/studies/mode_sequence_search.cpp -o /tmp/mode_search \
//       -ltomlplusplus
//   /tmp/mode_search examples/tracking_ring.toml --beam 30                  # search the whole mode sequence
//   /tmp/mode_search examples/tracking_ring.toml --ref phi_ref.txt --k-post 1 --w-post 3   # posture reference
//
// Without --beam the selection is the library's predictive one (same horizon and weights as the config), plus
// the optional posture terms. With --beam B the whole 120-s mode sequence is planned before the run: a beam
// search over the 60 selections, each child simulated for t_sigma under the executing controller with the
// simulator's RK4 substeps, ranked by
//   cost = 1000 * (stopped or limited steps) + w_err * sum of position errors + w_over * int sum max(0,|phi|-c)^2
//          - int V_m dt,
// and the best sequence is then executed. The ideal simulator is deterministic, so the run reproduces the plan.
// --ref FILE: a posture reference phi*(t) (rows "t phi_0 .. phi_{n-1}", bench/studies/posture_reference.py);
// --k-post K adds P K (phi*(t) - phi) to u (P the null-space projector of Bt, scaled into the headroom under
// u_lim); --w-post W subtracts W |phi(t_p) - phi*(t_p)|^2 from the predictive J.
// --k-choices K1,K2,..: with --beam, the posture gain is planned too: every child is a (mode, k_post) pair, so the
// search runs over the null-space input as well as the mode sequence.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "snakecpp/control/setup.hpp"
#include "snakecpp/planar/simulator.hpp"

using namespace snakecpp;

namespace {
struct PostureReference {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> phi;
  bool empty() const { return t.empty(); }
  Eigen::VectorXd at(double x) const {
    if (x <= t.front()) return phi.front();
    if (x >= t.back()) return phi.back();
    const size_t i = std::upper_bound(t.begin(), t.end(), x) - t.begin() - 1;
    const double a = (x - t[i]) / (t[i + 1] - t[i]);
    return (1 - a) * phi[i] + a * phi[i + 1];
  }
};

PostureReference read_reference(const std::string& path) {
  PostureReference r;
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read " + path);
  std::string line;
  while (std::getline(f, line)) {
    std::istringstream s(line);
    std::vector<double> row;
    double v;
    while (s >> v) row.push_back(v);
    if (row.size() < 2) continue;
    r.t.push_back(row[0]);
    r.phi.push_back(Eigen::Map<Eigen::VectorXd>(row.data() + 1, row.size() - 1));
  }
  return r;
}

struct Options {
  int beam = 0;
  double cover = 1.2, w_over = 100, w_err = 0, k_post = 0, w_post = 0;
  std::vector<double> k_choices;
  std::string ref;
  bool verbose = false;
};

struct Out {
  VectorN<double> u;
  bool stopped;
  double V_m;
  Vector6<double> error;
};
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CONFIG.toml [--beam B] [--cover C] [--w-over W] [--w-err W] [--ref FILE "
                         "--k-post K --w-post W] [--verbose]\n", argv[0]);
    return 2;
  }
  Options o;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--beam") o.beam = std::stoi(next());
    else if (a == "--cover") o.cover = std::stod(next());
    else if (a == "--w-over") o.w_over = std::stod(next());
    else if (a == "--w-err") o.w_err = std::stod(next());
    else if (a == "--k-post") o.k_post = std::stod(next());
    else if (a == "--w-post") o.w_post = std::stod(next());
    else if (a == "--ref") o.ref = next();
    else if (a == "--k-choices") {
      std::stringstream ks(next());
      for (std::string item; std::getline(ks, item, ',');) o.k_choices.push_back(std::stod(item));
    }
    else if (a == "--verbose") o.verbose = true;
    else throw std::invalid_argument("unknown option " + a);
  }
  const auto cfg = config::load_file(argv[1]);
  const PostureReference ref = o.ref.empty() ? PostureReference{} : read_reference(o.ref);
  ControlLoop<PlanarModeld> loop(planar_loop_spec(cfg));
  const auto& model = loop.model();
  const auto& modes = loop.modes();
  const auto& target = loop.target();
  const int wheel = cfg.wheel(), horizon = static_cast<int>(std::lround(cfg.control.horizon / cfg.control.dt));
  const double dt = cfg.control.dt, u_lim = cfg.control.gains.u_lim;
  const ControllerGains gains = cfg.control.gains;
  TwoPointController run_ctrl(model, wheel, gains), plan_ctrl(model, wheel, gains);
  KinematicSimulator sim(model, cfg.sim.substeps), plan_sim(model, cfg.sim.substeps), pred_sim(model, 1);

  // eq. (9) as configured, plus the optional posture term in the null space.
  auto control = [&](TwoPointController& c, double t, const RobotState& s, const Grounded& g, double k_post) {
    Vector6<double> w_d, w_d_dot;
    target.at(t, w_d, w_d_dot);
    const ControlInput in = c.input(s.head, s.phi, g, w_d, w_d_dot);
    Out out{in.u, in.stopped || in.status == InputStatus::limited, in.V_m, in.error};
    if (k_post > 0 && !ref.empty() && !in.stopped) {
      MatrixA6<double> At;
      MatrixBn<double> Bt;
      model.two_point_matrices(s.head, s.phi, g, wheel, At, Bt);
      const Eigen::MatrixXd B = Bt;
      const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(B.cols(), B.cols()) -
                                B.transpose() * (B * B.transpose()).ldlt().solve(B);
      const Eigen::VectorXd d = P * (k_post * (ref.at(t) - s.phi));
      const Eigen::VectorXd u = out.u;
      const double r = 0.98 * u_lim, uu = u.squaredNorm(), ud = u.dot(d), dd = d.squaredNorm();
      double a = 1;  // largest a <= 1 with |u + a d| <= r
      if ((u + d).norm() > r) {
        const double disc = ud * ud - dd * (uu - r * r);
        a = disc > 0 ? std::min(1.0, std::max(0.0, (-ud + std::sqrt(disc)) / dd)) : 0.0;
      }
      out.u = u + a * d;
    }
    return out;
  };

  // The predictive selection of mode_selection.hpp with the posture term (used when there is no plan).
  auto predictive = [&](double t, const RobotState& s) {
    return best_candidate(modes, [&](const Grounded& g) {
      RobotState p = s;
      double integral = 0, worst_phi = 0;
      int stops = 0;
      for (int j = 0; j < horizon; ++j) {
        const Out u = control(plan_ctrl, t + j * dt, p, g, o.k_post);
        integral += u.V_m * dt;
        stops += u.stopped;
        pred_sim.step(p, u.u, g, dt);
        worst_phi = std::max(worst_phi, p.phi.cwiseAbs().maxCoeff());
      }
      double J = plan_ctrl.mode_cost(p.head, p.phi, g) + integral;
      J -= cfg.control.prediction.joint_weight * std::max(0.0, worst_phi - cfg.control.gains.c_phi);
      J -= cfg.control.prediction.stop_weight * stops / std::max(horizon, 1);
      if (!ref.empty()) J -= o.w_post * (p.phi - ref.at(t + horizon * dt)).squaredNorm();
      return J;
    }).first;
  };

  const int per_mode = loop.steps_per_mode(), steps = cfg.steps();
  std::vector<int> plan;
  std::vector<double> plan_k;
  if (o.k_choices.empty()) o.k_choices.push_back(o.k_post);
  if (o.beam > 0) {
    struct Node {
      RobotState s;
      double cost;
      std::vector<int> seq;
      std::vector<double> ks;
      double max_phi;
    };
    std::vector<Node> beam{Node{loop.initial_state(), 0, {}, {}, 0}};
    for (int d = 0; d * per_mode < steps; ++d) {
      std::vector<Node> kids;
      for (const Node& node : beam)
        for (size_t c = 0; c < modes.size(); ++c)
          for (double kp : o.k_choices) {
            Node kid{node.s, node.cost, node.seq, node.ks, node.max_phi};
            kid.seq.push_back(static_cast<int>(c));
            kid.ks.push_back(kp);
            for (int j = 0; j < per_mode && d * per_mode + j < steps; ++j) {
              const Out u = control(plan_ctrl, (d * per_mode + j) * dt, kid.s, modes[c], kp);
              kid.cost += 1000.0 * u.stopped - u.V_m * dt +
                          o.w_err * std::max(u.error.head<2>().norm(), u.error.segment<2>(3).norm());
              plan_sim.step(kid.s, u.u, modes[c], dt);
              kid.cost += o.w_over * (kid.s.phi.cwiseAbs().array() - o.cover).max(0).square().sum() * dt;
              kid.max_phi = std::max(kid.max_phi, kid.s.phi.cwiseAbs().maxCoeff());
            }
            if (std::isfinite(kid.cost)) kids.push_back(std::move(kid));
          }
      const size_t keep = std::min<size_t>(o.beam, kids.size());
      std::partial_sort(kids.begin(), kids.begin() + keep, kids.end(),
                        [](const Node& a, const Node& b) { return a.cost < b.cost; });
      kids.resize(keep);
      beam.swap(kids);
      std::fprintf(stderr, "selection %d (t = %.0f s): best cost %.3f, its max|phi| %.3f, beam's worst cost %.3f\n",
                   d, d * per_mode * dt, beam.front().cost, beam.front().max_phi, beam.back().cost);
    }
    plan = beam.front().seq;
    plan_k = beam.front().ks;
  }

  RobotState s = loop.initial_state();
  int mode = 0, stops = 0, counted = 0, out_of_tolerance = 0;
  double max_phi = 0, max_e = 0, max_a = 0, sum_sq = 0;
  std::vector<int> used(modes.size());
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    if (k % per_mode == 0) mode = plan.empty() ? predictive(t, s) : plan[k / per_mode];
    const double k_post = plan.empty() ? o.k_post : plan_k[k / per_mode];
    used[mode] = 1;
    const Out u = control(run_ctrl, t, s, modes[mode], k_post);
    stops += u.stopped;
    if (t > 5) {
      const double e = std::max(u.error.head<2>().norm(), u.error.segment<2>(3).norm());
      const double a = std::max(std::abs(u.error(2)), std::abs(u.error(5)));
      max_e = std::max(max_e, e);
      max_a = std::max(max_a, a);
      sum_sq += e * e;
      ++counted;
      out_of_tolerance += e > 0.005 || a > 0.02;
    }
    max_phi = std::max(max_phi, s.phi.cwiseAbs().maxCoeff());
    if (o.verbose && k % 200 == 0) std::fprintf(stderr, "t = %.0f s, max|phi| %.3f\n", t, s.phi.cwiseAbs().maxCoeff());
    sim.step(s, u.u, modes[mode], dt);
  }
  std::printf("max position error %.2f mm (RMS %.2f mm), max orientation error %.4f rad, %.2f %% of steps out of "
              "tolerance, max|phi| %.3f rad, stopped or limited %d steps (%.2f %%), %d modes used\n",
              1000 * max_e, 1000 * std::sqrt(sum_sq / counted), max_a, 100.0 * out_of_tolerance / counted, max_phi,
              stops, 100.0 * stops / steps, static_cast<int>(std::count(used.begin(), used.end(), 1)));
}
