// Kinematics benchmarks: our FK (Newton on SO(3)), IK (closed form) and analytic Jacobians against
// the paper's method (bench/paper_baseline.hpp), on one fixed set of poses. Before timing, it
// prints the accuracy of both against the analytic reference (the poses the thetas were made from
// by the closed-form IK, and the analytic Jacobian). docs/PERFORMANCE.md records a run.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "bytewrist/kinematics/kinematics.hpp"
#include "paper_baseline.hpp"

namespace bytewrist::kinematics {
namespace {

constexpr int kPoses = 1000;
constexpr double kPi = std::numbers::pi;

struct Case {
  Eigen::Vector3d rpy;             // the reference pose
  Eigen::Vector3d theta;           // its closed-form IK
  FkSolution fk;                   // our FK of theta (R for the Jacobians)
  FkSolution previous;             // our FK one 2 ms control step earlier (warm start)
  Eigen::Vector3d previous_theta;  // theta there (the IK's unwrapping reference)
  Eigen::Vector3d previous_phi;    // the paper's phi there (its warm start)
  Eigen::Matrix3d jacobian;        // analytic d(rpy)/d(theta)
};

const Kinematics& kinematics() {
  static const Kinematics k = *Kinematics::create(Geometry{});
  return k;
}

const paper::PaperMethod& paper_method() {
  static const paper::PaperMethod p{Geometry{}};
  return p;
}

// Tilts uniform over the 0.7 rad disk, yaw in [-3, 3] (away from +-pi, where the paper's forward
// difference of atan2 would jump by 2 pi).
const std::vector<Case>& cases() {
  static const std::vector<Case> all = [] {
    std::mt19937_64 rng(20261214);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<Case> out;
    while (static_cast<int>(out.size()) < kPoses) {
      const double r = 0.7 * std::sqrt(unit(rng));
      const double a = 2 * kPi * unit(rng);
      Case c;
      c.rpy = {r * std::cos(a), r * std::sin(a), 6 * unit(rng) - 3};
      // A neighbour along a 3 rad/s motion sampled at 500 Hz.
      const Eigen::Vector3d step = Eigen::Vector3d{0.6, -0.8, 1.0}.normalized() * (3.0 / 500);
      c.theta = kinematics().inverse(c.rpy)->theta;
      const auto previous_theta = kinematics().inverse(c.rpy - step, c.theta);
      if (!previous_theta) continue;  // the neighbour left the reachable set
      c.fk = *kinematics().forward(c.theta);
      c.previous = *kinematics().forward(previous_theta->theta);
      c.previous_theta = previous_theta->theta;
      c.previous_phi = previous_theta->phi;
      c.jacobian = *kinematics().rpy_rate_jacobian(c.theta, c.fk.R);
      out.push_back(c);
    }
    return out;
  }();
  return all;
}

double max_abs(const Eigen::MatrixXd& m) {
  return m.cwiseAbs().maxCoeff();
}

// Fourth-order central difference of our FK, an independent check of the analytic Jacobian.
Eigen::Matrix3d richardson_jacobian(const Case& c, double h) {
  Eigen::Matrix3d J;
  for (int j = 0; j < 3; ++j) {
    const auto rpy_at = [&](double t) {
      return kinematics().forward(c.theta + Eigen::Vector3d::Unit(j) * t, c.fk)->rpy;
    };
    J.col(j) = (8 * (rpy_at(h) - rpy_at(-h)) - (rpy_at(2 * h) - rpy_at(-2 * h))) / (12 * h);
  }
  return J;
}

// Worst and median error over the poses, and the worst among the poses where the method found the
// right solution (error <= wrong): the paper's Newton sometimes lands on another one.
void print_errors(const char* what, std::vector<double> errors, double wrong) {
  std::sort(errors.begin(), errors.end());
  double worst_right = 0;
  int wrong_count = 0;
  for (double e : errors) {
    if (e <= wrong) {
      worst_right = std::max(worst_right, e);
    } else {
      ++wrong_count;
    }
  }
  std::printf("  %-44s worst %9.3g  median %9.3g  | %3d wrong (> %g), worst of the rest %9.3g\n",
              what, errors.back(), errors[errors.size() / 2], wrong_count, wrong, worst_right);
}

void print_accuracy() {
  std::vector<double> ours_cold, ours_warm, paper_cold, paper_warm;
  double ours_iterations = 0, paper_iterations = 0;
  int paper_unconverged = 0;
  for (const Case& c : cases()) {
    const auto cold = kinematics().forward(c.theta);
    const auto warm = kinematics().forward(c.theta, c.previous);
    ours_cold.push_back(cold ? max_abs(cold->rpy - c.rpy) : INFINITY);
    ours_warm.push_back(warm ? max_abs(warm->rpy - c.rpy) : INFINITY);
    ours_iterations += cold ? cold->iterations : 0;
    const paper::ForwardResult p = paper_method().forward(c.theta);
    const paper::ForwardResult pw = paper_method().forward(c.theta, c.previous_phi);
    if (!p.converged) ++paper_unconverged;
    paper_cold.push_back(max_abs(p.rpy - c.rpy));
    paper_warm.push_back(max_abs(pw.rpy - c.rpy));
    paper_iterations += p.iterations;
  }
  const double n = static_cast<double>(cases().size());
  std::printf("accuracy over %zu poses (tilt < 0.7 rad, yaw in [-3, 3]), |error| in rad:\n",
              cases().size());
  print_errors("FK rpy, ours, cold start", ours_cold, 1e-3);
  print_errors("FK rpy, ours, warm start", ours_warm, 1e-3);
  print_errors("FK rpy, paper, from phi = 0", paper_cold, 1e-3);
  print_errors("FK rpy, paper, from the previous phi", paper_warm, 1e-3);
  std::printf(
      "  Newton steps (cold): ours %.2f, paper %.2f on average; paper not converged in %d"
      " steps: %d\n",
      ours_iterations / n, paper_iterations / n, paper::PaperMethod::kMaxIterations,
      paper_unconverged);

  std::vector<double> ours_jacobian;
  for (const Case& c : cases()) {
    ours_jacobian.push_back(max_abs(richardson_jacobian(c, 1e-4) - c.jacobian));
  }
  print_errors("Jacobian, ours analytic vs 4th-order diff", ours_jacobian, 0.1);
  for (double delta : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7}) {
    std::vector<double> errors;
    for (const Case& c : cases()) {
      errors.push_back(max_abs(paper_method().numerical_jacobian(c.theta, delta) - c.jacobian));
    }
    char what[64];
    std::snprintf(what, sizeof what, "Jacobian, paper forward diff, delta %.0e", delta);
    print_errors(what, errors, 0.1);
  }
  std::fflush(stdout);
}

void BM_OursForwardCold(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(kinematics().forward(cases()[i].theta));
    i = (i + 1) % cases().size();
  }
}
BENCHMARK(BM_OursForwardCold);

void BM_OursForwardWarm(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(kinematics().forward(cases()[i].theta, cases()[i].previous));
    i = (i + 1) % cases().size();
  }
}
BENCHMARK(BM_OursForwardWarm);

void BM_PaperForwardCold(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(paper_method().forward(cases()[i].theta));
    i = (i + 1) % cases().size();
  }
}
BENCHMARK(BM_PaperForwardCold);

void BM_PaperForwardWarm(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(paper_method().forward(cases()[i].theta, cases()[i].previous_phi));
    i = (i + 1) % cases().size();
  }
}
BENCHMARK(BM_PaperForwardWarm);

void BM_OursInverse(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(kinematics().inverse(cases()[i].rpy, cases()[i].previous_theta));
    i = (i + 1) % cases().size();
  }
}
BENCHMARK(BM_OursInverse);

void BM_OursOmegaJacobian(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(kinematics().omega_jacobian(cases()[i].theta, cases()[i].fk.R));
    i = (i + 1) % cases().size();
  }
}
BENCHMARK(BM_OursOmegaJacobian);

void BM_OursRpyRateJacobian(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(kinematics().rpy_rate_jacobian(cases()[i].theta, cases()[i].fk.R));
    i = (i + 1) % cases().size();
  }
}
BENCHMARK(BM_OursRpyRateJacobian);

// From theta alone, as the paper's numerical Jacobian is: our cold FK plus the analytic Jacobian.
void BM_OursForwardAndRpyRateJacobian(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    const auto fk = kinematics().forward(cases()[i].theta);
    benchmark::DoNotOptimize(kinematics().rpy_rate_jacobian(cases()[i].theta, fk->R));
    i = (i + 1) % cases().size();
  }
}
BENCHMARK(BM_OursForwardAndRpyRateJacobian);

void BM_PaperNumericalJacobian(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(paper_method().numerical_jacobian(cases()[i].theta));
    i = (i + 1) % cases().size();
  }
}
BENCHMARK(BM_PaperNumericalJacobian);

}  // namespace
}  // namespace bytewrist::kinematics

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  bytewrist::kinematics::print_accuracy();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
