// A user's own jump-diffusion system, controlled by mppi-jump from an installed package.
//
// A cart on a frictional track (a damped double integrator) must reach position 1 and stay
// there, while its motor is hit by Gaussian noise and by Poisson jumps (Eq. 2 with B = H = G:
// the noise enters through the control channel, as Section V assumes). It runs Algorithm 1 with
// both controllers (jump-aware "new", Gaussian-only "old") and both update laws (Eq. 36 and
// Eq. 49), with the reference and the optimized implementation, and checks that the two give
// the same episode bit for bit (the optimized implementation runs a user's system on the
// reference's per-sample kernel, in parallel).
#include <cmath>
#include <cstdio>
#include <string>

#include <mppi_jump/mpc.hpp>
#include <mppi_jump/optimized/mpc.hpp>
#include <mppi_jump/system.hpp>

namespace {

using mppi_jump::Matrix;
using mppi_jump::Vector;

// x = (position, velocity), u = force; dx = (v, −b v + u) dt + G (dw + dP).
class DampedDoubleIntegrator final : public mppi_jump::ControlChannelSystem {
 public:
  std::string name() const override { return "damped double integrator"; }
  Eigen::Index state_dim() const override { return 2; }
  Eigen::Index control_dim() const override { return 1; }
  Vector drift(const Vector& x) const override { return Vector{{x[1], -damping * x[1]}}; }
  Matrix control_matrix(const Vector&) const override { return Matrix{{0.0}, {1.0}}; }
  double state_cost(const Vector& x) const override {
    return 100.0 * (x[0] - 1.0) * (x[0] - 1.0) + 1.0 * x[1] * x[1];
  }
  double terminal_cost(const Vector& x) const override { return 10.0 * state_cost(x); }
  Vector control_lower() const override { return Vector::Constant(1, -5.0); }
  Vector control_upper() const override { return Vector::Constant(1, 5.0); }
  Vector default_initial_state() const override { return Vector::Zero(2); }
  // Success: within 0.2 of the target over the last second.
  mppi_jump::TaskOutcome evaluate_task(const Matrix& states, double dt) const override {
    const Eigen::Index last_second = std::min<Eigen::Index>(states.cols(), std::lround(1.0 / dt) + 1);
    double worst = 0;
    for (Eigen::Index t = states.cols() - last_second; t < states.cols(); ++t)
      worst = std::max(worst, std::abs(states(0, t) - 1.0));
    char reason[96];
    std::snprintf(reason, sizeof reason, "largest |position - 1| over the last second %.3f", worst);
    return {worst < 0.2, reason};
  }

  static constexpr double damping = 0.5;
};

mppi_jump::MpcSettings settings_for(mppi_jump::Controller controller, mppi_jump::UpdateLaw law) {
  mppi_jump::MpcSettings s;
  s.sampler.samples = 128;      // M
  s.sampler.horizon = 40;       // N
  s.sampler.dt = 0.02;          // Δt
  s.sampler.lambda = 1.0;       // λ
  s.sampler.sigma_d = Matrix::Constant(1, 1, 1.0);  // Σ_D
  s.sampler.jump_rate = 1.0;                          // ν (jumps per second)
  s.sampler.sigma_j = Matrix::Constant(1, 1, 4.0);  // Σ_J
  s.sampler.seed = 7;
  s.controller = controller;
  s.law = law;
  s.step_size = {0.5, 0.0, 1.0};  // αᵏ (the stochastic-gradient law only)
  s.steps = 200;                  // 4 s
  // The world: the same noise the sampler models (c = 1), its own streams.
  s.true_noise = {s.sampler.sigma_d, s.sampler.jump_rate, s.sampler.sigma_j,
                  mppi_jump::JumpScaling::algorithm1, /*seed=*/11, /*trial=*/0};
  return s;
}

bool same_episode(const mppi_jump::EpisodeResult& a, const mppi_jump::EpisodeResult& b) {
  return a.states == b.states && a.controls == b.controls && a.running_cost == b.running_cost &&
         a.effective_sample_sizes == b.effective_sample_sizes;
}

}  // namespace

int main() {
  const DampedDoubleIntegrator system;
  bool all_identical = true;
  std::printf("%-28s %-4s %-9s %-13s %s\n", "controller", "law", "success", "running cost", "reference == optimized");
  for (const auto controller : {mppi_jump::Controller::jump_aware, mppi_jump::Controller::gaussian_only}) {
    for (const auto law : {mppi_jump::UpdateLaw::importance_sampling, mppi_jump::UpdateLaw::stochastic_gradient}) {
      const mppi_jump::MpcSettings settings = settings_for(controller, law);
      const mppi_jump::EpisodeResult reference = mppi_jump::reference::run_episode(system, settings);
      const mppi_jump::EpisodeResult optimized = mppi_jump::optimized::run_episode(system, settings);
      const bool identical = same_episode(reference, optimized);
      all_identical = all_identical && identical;
      std::printf("%-28s %-4s %-9s %-13.6g %s\n",
                  controller == mppi_jump::Controller::jump_aware ? "new (jump-aware)" : "old (Gaussian-only)",
                  law == mppi_jump::UpdateLaw::importance_sampling ? "is" : "sg",
                  reference.outcome.success ? "yes" : "no", reference.running_cost,
                  identical ? "bit for bit" : "DIFFERENT");
      std::printf("    %s\n", reference.outcome.reason.c_str());
    }
  }
  std::printf("optimized: %s kernels, %d thread(s), batched kernel for this system: %s\n",
              mppi_jump::optimized::instruction_set().c_str(), mppi_jump::optimized::threads(),
              mppi_jump::optimized::has_batched_kernel(system) ? "yes" : "no (per-sample kernel in parallel)");
  return all_identical ? 0 : 1;
}
