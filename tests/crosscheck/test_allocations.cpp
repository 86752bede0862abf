// optimized::Optimizer::iterate allocates nothing on the heap after its first call: every
// allocation of the process goes through malloc and friends, which this test binary
// interposes and counts (glibc resolves them to the executable's definitions first).
#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <cstdlib>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/linear.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/quadrotor.hpp"

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}

namespace {
std::atomic<long> allocations{0};
}

extern "C" {
void* malloc(std::size_t n) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(alignment, n);
  return *out ? 0 : 12;
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
}

using namespace mppi_jump;

namespace {

// A template, not std::function: wrapping the lambda would itself allocate.
template <class F>
long allocations_of(F&& f) {
  const long before = allocations.load();
  f();
  return allocations.load() - before;
}

void expect_no_allocation_after_warm_up(const System& system, SamplerSettings s) {
  const reference::Sampler sampler = reference::make_sampler(system, s);
  const Vector x = system.default_initial_state();
  const ControlSequence U = system.control_init().replicate(1, s.horizon);
  optimized::Optimizer optimizer(system, sampler);
  ASSERT_TRUE(optimizer.batched());
  optimizer.iterate(UpdateLaw::importance_sampling, 1.0, x, U, 0);  // warm-up: OpenMP's threads
  for (UpdateLaw law : {UpdateLaw::importance_sampling, UpdateLaw::stochastic_gradient})
    for (std::uint64_t k = 1; k < 4; ++k)
      EXPECT_EQ(allocations_of([&] { optimizer.iterate(law, 0.5, x, U, k); }), 0) << system.name() << " k " << k;
  // The counter counts: the records of every sample do allocate.
  EXPECT_GT(allocations_of([&] { optimizer.iterate(UpdateLaw::importance_sampling, 1.0, x, U, 9, true); }), s.samples);
}

SamplerSettings settings(const System& system, int samples, int horizon, double dt) {
  SamplerSettings s;
  s.samples = samples;
  s.horizon = horizon;
  s.dt = dt;
  s.lambda = 2.0;
  s.exploration = 1.5;
  s.sigma_d = 0.3 * Matrix::Identity(system.diffusion_dim(), system.diffusion_dim());
  s.sigma_j = 2.0 * Matrix::Identity(system.jump_dim(), system.jump_dim());
  s.jump_rate = 3.0;
  return s;
}

}  // namespace

TEST(Allocations, CountingWorks) {
  EXPECT_GE(allocations_of([] { std::free(std::malloc(16)); }), 1);
  EXPECT_GE(allocations_of([] { Vector v(100); v.setZero(); }), 1);
}

TEST(Allocations, NoneInAnOptimizedIterationAfterWarmUp) {
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    SCOPED_TRACE(std::to_string(threads) + " threads");
    expect_no_allocation_after_warm_up(CartPole(), settings(CartPole(), 1000, 100, 0.02));
    expect_no_allocation_after_warm_up(Quadrotor(), settings(Quadrotor(), 301, 40, 0.01));
  }
}
