// Run-time choice of the kernels' instruction set: the widest this CPU (and its OS) supports,
// or the one MPPI_JUMP_ISA / set_instruction_set() names. Every choice gives the same bits.
#include <atomic>
#include <cstdlib>
#include <string>

#include "mppi_jump/optimized/detail/kernel_api.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::optimized {
namespace detail {
namespace {

bool cpu_supports(const detail::IsaKernels& k) {
  __builtin_cpu_init();  // safe to repeat; needed if this runs before main (a static initializer)
  const std::string name = k.name;
  if (name == "avx512") return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
  if (name == "avx2") return __builtin_cpu_supports("avx2");
  return true;  // sse2: the x86-64 baseline
}

const IsaKernels* const kAll[] = {&kernels_avx512(), &kernels_avx2(), &kernels_sse2()};

const IsaKernels* find(const std::string& name) {
  for (const IsaKernels* k : kAll)
    if (name == k->name) return k;
  return nullptr;
}

std::string allowed_list() {
  std::string s;
  for (const auto& n : available_instruction_sets()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

const IsaKernels* initial_choice() {
  if (const char* env = std::getenv("MPPI_JUMP_ISA"); env && *env) {
    const IsaKernels* k = find(env);
    if (!k || !cpu_supports(*k))
      throw InvalidSetting("MPPI_JUMP_ISA", "must be one of this CPU's instruction sets (" + allowed_list() +
                                                "), got '" + env + "'");
    return k;
  }
  for (const IsaKernels* k : kAll)
    if (cpu_supports(*k)) return k;
  return &kernels_sse2();
}

std::atomic<const IsaKernels*>& chosen() {
  static std::atomic<const IsaKernels*> choice{initial_choice()};
  return choice;
}

}  // namespace

const IsaKernels& active_kernels() { return *chosen().load(); }

}  // namespace detail

std::string instruction_set() { return detail::active_kernels().name; }
int vector_lanes() { return detail::active_kernels().lanes; }

std::vector<std::string> available_instruction_sets() {
  std::vector<std::string> names;
  for (const detail::IsaKernels* k : detail::kAll)
    if (detail::cpu_supports(*k)) names.emplace_back(k->name);
  return names;
}

void set_instruction_set(const std::string& name) {
  const detail::IsaKernels* k = detail::find(name);
  if (!k || !detail::cpu_supports(*k))
    throw InvalidSetting("instruction_set", "must be one of this CPU's: " + detail::allowed_list() + " (got '" + name + "')");
  detail::chosen().store(k);
}

}  // namespace mppi_jump::optimized
