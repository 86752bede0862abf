// mppi-jump: the command-line program of the reference implementation.
//   run       one closed-loop episode (Algorithm 1)
//   compare   the new (jump-aware) and old (Gaussian-only) controllers on the same disturbances
//   simulate  open-loop rollout of a control sequence read from CSV
//   sample    the raw noise streams, for testing them in another tool
//   update    one optimisation iteration, with a full trace
//   bench     reference/ against optimized/ at the paper's sizes (ns per sample-step)
//   reproduce Section VI: Tables I-II, Figures 1-6 (resumable, shardable)
// Exit status: 0 success, 1 numerical failure, 2 bad input.
#include <cstdio>
#include <string>
#include <vector>

#include "cli.hpp"
#include "mppi_jump/engine/provenance.hpp"
#include "mppi_jump/validation.hpp"

using namespace mppi_jump;

namespace {

// Every message is one line: control characters (also from input echoed in it) are escaped, and
// a message that would still be long is cut (the field and what is allowed come first).
void print_error(const char* kind, const std::string& message) {
  std::string text;
  for (const char ch : message) {
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02X", static_cast<unsigned char>(ch));
      text += b;
    } else {
      text += ch;
    }
  }
  constexpr std::size_t kLongest = 1000;
  if (text.size() > kLongest) {
    std::size_t cut = kLongest;
    while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // not inside a UTF-8 character
    text = text.substr(0, cut) + "... (message cut)";
  }
  std::fprintf(stderr, "mppi-jump: %s: %s\n", kind, text.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mppi-jump: information-theoretic MPC on jump diffusion processes (reference implementation)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "help for every command");
  app.set_version_flag("--version", [] { return engine::version_text(); }, "version, commit, compiler, flags, CPU and kernels");

  const std::vector<cli::Command> commands = {
      cli::add_run_command(app),    cli::add_compare_command(app), cli::add_simulate_command(app),
      cli::add_sample_command(app), cli::add_update_command(app),  cli::add_bench_command(app),
      cli::add_reproduce_command(app)};

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    print_error("error", std::string(e.what()) + " (see mppi-jump --help)");
    return 2;
  } catch (const InvalidSetting& e) {
    // From a callback during parsing, e.g. --version with a bad MPPI_JUMP_ISA.
    print_error("error", e.what());
    return 2;
  } catch (const std::exception& e) {
    print_error("internal error", e.what());
    return 1;
  }

  try {
    for (const cli::Command& command : commands)
      if (*command.cli) return command.run();
  } catch (const InvalidSetting& e) {
    print_error("error", e.what());
    return 2;
  } catch (const NumericalError& e) {
    print_error("numerical failure", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    // The memory check refuses what it can foresee; this is what it could not.
    print_error("error", "out of memory (reduce --samples, --horizon, --steps or --iterations)");
    return 2;
  } catch (const std::exception& e) {
    // The last line of defence: nothing escapes main as an abort.
    print_error("internal error", e.what());
    return 1;
  } catch (...) {
    print_error("internal error", "unknown exception");
    return 1;
  }
  return 2;
}
