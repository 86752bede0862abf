#include "mppi_jump/dynamics.hpp"

#include <cmath>

namespace mppi_jump::reference {

// Eq. (4)
Vector controlled_drift(const System& system, const Vector& x, const Vector& u) {
  return controlled_drift(system.drift(x), system.control_matrix(x), u);
}
Vector controlled_drift(const Vector& f, const Matrix& G, const Vector& u) { return f + G * u; }

// Eq. (2) discretised as in Algorithm 1
Vector noise_increment(const System& system, const Vector& x, const StepNoise& noise, double dt,
                       JumpScaling scaling) {
  // H(x) is evaluated only when the step jumps.
  if (!noise.jump) return noise_increment(system.diffusion_matrix(x), Matrix(), noise, dt, scaling);
  return noise_increment(system.diffusion_matrix(x), system.jump_matrix(x), noise, dt, scaling);
}
Vector noise_increment(const Matrix& B, const Matrix& H, const StepNoise& noise, double dt, JumpScaling scaling) {
  Vector increment = B * noise.diffusion * std::sqrt(dt);
  if (noise.jump) increment += H * noise.mark * jump_scale(scaling, dt);
  return increment;
}

// Algorithm 1, the two branches of "if p < ν Δt"
Vector euler_maruyama_jump_step(const System& system, const Vector& x, const Vector& u,
                                const StepNoise& noise, double dt, JumpScaling scaling) {
  Vector next = x + controlled_drift(system, x, u) * dt +
                noise_increment(system, x, noise, dt, scaling);
  system.normalize_state(next);
  return next;
}
Vector euler_maruyama_jump_step(const Vector& x, const Vector& f, const Matrix& G, const Matrix& B,
                                const Matrix& H, const Vector& u, const StepNoise& noise, double dt,
                                JumpScaling scaling) {
  return x + controlled_drift(f, G, u) * dt + noise_increment(B, H, noise, dt, scaling);
}

// Algorithm 1's ε_i ← ε_i + ε_j, generalised to H ≠ B and to Eq. (2)'s scaling (errata E6)
Vector combined_noise(const NoiseChannels& channels, const StepNoise& noise, double dt,
                      JumpScaling scaling) {
  if (!noise.jump) return noise.diffusion;
  return noise.diffusion + channels.jump * noise.mark * (jump_scale(scaling, dt) / std::sqrt(dt));
}

}  // namespace mppi_jump::reference
