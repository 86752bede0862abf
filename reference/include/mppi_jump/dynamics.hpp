#pragma once
/// Euler–Maruyama propagation of the jump diffusion (Eq. 2, 4) with the zero-one jump law
/// of Algorithm 1.
#include "mppi_jump/noise.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump::reference {

/// Eq. (4): F(x, u) = f(x) + G(x) u.
Vector controlled_drift(const System& system, const Vector& x, const Vector& u);
/// The same from f(x) and G(x) already evaluated (the lockstep rollouts evaluate them for a batch).
Vector controlled_drift(const Vector& f, const Matrix& G, const Vector& u);

/// The noise part of one Euler step, Eq. (2) discretised as in Algorithm 1:
/// B(x) ε √Δt + I H(x) ε_J s, with s = jump_scale(scaling, Δt) (docs/errata.md E6).
Vector noise_increment(const System& system, const Vector& x, const StepNoise& noise, double dt,
                       JumpScaling scaling);
/// The same from B(x) and H(x) already evaluated (H is read only when the step jumps).
Vector noise_increment(const Matrix& B, const Matrix& H, const StepNoise& noise, double dt, JumpScaling scaling);

/// One step of Algorithm 1: x_{i+1} = x_i + (f + G u_i) Δt + B ε_i √Δt [+ H ε_J s],
/// followed by the system's projection (normalize_state).
Vector euler_maruyama_jump_step(const System& system, const Vector& x, const Vector& u,
                                const StepNoise& noise, double dt, JumpScaling scaling);
/// The same step from f, G, B, H evaluated at x, without the projection: the one expression
/// both the per-sample rollout (above) and the lockstep rollouts (lockstep.hpp) compute, so
/// that they agree bit for bit on the same f, G, B, H.
Vector euler_maruyama_jump_step(const Vector& x, const Vector& f, const Matrix& G, const Matrix& B,
                                const Matrix& H, const Vector& u, const StepNoise& noise, double dt,
                                JumpScaling scaling);

/// The combined noise η of a step in noise coordinates, η = ε + I (s/√Δt) J ε_J with J = B⁺H:
/// with B = H this is Algorithm 1's ε_i ← ε_i + ε_j (s = √Δt). B η √Δt equals the noise
/// increment whenever H ε_J lies in the range of B (docs/errata.md E6, E13).
Vector combined_noise(const NoiseChannels& channels, const StepNoise& noise, double dt,
                      JumpScaling scaling);

}  // namespace mppi_jump::reference
