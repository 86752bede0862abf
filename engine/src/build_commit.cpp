// The commit this program was built from: the one translation unit that includes the header
// rewritten at every build (cmake/build_commit.cmake), so a new commit recompiles only this file.
#include "build_commit.hpp"
#include "mppi_jump/engine/provenance.hpp"

namespace mppi_jump::engine {

const char* build_commit() { return MPPI_JUMP_GIT_COMMIT; }

}  // namespace mppi_jump::engine
