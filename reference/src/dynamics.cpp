#include "mppi_jump/dynamics.hpp"

#include <cmath>

namespace mppi_jump::reference {

// Eq. (4)
Vector controlled_drift(const System& system, const Vector& x, const Vector& u) {
  return system.drift(x) + system.control_matrix(x) * u;
}

// Eq. (2) discretised as in Algorithm 1
Vector noise_increment(const System& system, const Vector& x, const StepNoise& noise, double dt,
                       JumpScaling scaling) {
  Vector increment = system.diffusion_matrix(x) * noise.diffusion * std::sqrt(dt);
  if (noise.jump) increment += system.jump_matrix(x) * noise.mark * jump_scale(scaling, dt);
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

// Algorithm 1's ε_i ← ε_i + ε_j, generalised to H ≠ B and to Eq. (2)'s scaling (errata E6)
Vector combined_noise(const NoiseChannels& channels, const StepNoise& noise, double dt,
                      JumpScaling scaling) {
  if (!noise.jump) return noise.diffusion;
  return noise.diffusion + channels.jump * noise.mark * (jump_scale(scaling, dt) / std::sqrt(dt));
}

}  // namespace mppi_jump::reference
