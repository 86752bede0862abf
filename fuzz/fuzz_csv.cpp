// The control-sequence CSV of `simulate --controls` and `update --controls`
// (output.cpp read_numeric_csv: a header line, then rows of finite numbers).
#include "fuzz_common.hpp"
#include "mppi_jump/engine/files.hpp"

using namespace mppi_jump;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz::expecting_invalid_setting([&] {
    auto in = fuzz::input_stream(data, size);
    std::vector<std::string> header;
    const Matrix rows = engine::read_numeric_csv(in, "fuzz.csv", &header);
    // What simulate and update do with it next: the shape, and U = rowsᵀ.
    if (static_cast<std::size_t>(rows.cols()) != header.size()) std::abort();
    const Matrix U = rows.transpose();
    if (U.size() && !U.allFinite()) std::abort();  // the reader promises finite numbers
  });
}
