// The bad-input battery (issue 10): a table of bad inputs to every command of mppi-jump. Each
// case runs the program as a user would (`timeout 20`, in a folder of its own, stdin closed)
// and asserts
//   - exit status exactly 2 (bad input): never 0, never 1, never a crash (134, 139), never a
//     hang (124 from timeout);
//   - stderr is exactly one line, "mppi-jump: error: ...", naming the field (or the file and
//     line) and what is allowed (the case's expected parts), without control characters and
//     short (whatever the input echoed: a binary file, a 50 MB number);
//   - nothing on stdout;
//   - the folder is unchanged: no file created (no output, no temporary, no probe), none
//     removed, none modified (outputs given are pre-created with known content and must keep
//     it; a checkpoint or results file that is refused is not clobbered).
// Sizes are tiny (M = 4, N = 3, 2 steps), so that a case whose validation passed by mistake
// finishes at once, and fails on its exit status.
//
// MPPI_JUMP_BATTERY_BINARY=/path/to/mppi-jump runs the battery against another build (e.g. an
// older one, to see which cases it fails).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

enum class Category {
  wrong_type,      // a string, boolean, fraction or null where another type belongs
  field,           // missing, unknown or misspelt fields and flags
  bad_value,       // NaN, Inf, negative, out of range, huge numbers, unknown names
  jump_rate,       // ν·Δt >= 1
  matrix,          // non-symmetric, indefinite, wrongly sized or ragged covariances
  count,           // zero or absurd counts (samples, steps, trials, repetitions, shards)
  input_file,      // empty, truncated, binary, enormous, directory, unreadable, vanished
  output_path,     // unwritable or impossible outputs (/proc, under a regular file, too long)
  csv,             // control sequences: wrong columns, non-numbers, NaN, no header, no rows
  resume_file,     // checkpoint, results, reproduce folders: other settings, corrupted, other version
};

const char* category_name(Category c) {
  switch (c) {
    case Category::wrong_type: return "wrong type";
    case Category::field: return "missing or unknown field";
    case Category::bad_value: return "NaN, Inf, negative, huge or unknown value";
    case Category::jump_rate: return "nu*dt >= 1";
    case Category::matrix: return "bad matrix";
    case Category::count: return "zero or absurd count";
    case Category::input_file: return "bad input file";
    case Category::output_path: return "bad output path";
    case Category::csv: return "bad control CSV";
    case Category::resume_file: return "checkpoint/results/folder of other settings, corrupted or other version";
  }
  return "?";
}

struct Context {
  fs::path dir;
  bool unreadable_is_readable = false;  // chmod 000 did not stop reads (running as root)
  std::vector<std::string> problems;    // setup steps that did not do what they should
};

using Step = std::function<void(Context&)>;

struct Case {
  std::string name;
  std::string command;  // run, compare, simulate, sample, update, bench, reproduce, --version
  Category category;
  std::string args;                 // after the binary; run in the case's folder
  std::vector<std::string> expect;  // each must appear in stderr's one line
  std::vector<Step> setup = {};
  std::string env = "";             // VAR=value prefix
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::string binary() {
  const char* other = std::getenv("MPPI_JUMP_BATTERY_BINARY");
  return other && *other ? other : MPPI_JUMP_BINARY;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int run_in(const fs::path& dir, const std::string& env, const std::string& args, const fs::path& out,
           const fs::path& err) {
  const std::string command = "cd '" + dir.string() + "' && " + (env.empty() ? "" : "env " + env + " ") +
                              "timeout 20 '" + binary() + "' " + args + " < /dev/null > '" + out.string() +
                              "' 2> '" + err.string() + "'";
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + (WIFSIGNALED(raw) ? WTERMSIG(raw) : 0);
}

// ---- setup steps ----------------------------------------------------------------------------

Step file(const std::string& name, const std::string& text) {
  return [=](Context& c) { std::ofstream(c.dir / name, std::ios::binary) << text; };
}

const std::string kSentinel = "sentinel: a file the program must leave as it is\n";
Step sentinel(const std::string& name) { return file(name, kSentinel); }

Step folder(const std::string& name) {
  return [=](Context& c) { fs::create_directories(c.dir / name); };
}

Step unreadable(const std::string& name, const std::string& text) {
  return [=](Context& c) {
    std::ofstream(c.dir / name) << text;
    fs::permissions(c.dir / name, fs::perms::none);
    c.unreadable_is_readable = static_cast<bool>(std::ifstream(c.dir / name));
  };
}

Step dangling(const std::string& name) {
  return [=](Context& c) { fs::create_symlink("vanished/long-gone.file", c.dir / name); };
}

// head, then `fill` repeated to `bytes` in all, then tail.
Step big(const std::string& name, const std::string& head, char fill, std::size_t bytes, const std::string& tail) {
  return [=](Context& c) {
    std::ofstream out(c.dir / name, std::ios::binary);
    out << head;
    const std::string chunk(1 << 20, fill);
    std::size_t left = bytes - head.size() - tail.size();
    while (left > 0) {
      const std::size_t n = std::min(left, chunk.size());
      out.write(chunk.data(), static_cast<std::streamsize>(n));
      left -= n;
    }
    out << tail;
  };
}

// A run of the program that must succeed (to make a checkpoint, results file or folder).
Step prelude(const std::string& args) {
  return [=](Context& c) {
    const fs::path out = c.dir.parent_path() / (c.dir.filename().string() + ".prelude.out");
    const int status = run_in(c.dir, "", args, out, out);
    if (status != 0) c.problems.push_back("prelude '" + args + "' exited " + std::to_string(status) + ": " + read_all(out));
    fs::remove(out);
  };
}

// Replaces every `from` by `to` in the file; a step that finds nothing is a problem of the case.
Step edit(const std::string& name, const std::string& from, const std::string& to) {
  return [=](Context& c) {
    std::string text = read_all(c.dir / name);
    std::size_t at = 0, found = 0;
    while ((at = text.find(from, at)) != std::string::npos) {
      text.replace(at, from.size(), to);
      at += to.size();
      ++found;
    }
    if (!found) c.problems.push_back("'" + from + "' not found in " + name + ": " + text.substr(0, 300));
    std::ofstream(c.dir / name, std::ios::binary) << text;
  };
}

// Keeps the first half of the file (an interrupted copy).
Step truncate_half(const std::string& name) {
  return [=](Context& c) {
    const auto size = fs::file_size(c.dir / name);
    fs::resize_file(c.dir / name, size / 2);
  };
}

// ---- the inputs the cases edit ----------------------------------------------------------------

const std::string kTiny = "--samples 4 --horizon 3 --steps 2";

// A valid experiment, as small as one can be (2 controllers, 1 row, 1 trial, 1 candidate).
const std::string kExperiment = R"({
  "name": "table1", "system": "cartpole", "notes": "battery",
  "settings": {"samples": 4, "horizon": 3, "steps": 2},
  "trials": 1, "seed": 11,
  "controllers": [{"name": "new", "settings": {"controller": "new"}},
                  {"name": "old", "settings": {"controller": "old"}}],
  "success": {"rule": "cartpole_balance"},
  "rows": [{"label": "one", "settings": {"nu": 0.25, "sigma_j": 1.0}}],
  "calibration": {"seed": 12, "trials": 1, "candidates": [{"lambda": 1.0}]}
})";

std::vector<std::string>& table_problems() {
  static std::vector<std::string> problems;
  return problems;
}

// kExperiment with `from` replaced by `to` (which must be found).
std::string experiment_with(const std::string& from, const std::string& to) {
  std::string text = kExperiment;
  const auto at = text.find(from);
  if (at == std::string::npos) {
    table_problems().push_back("experiment_with: '" + from + "' not found");
    return text;
  }
  return text.replace(at, from.size(), to);
}

// `text` with `from` replaced by `to` (which must be found).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) {
    table_problems().push_back("replaced: '" + from + "' not found");
    return text;
  }
  return text.replace(at, from.size(), to);
}

const std::string kQuadSym = R"({"system": "quadrotor", "samples": 4, "horizon": 3, "steps": 2, )";

std::vector<Case> cases() {
  using C = Category;
  const std::string T = kTiny;
  std::vector<Case> v = {
      // ---------------- run ----------------
      {"RunSamplesNotANumber", "run", C::wrong_type, "run --samples abc --horizon 3 --steps 2 --trajectory t.csv",
       {"invalid samples", "1..2147483647", "'abc'"}, {sentinel("t.csv")}},
      {"RunConfigSamplesString", "run", C::wrong_type, "run --config c.json --trajectory t.csv",
       {"invalid samples", "integer", "string"}, {file("c.json", R"({"samples": "many"})"), sentinel("t.csv")}},
      {"RunConfigSamplesBoolean", "run", C::wrong_type, "run --config c.json --horizon 3 --steps 2 --trajectory t.csv",
       {"invalid samples", "integer", "boolean"}, {file("c.json", R"({"samples": true})"), sentinel("t.csv")}},
      {"RunConfigSamplesFraction", "run", C::wrong_type, "run --config c.json --horizon 3 --steps 2",
       {"invalid samples", "integer", "3.7"}, {file("c.json", R"({"samples": 3.7})")}},
      {"RunConfigDtNull", "run", C::wrong_type, "run --config c.json " + T, {"invalid dt", "must be a number", "null"},
       {file("c.json", R"({"dt": null})")}},
      {"RunConfigControllerNumber", "run", C::wrong_type, "run --config c.json " + T,
       {"invalid controller", "must be a string"}, {file("c.json", R"({"controller": 1})")}},
      {"RunConfigSigmaDString", "run", C::wrong_type, "run --config c.json " + T,
       {"invalid sigma_d", "a number, a list (diagonal) or a list of lists"}, {file("c.json", R"({"sigma_d": "0.1"})")}},
      {"RunConfigNotAnObject", "run", C::wrong_type, "run --config c.json " + T, {"invalid config", "JSON object"},
       {file("c.json", "[1, 2]")}},
      {"RunConfigUnknownField", "run", C::field, "run --config c.json " + T + " --trajectory t.csv",
       {"invalid sampels", "not a known setting"}, {file("c.json", R"({"sampels": 4})"), sentinel("t.csv")}},
      {"RunConfigUnknownSystem", "run", C::bad_value, "run --config c.json " + T,
       {"invalid system", "cartpole or quadrotor", "'pendulum'"}, {file("c.json", R"({"system": "pendulum"})")}},
      {"RunLambdaNaN", "run", C::bad_value, "run --lambda nan " + T + " --trajectory t.csv",
       {"invalid lambda", "finite number"}, {sentinel("t.csv")}},
      {"RunDtInfinite", "run", C::bad_value, "run --dt inf " + T, {"invalid dt", "finite number"}},
      {"RunHorizonNegative", "run", C::bad_value, "run --samples 4 --horizon -5 --steps 2", {"invalid horizon", ">= 1"}},
      {"RunSamplesHuge", "run", C::bad_value, "run --samples 99999999999999999999 --horizon 3 --steps 2",
       {"invalid samples", "1..2147483647"}},
      {"RunSamplesHundredThousandDigits", "run", C::bad_value,
       "run --samples " + std::string(100000, '7') + " --horizon 3 --steps 2",
       {"invalid samples", "1..2147483647", "(100000 bytes)"}},
      {"RunConfigSamplesWrapsAround", "run", C::bad_value, "run --config c.json --trajectory t.csv",
       {"invalid samples", "1..2147483647", "4294967300"},
       {file("c.json", R"({"samples": 4294967300, "horizon": 3, "steps": 2})"), sentinel("t.csv")}},
      {"RunConfigNumberOverflow", "run", C::bad_value, "run --config c.json " + T,
       {"invalid config", "not valid JSON", "overflow"}, {file("c.json", R"({"lambda": 1e400})")}},
      {"RunExplorationTimesSigmaOverflows", "run", C::bad_value, "run --exploration 1e300 --sigma-d 1e300 " + T,
       {"invalid exploration", "must be finite"}},
      {"RunInitialStateNaN", "run", C::bad_value, "run --initial-state 0,nan,0,0 " + T,
       {"invalid initial_state", "finite number"}},
      {"RunSeedNegative", "run", C::bad_value, "run --seed -1 " + T, {"invalid seed", "non-negative integer below 2^64"}},
      {"RunNuDtEqualsOne", "run", C::jump_rate, "run --nu 50 --dt 0.02 " + T + " --trajectory t.csv",
       {"invalid nu", "< 1"}, {sentinel("t.csv")}},
      {"RunConfigNuDtAboveOne", "run", C::jump_rate, "run --config c.json " + T, {"invalid nu", "< 1"},
       {file("c.json", R"({"nu": 200})")}},
      {"RunConfigSigmaJNonSymmetric", "run", C::matrix, "run --config c.json",
       {"invalid sigma_j", "symmetric"},
       {file("c.json", kQuadSym + R"("sigma_j": [[1,0.5,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]})")}},
      {"RunConfigSigmaDIndefinite", "run", C::matrix, "run --config c.json", {"invalid sigma_d", "positive definite"},
       {file("c.json", kQuadSym + R"("sigma_d": [[1,2,0,0],[2,1,0,0],[0,0,1,0],[0,0,0,1]]})")}},
      {"RunConfigSigmaDWrongSize", "run", C::matrix, "run --config c.json", {"invalid sigma_d", "must have 4 rows"},
       {file("c.json", kQuadSym + R"("sigma_d": [[1,0],[0,1]]})")}},
      {"RunConfigSigmaDRagged", "run", C::matrix, "run --config c.json", {"invalid sigma_d", "row 1 must have 4 entries"},
       {file("c.json", kQuadSym + R"("sigma_d": [[1,0,0,0],[0,1],[0,0,1,0],[0,0,0,1]]})")}},
      {"RunConfigSigmaDEntryString", "run", C::matrix, "run --config c.json", {"invalid sigma_d", "list of numbers"},
       {file("c.json", kQuadSym + R"("sigma_d": [[1,0,0,0],[0,"1",0,0],[0,0,1,0],[0,0,0,1]]})")}},
      {"RunStepsZero", "run", C::count, "run --samples 4 --horizon 3 --steps 0", {"invalid steps", ">= 1"}},
      {"RunIterationsAbsurd", "run", C::count, "run --samples 4 --horizon 3 --iterations 2000000000",
       {"invalid iterations", "GiB", "MPPI_JUMP_MEMORY_LIMIT_GIB"}},
      {"RunStepsAbsurd", "run", C::count, "run --samples 4 --horizon 3 --steps 2000000000 --trajectory t.csv",
       {"invalid steps", "GiB"}, {sentinel("t.csv")}},
      {"RunCheckpointEveryZero", "run", C::count, "run " + T + " --checkpoint ck.json --checkpoint-every 0",
       {"invalid checkpoint_every", ">= 1"}},
      {"RunConfigEmpty", "run", C::input_file, "run --config c.json " + T, {"invalid config", "'c.json'", "not valid JSON"},
       {file("c.json", "")}},
      {"RunConfigTruncated", "run", C::input_file, "run --config c.json " + T + " --trajectory t.csv",
       {"invalid config", "not valid JSON"}, {file("c.json", R"({"samples": 4, "hor)"), sentinel("t.csv")}},
      {"RunConfigBinary", "run", C::input_file, "run --config c.json " + T, {"invalid config", "not valid JSON"},
       {file("c.json", std::string("\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x1b[2J\xff\xfe", 22))}},
      {"RunConfigEnormous", "run", C::input_file, "run --config c.json " + T,
       {"invalid config", "'c.json' is 50.0 MiB", "at most 16 MiB"},
       {big("c.json", R"({"samples": 4, "notes": ")", 'x', 50u << 20, "\"}")}},
      {"RunConfigDirectory", "run", C::input_file, "run --config d " + T, {"invalid config", "directory"},
       {folder("d")}},
      {"RunConfigUnreadable", "run", C::input_file, "run --config c.json " + T, {"invalid config", "cannot read"},
       {unreadable("c.json", "{}")}},
      {"RunConfigVanished", "run", C::input_file, "run --config c.json " + T, {"invalid config", "cannot read"},
       {dangling("c.json")}},
      {"RunTrajectoryInProc", "run", C::output_path, "run " + T + " --trajectory /proc/x/y",
       {"invalid trajectory", "'/proc/x' does not exist"}},
      {"RunTrajectoryUnderARegularFile", "run", C::output_path, "run " + T + " --trajectory afile/t.csv",
       {"invalid trajectory", "'afile' is not a folder"}, {sentinel("afile")}},
      {"RunTrajectoryNameTooLong", "run", C::output_path, "run " + T + " --trajectory " + std::string(300, 'x') + ".csv",
       {"invalid trajectory", "too long"}},
      {"RunCheckpointOfOtherSettings", "run", C::resume_file, "run --samples 5 --horizon 3 --steps 2 --checkpoint ck.json",
       {"invalid checkpoint", "'ck.json'", "samples is 4 in the file, 5 now"}, {prelude("run " + T + " --checkpoint ck.json")}},
      {"RunCheckpointTruncated", "run", C::resume_file, "run " + T + " --checkpoint ck.json",
       {"invalid checkpoint", "'ck.json'", "not valid JSON"},
       {prelude("run " + T + " --checkpoint ck.json"), truncate_half("ck.json")}},
      {"RunCheckpointCorruptedShape", "run", C::resume_file, "run " + T + " --checkpoint ck.json",
       {"invalid checkpoint", "'ck.json' is corrupted", "'states' must have 2 columns"},
       {prelude("run " + T + " --checkpoint ck.json"), edit("ck.json", "\"next_step\":2", "\"next_step\":1")}},
      {"RunCheckpointCorruptedValue", "run", C::resume_file, "run " + T + " --checkpoint ck.json",
       {"invalid checkpoint", "'ck.json' is corrupted", "'states' must hold lists of numbers"},
       {prelude("run " + T + " --checkpoint ck.json"), edit("ck.json", "\"states\":[[", "\"states\":[[\"x\",")}},
      {"RunCheckpointWithoutFormat", "run", C::resume_file, "run " + T + " --checkpoint ck.json",
       {"invalid checkpoint", "'ck.json' has no \"format\" field", "\"mppi-jump checkpoint 1\""},
       {prelude("run " + T + " --checkpoint ck.json"), edit("ck.json", "\"format\":\"mppi-jump checkpoint 1\",", "")}},
      {"RunCheckpointOfAnotherVersion", "run", C::resume_file, "run " + T + " --checkpoint ck.json",
       {"invalid checkpoint", "'ck.json' has format \"mppi-jump checkpoint 2\"", "expected \"mppi-jump checkpoint 1\""},
       {prelude("run " + T + " --checkpoint ck.json"), edit("ck.json", "checkpoint 1", "checkpoint 2")}},
      {"RunCheckpointIsAResultsFile", "run", C::resume_file, "run " + T + " --checkpoint r.json",
       {"invalid checkpoint", "'r.json' has format \"mppi-jump compare results 1\"", "expected \"mppi-jump checkpoint 1\""},
       {prelude("compare " + T + " --results r.json")}},
      // The matched regime's settings (preregistration §1): Σ_J's reading and the cart pole's w_x.
      {"RunSigmaJReadingUnknown", "run", C::bad_value, "run --sigma-j-reading variance " + T + " --trajectory t.csv",
       {"invalid sigma_j_reading", "covariance", "standard_deviation", "'variance'"}, {sentinel("t.csv")}},
      {"RunSigmaJStandardDeviationNegative", "run", C::bad_value,
       "run --sigma-j-reading standard_deviation --sigma-j -1 " + T + " --trajectory t.csv",
       {"invalid sigma_j", "standard deviations", ">= 0"}, {sentinel("t.csv")}},
      {"RunConfigSigmaJStandardDeviationMatrix", "run", C::matrix, "run --config c.json " + T,
       {"invalid sigma_j", "standard deviations", "not a full matrix"},
       {file("c.json", R"({"sigma_j_reading": "standard_deviation", "sigma_j": [[1.0]]})")}},
      {"RunCartPositionWeightOnTheQuadrotor", "run", C::field,
       "run --system quadrotor --cart-position-weight 10 " + T + " --trajectory t.csv",
       {"invalid cart_position_weight", "the cart pole's weight w_x", "'quadrotor' has none"}, {sentinel("t.csv")}},
      {"RunCartPositionWeightNegative", "run", C::bad_value, "run --cart-position-weight -2 " + T,
       {"invalid cart_position_weight", ">= 0"}},
      {"RunCartPositionWeightNaN", "run", C::bad_value, "run --cart-position-weight nan " + T,
       {"invalid cart_position_weight", "finite number"}},
      {"RunCheckpointOfAnotherCartPositionWeight", "run", C::resume_file,
       "run " + T + " --cart-position-weight 10 --checkpoint ck.json",
       {"invalid checkpoint", "cart_position_weight is missing in the file, 10.0 now"},
       {prelude("run " + T + " --checkpoint ck.json")}},

      // ---------------- compare ----------------
      {"CompareTrialsZero", "compare", C::count, "compare " + T + " --trials 0 --results r.json",
       {"invalid trials", "1..1000000"}},
      {"CompareTrialsAbsurd", "compare", C::count, "compare " + T + " --trials 5000000", {"invalid trials", "1..1000000"}},
      {"CompareTrialsNotAnInteger", "compare", C::wrong_type, "compare " + T + " --trials abc", {"--trials", "abc"}},
      {"CompareLambdaNegative", "compare", C::bad_value, "compare " + T + " --lambda -1 --results r.json",
       {"invalid lambda", "> 0"}, {sentinel("r.json")}},
      {"CompareConfigSigmaJIndefinite", "compare", C::matrix, "compare --config c.json",
       {"invalid sigma_j", "positive semi-definite"},
       {file("c.json", kQuadSym + R"("sigma_j": [[1,2,0,0],[2,1,0,0],[0,0,1,0],[0,0,0,1]]})")}},
      {"CompareConfigUnknownField", "compare", C::field, "compare " + T + " --config c.json",
       {"invalid trails", "not a known setting"}, {file("c.json", R"({"trails": 3})")}},
      {"CompareUnknownFlag", "compare", C::field, "compare " + T + " --trails 3", {"--trails", "see mppi-jump --help"}},
      {"CompareResultsOfOtherSettings", "compare", C::resume_file, "compare --samples 5 --horizon 3 --steps 2 --results r.json",
       {"invalid results", "'r.json'", "samples is 4 in the file, 5 now"}, {prelude("compare " + T + " --results r.json")}},
      {"CompareResultsTruncated", "compare", C::resume_file, "compare " + T + " --results r.json",
       {"invalid results", "'r.json'", "not valid JSON"},
       {prelude("compare " + T + " --results r.json"), truncate_half("r.json")}},
      {"CompareResultsEntryWithoutSuccess", "compare", C::resume_file, "compare " + T + " --trials 2 --results r.json",
       {"invalid results", "'r.json' is corrupted", "trials[0] needs 'success'"},
       {prelude("compare " + T + " --results r.json"), edit("r.json", "\"success\"", "\"succes\"")}},
      {"CompareResultsTrialsNotAList", "compare", C::resume_file, "compare " + T + " --results r.json",
       {"invalid results", "'r.json' is corrupted", "'trials' must be a list"},
       {prelude("compare " + T + " --results r.json"), edit("r.json", "\"trials\": [", "\"trials\": \"x\", \"other\": [")}},
      {"CompareResultsWithoutFormat", "compare", C::resume_file, "compare " + T + " --results r.json",
       {"invalid results", "'r.json' has no \"format\" field", "\"mppi-jump compare results 1\""},
       {prelude("compare " + T + " --results r.json"), edit("r.json", "\"format\": \"mppi-jump compare results 1\",", "")}},
      {"CompareResultsOfAnotherVersion", "compare", C::resume_file, "compare " + T + " --results r.json",
       {"invalid results", "has format \"mppi-jump compare results 0\"", "expected \"mppi-jump compare results 1\""},
       {prelude("compare " + T + " --results r.json"), edit("r.json", "results 1", "results 0")}},
      {"CompareResultsIsACheckpoint", "compare", C::resume_file, "compare " + T + " --results ck.json",
       {"invalid results", "has format \"mppi-jump checkpoint 1\"", "expected \"mppi-jump compare results 1\""},
       {prelude("run " + T + " --checkpoint ck.json")}},
      {"CompareResultsDirectory", "compare", C::input_file, "compare " + T + " --results d", {"invalid results", "directory"},
       {folder("d")}},
      {"CompareResultsUnreadable", "compare", C::input_file, "compare " + T + " --results r.json",
       {"invalid results", "cannot read"}, {unreadable("r.json", "{}")}},
      {"CompareResultsUnderARegularFile", "compare", C::output_path, "compare " + T + " --results afile/r.json",
       {"invalid results", "'afile' is not a folder"}, {sentinel("afile")}},

      // ---------------- simulate ----------------
      {"SimulateControlsWrongColumnCount", "simulate", C::csv, "simulate --controls u.csv --output o.csv",
       {"invalid controls file", "must have 1 columns", "got 2"}, {file("u.csv", "u0,u1\n1,2\n"), sentinel("o.csv")}},
      {"SimulateControlsRaggedRow", "simulate", C::csv, "simulate --controls u.csv --output o.csv",
       {"invalid controls file", "'u.csv' line 3", "2 columns, header has 1"},
       {file("u.csv", "u0\n1\n2,3\n"), sentinel("o.csv")}},
      {"SimulateControlsNotANumber", "simulate", C::csv, "simulate --controls u.csv --output o.csv",
       {"invalid controls file", "'u.csv' line 3", "'abc' is not a finite number"},
       {file("u.csv", "u0\n1\nabc\n"), sentinel("o.csv")}},
      {"SimulateControlsNaN", "simulate", C::csv, "simulate --controls u.csv --output o.csv",
       {"'u.csv' line 2", "'nan' is not a finite number"}, {file("u.csv", "u0\nnan\n1\n"), sentinel("o.csv")}},
      {"SimulateControlsInfinite", "simulate", C::csv, "simulate --controls u.csv --output o.csv",
       {"'u.csv' line 3", "'-inf' is not a finite number"}, {file("u.csv", "u0\n1\n-inf\n"), sentinel("o.csv")}},
      {"SimulateControlsEscapeSequence", "simulate", C::csv, "simulate --controls u.csv --output o.csv",
       {"'u.csv' line 2", "'\\x1B[2J' is not a finite number"}, {file("u.csv", "u0\n\x1b[2J\n"), sentinel("o.csv")}},
      {"SimulateControlsHeaderOnly", "simulate", C::csv, "simulate --controls u.csv --output o.csv",
       {"invalid controls file", "'u.csv' has a header but no rows"}, {file("u.csv", "u0\n"), sentinel("o.csv")}},
      {"SimulateControlsWithoutHeader", "simulate", C::csv, "simulate --controls u.csv --output o.csv",
       {"invalid controls file", "'u.csv' line 1 must be a header"}, {file("u.csv", "1\n2\n"), sentinel("o.csv")}},
      {"SimulateControlsEmpty", "simulate", C::input_file, "simulate --controls u.csv --output o.csv",
       {"invalid controls file", "'u.csv' is empty"}, {file("u.csv", ""), sentinel("o.csv")}},
      {"SimulateControlsBinary", "simulate", C::input_file, "simulate --controls u.csv --output o.csv",
       {"invalid controls file", "'u.csv' line 2", "is not a finite number"},
       {file("u.csv", std::string("\x00\x01\xff\xfe,\x1b\n\x89PNG\x00\x00\x07\n", 15)), sentinel("o.csv")}},
      {"SimulateControlsHugeNumber", "simulate", C::input_file, "simulate --controls u.csv --output o.csv",
       {"'u.csv' line 2", "(10000000 bytes) is not a finite number"},
       {big("u.csv", "u0\n", '9', 10000004, "\n"), sentinel("o.csv")}},
      {"SimulateControlsVanished", "simulate", C::input_file, "simulate --controls u.csv --output o.csv",
       {"invalid controls file", "cannot read 'u.csv'"}, {dangling("u.csv"), sentinel("o.csv")}},
      {"SimulateControlsDirectory", "simulate", C::input_file, "simulate --controls d --output o.csv",
       {"invalid controls file", "directory"}, {folder("d"), sentinel("o.csv")}},
      {"SimulateControlsUnreadable", "simulate", C::input_file, "simulate --controls u.csv --output o.csv",
       {"invalid controls file", "cannot read"}, {unreadable("u.csv", "u0\n1\n"), sentinel("o.csv")}},
      {"SimulateOutputInProc", "simulate", C::output_path, "simulate --controls u.csv --output /proc/x/y",
       {"invalid output", "'/proc/x' does not exist"}, {file("u.csv", "u0\n1\n")}},
      {"SimulateOutputOverAProcFile", "simulate", C::output_path, "simulate --controls u.csv --output /proc/self/status",
       {"invalid output", "cannot write '/proc/self/status'"}, {file("u.csv", "u0\n1\n")}},
      {"SimulateOutputEmptyPath", "simulate", C::output_path, "simulate --controls u.csv --output ''",
       {"invalid output", "must name a file"}, {file("u.csv", "u0\n1\n")}},
      {"SimulateNoiseUnknown", "simulate", C::bad_value, "simulate --controls u.csv --noise maybe --output o.csv",
       {"invalid noise", "on or off"}, {file("u.csv", "u0\n1\n"), sentinel("o.csv")}},
      {"SimulateDtNegative", "simulate", C::bad_value, "simulate --controls u.csv --dt -0.01 --output o.csv",
       {"invalid dt", "> 0"}, {file("u.csv", "u0\n1\n"), sentinel("o.csv")}},
      {"SimulateInitialStateWrongSize", "simulate", C::matrix, "simulate --controls u.csv --initial-state 1,2 --output o.csv",
       {"invalid initial_state", "must have 4 components"}, {file("u.csv", "u0\n1\n"), sentinel("o.csv")}},
      {"SimulateMissingControls", "simulate", C::field, "simulate --output o.csv", {"--controls", "required"},
       {sentinel("o.csv")}},

      // ---------------- sample ----------------
      {"SampleIterationNegative", "sample", C::bad_value, "sample " + T + " --iteration -1 --output s.csv",
       {"invalid iteration", "0..9223372036854775807"}, {sentinel("s.csv")}},
      {"SampleIterationFraction", "sample", C::wrong_type, "sample " + T + " --iteration 1.5 --output s.csv",
       {"invalid iteration", "0..9223372036854775807", "'1.5'"}, {sentinel("s.csv")}},
      {"SampleStreamUnknown", "sample", C::bad_value, "sample " + T + " --stream world --output s.csv",
       {"invalid stream", "sampling or true"}, {sentinel("s.csv")}},
      {"SampleSamplesZero", "sample", C::count, "sample --samples 0 --horizon 3 --output s.csv", {"invalid samples", ">= 1"},
       {sentinel("s.csv")}},
      {"SampleOutputAbsurd", "sample", C::count, "sample --samples 2000000000 --horizon 2000000000 --output s.csv",
       {"invalid samples", "GiB", "MPPI_JUMP_MEMORY_LIMIT_GIB"}, {sentinel("s.csv")}},
      {"SampleTrueStreamAbsurdSteps", "sample", C::count, "sample --stream true --steps 2000000000 --output s.csv",
       {"invalid steps", "GiB"}, {sentinel("s.csv")}},
      {"SampleSigmaJInfinite", "sample", C::bad_value, "sample " + T + " --sigma-j inf --output s.csv",
       {"invalid sigma_j", "finite number"}, {sentinel("s.csv")}},
      {"SampleSigmaDWrongLength", "sample", C::matrix, "sample --system quadrotor " + T + " --sigma-d 1,2 --output s.csv",
       {"invalid sigma_d", "one number or 4"}, {sentinel("s.csv")}},
      {"SampleConfigSigmaJNegativeDiagonal", "sample", C::matrix, "sample --config c.json --output s.csv",
       {"invalid sigma_j", "positive semi-definite"},
       {file("c.json", kQuadSym + R"("sigma_j": [1, 1, -1, 1]})"), sentinel("s.csv")}},
      {"SampleNuDtAboveOne", "sample", C::jump_rate, "sample " + T + " --nu 100 --output s.csv", {"invalid nu", "< 1"},
       {sentinel("s.csv")}},
      {"SampleOutputDirectory", "sample", C::output_path, "sample " + T + " --output d", {"invalid output", "directory"},
       {folder("d")}},
      {"SampleMissingOutput", "sample", C::field, "sample " + T, {"--output", "required"}},
      {"SampleUnknownFlag", "sample", C::field, "sample " + T + " --colour red --output s.csv", {"--colour"},
       {sentinel("s.csv")}},
      {"SampleMemoryLimitNotANumber", "sample", C::bad_value, "sample " + T + " --output s.csv",
       {"invalid MPPI_JUMP_MEMORY_LIMIT_GIB", "positive number"}, {sentinel("s.csv")}, "MPPI_JUMP_MEMORY_LIMIT_GIB=lots"},

      // ---------------- update ----------------
      {"UpdateControlsWrongRowCount", "update", C::csv, "update --samples 4 --horizon 5 --controls u.csv --output o.csv",
       {"invalid controls file", "horizon (5) rows"}, {file("u.csv", "u0\n1\n2\n"), sentinel("o.csv")}},
      {"UpdateControlsNaN", "update", C::csv, "update --samples 4 --horizon 2 --controls u.csv --trace t.json",
       {"'u.csv' line 3", "'NaN' is not a finite number"}, {file("u.csv", "u0\n1\nNaN\n"), sentinel("t.json")}},
      {"UpdateIterationTooLarge", "update", C::bad_value, "update " + T + " --law sg --iteration 18446744073709551615",
       {"invalid iteration", "0..9223372036854775807"}},
      {"UpdateIterationText", "update", C::wrong_type, "update " + T + " --iteration abc --output o.csv",
       {"invalid iteration", "'abc'"}, {sentinel("o.csv")}},
      {"UpdateAlphaNegative", "update", C::bad_value, "update " + T + " --law sg --alpha -1 --output o.csv",
       {"invalid alpha", "> 0"}, {sentinel("o.csv")}},
      {"UpdateAlphaDecayNegative", "update", C::bad_value, "update " + T + " --law sg --alpha-decay -0.5",
       {"invalid alpha_decay", ">= 0"}},
      {"UpdateAlphaOffsetZero", "update", C::bad_value, "update " + T + " --law sg --alpha-offset 0",
       {"invalid alpha_offset", "> 0"}},
      {"UpdateExplorationNaN", "update", C::bad_value, "update " + T + " --exploration NaN", {"invalid exploration", "finite"}},
      {"UpdateLawUnknown", "update", C::bad_value, "update " + T + " --law gd", {"invalid law", "is (Eq. 36) or sg"}},
      {"UpdateMemoryAbsurd", "update", C::count, "update --samples 2000000000 --horizon 2000000000 --trace t.json",
       {"invalid samples", "GiB"}, {sentinel("t.json")}},
      {"UpdateTraceUnderARegularFile", "update", C::output_path, "update " + T + " --trace afile/t.json",
       {"invalid trace", "'afile' is not a folder"}, {sentinel("afile")}},
      {"UpdateOutputInProc", "update", C::output_path, "update " + T + " --trace t.json --output /proc/x/y",
       {"invalid output", "'/proc/x' does not exist"}, {sentinel("t.json")}},
      {"UpdateConfigInitialStateBooleans", "update", C::wrong_type, "update " + T + " --config c.json --output o.csv",
       {"invalid initial_state", "list of numbers", "boolean"},
       {file("c.json", R"({"initial_state": [true, 0, 0, 0]})"), sentinel("o.csv")}},
      {"UpdateConfigSeedNegative", "update", C::bad_value, "update " + T + " --config c.json --output o.csv",
       {"invalid seed", "0..18446744073709551615", "-1"}, {file("c.json", R"({"seed": -1})"), sentinel("o.csv")}},
      {"UpdateControlsUnreadable", "update", C::input_file, "update --samples 4 --horizon 1 --controls u.csv --output o.csv",
       {"invalid controls file", "cannot read"}, {unreadable("u.csv", "u0\n1\n"), sentinel("o.csv")}},

      // ---------------- bench ----------------
      {"BenchRepetitionsZero", "bench", C::count, "bench --quick --repetitions 0", {"invalid repetitions", "1..1000"}},
      {"BenchRepetitionsAbsurd", "bench", C::count, "bench --quick --repetitions 1000000000",
       {"invalid repetitions", "1..1000"}},
      {"BenchRepetitionsNotAnInteger", "bench", C::wrong_type, "bench --quick --repetitions many",
       {"--repetitions", "many"}},
      {"BenchInstructionSetUnknown", "bench", C::bad_value, "bench --quick --instruction-set avx9000",
       {"invalid instruction_set", "sse2", "'avx9000'"}},
      {"BenchInstructionSetEnvironmentUnknown", "bench", C::bad_value, "bench --quick",
       {"invalid MPPI_JUMP_ISA", "sse2", "'bogus'"}, {}, "MPPI_JUMP_ISA=bogus"},
      {"BenchUnknownFlag", "bench", C::field, "bench --quick --samples 4", {"--samples", "see mppi-jump --help"}},
      {"VersionWithUnknownInstructionSet", "--version", C::bad_value, "--version", {"invalid MPPI_JUMP_ISA", "sse2"}, {},
       "MPPI_JUMP_ISA=bogus"},
      {"NoCommand", "(none)", C::field, "", {"subcommand", "see mppi-jump --help"}},

      // ---------------- reproduce ----------------
      {"ReproduceExperimentMissingSeed", "reproduce", C::field, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.seed", "is missing"}, {file("e.json", experiment_with("\"seed\": 11,", ""))}},
      {"ReproduceExperimentUnknownField", "reproduce", C::field, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.colour", "not a known field"},
       {file("e.json", experiment_with("\"seed\": 11,", "\"seed\": 11, \"colour\": 1,"))}},
      {"ReproduceExperimentUnknownSetting", "reproduce", C::field, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.rows[].settings.sampels", "not a known setting"},
       {file("e.json", experiment_with("\"nu\": 0.25", "\"sampels\": 4, \"nu\": 0.25"))}},
      {"ReproduceExperimentTrialsFraction", "reproduce", C::wrong_type, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.trials", "integer in 1..1000000", "2.5"}, {file("e.json", experiment_with("\"trials\": 1,", "\"trials\": 2.5,"))}},
      {"ReproduceExperimentTrialsBoolean", "reproduce", C::wrong_type, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.trials", "integer", "boolean"},
       {file("e.json", experiment_with("\"trials\": 1,", "\"trials\": true,"))}},
      {"ReproduceExperimentSettingsNotAnObject", "reproduce", C::wrong_type, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.rows[].settings", "JSON object"},
       {file("e.json", experiment_with("\"settings\": {\"nu\": 0.25, \"sigma_j\": 1.0}", "\"settings\": 5"))}},
      {"ReproduceExperimentStrideString", "reproduce", C::wrong_type, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.trajectory_stride", "integer"},
       {file("e.json", experiment_with("\"seed\": 11,", "\"seed\": 11, \"trajectory_stride\": \"five\","))}},
      {"ReproduceExperimentSeedNegative", "reproduce", C::bad_value, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.seed", "0..18446744073709551615"}, {file("e.json", experiment_with("\"seed\": 11,", "\"seed\": -1,"))}},
      {"ReproduceExperimentTrialsZero", "reproduce", C::count, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.trials", "1..1000000"}, {file("e.json", experiment_with("\"trials\": 1,", "\"trials\": 0,"))}},
      {"ReproduceExperimentRowsEmpty", "reproduce", C::count, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.rows", "non-empty"},
       {file("e.json", experiment_with("[{\"label\": \"one\", \"settings\": {\"nu\": 0.25, \"sigma_j\": 1.0}}]", "[]"))}},
      {"ReproduceExperimentNuDtAboveOne", "reproduce", C::jump_rate, "reproduce table1 --experiment e.json --out o",
       {"invalid nu", "< 1", "experiment.rows[0]"}, {file("e.json", experiment_with("\"nu\": 0.25", "\"nu\": 100"))}},
      {"ReproduceExperimentSigmaJWrongSize", "reproduce", C::matrix, "reproduce table1 --experiment e.json --out o",
       {"invalid sigma_j", "must have 1 rows", "experiment.rows[0]"},
       {file("e.json", experiment_with("\"sigma_j\": 1.0", "\"sigma_j\": [[1, 2], [3, 4]]"))}},
      {"ReproduceExperimentEmpty", "reproduce", C::input_file, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment", "'e.json' is not valid JSON"}, {file("e.json", "")}},
      {"ReproduceExperimentBinary", "reproduce", C::input_file, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment", "not valid JSON"}, {file("e.json", std::string("\x7f" "ELF\x02\x01\x01\x00\x1b]0;x\x07", 14))}},
      {"ReproduceExperimentEnormousNumber", "reproduce", C::input_file, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment", "not valid JSON", "bytes)"}, {big("e.json", "{\"trials\": ", '1', 4u << 20, "}")}},
      {"ReproduceExperimentEnormous", "reproduce", C::input_file, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment", "'e.json' is 50.0 MiB", "at most 16 MiB"},
       {big("e.json", "{\"name\": \"", 'x', 50u << 20, "\"}")}},
      {"ReproduceExperimentDirectory", "reproduce", C::input_file, "reproduce table1 --experiment d --out o",
       {"invalid experiment", "directory"}, {folder("d")}},
      {"ReproduceExperimentUnreadable", "reproduce", C::input_file, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment", "cannot read"}, {unreadable("e.json", kExperiment)}},
      {"ReproduceExperimentVanished", "reproduce", C::input_file, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment", "cannot read"}, {dangling("e.json")}},
      // A study (several files): a repeated name, or a bad second file, refused before any folder.
      {"ReproduceStudyNameTwice", "reproduce", C::field, "reproduce table1 --experiment e.json e.json --out o",
       {"invalid experiment", "two files name the experiment", "give each once"}, {file("e.json", kExperiment)}},
      {"ReproduceStudySecondFileBad", "reproduce", C::field, "reproduce table1 --experiment e.json f.json --out o",
       {"invalid experiment.seed", "is missing"},
       {file("e.json", kExperiment), file("f.json", experiment_with("\"seed\": 11,", ""))}},
      {"ReproduceOutInProc", "reproduce", C::output_path, "reproduce table1 --experiment e.json --out /proc/x/y",
       {"invalid out", "cannot create the folder"}, {file("e.json", kExperiment)}},
      {"ReproduceOutUnderARegularFile", "reproduce", C::output_path, "reproduce table1 --experiment e.json --out afile/o",
       {"invalid out", "cannot create the folder"}, {file("e.json", kExperiment), sentinel("afile")}},
      {"ReproduceShardOfZero", "reproduce", C::count, "reproduce table1 --experiment e.json --shard 0/0 --out o",
       {"invalid shard", "0 <= i < n"}, {file("e.json", kExperiment)}},
      {"ReproduceTrialsAbsurd", "reproduce", C::count, "reproduce table1 --experiment e.json --trials 2000000 --out o",
       {"invalid trials", "1..1000000"}, {file("e.json", kExperiment)}},
      {"ReproduceTargetUnknown", "reproduce", C::bad_value, "reproduce table3 --out o", {"invalid target", "table1, table2"}},
      {"ReproduceMergeWithoutFrom", "reproduce", C::field, "reproduce merge --out o", {"invalid from", "--from DIR"}},
      {"ReproduceManifestTruncated", "reproduce", C::resume_file, "reproduce table1 --experiment e.json --out o",
       {"invalid out", "manifest.json' is corrupted"},
       {file("e.json", kExperiment), prelude("reproduce table1 --experiment e.json --out o"),
        truncate_half("o/table1/manifest.json")}},
      {"ReproduceManifestOfAnotherVersion", "reproduce", C::resume_file, "reproduce table1 --experiment e.json --out o",
       {"invalid out", "manifest.json' has format 2, expected 1"},
       {file("e.json", kExperiment), prelude("reproduce table1 --experiment e.json --out o"),
        edit("o/table1/manifest.json", "\"format\": 1", "\"format\": 2")}},
      {"ReproduceRecordCorrupted", "reproduce", C::resume_file, "reproduce table1 --experiment e.json --out o",
       {"invalid results", "trials.jsonl' line 1", "corrupted or from another version"},
       {file("e.json", kExperiment), prelude("reproduce table1 --experiment e.json --out o"),
        edit("o/table1/trials.jsonl", "\"success\":", "\"succes\":")}},
      {"ReproduceFolderOfAnotherExperiment", "reproduce", C::resume_file, "reproduce table1 --experiment e2.json --out o",
       {"invalid out", "holds a run with other arguments"},
       {file("e.json", kExperiment), prelude("reproduce table1 --experiment e.json --out o"),
        file("e2.json", experiment_with("\"lambda\": 1.0", "\"lambda\": 2.0"))}},
      {"ReproduceCalibrationFromNowhere", "reproduce", C::input_file,
       "reproduce table1 --experiment e.json --shard 0/2 --calibration-from nowhere --out o",
       {"invalid calibration-from", "holds no run of"}, {file("e.json", kExperiment)}},
      {"ReproduceCalibrationFromAnotherExperiment", "reproduce", C::resume_file,
       "reproduce table1 --experiment e2.json --shard 0/2 --calibration-from c --out o",
       {"invalid calibration-from", "ran another experiment"},
       {file("e.json", kExperiment), prelude("reproduce table1 --experiment e.json --calibration-only --out c"),
        file("e2.json", experiment_with("\"lambda\": 1.0", "\"lambda\": 2.0"))}},
      // The matched regime's experiment fields (preregistration §1).
      {"ReproduceExperimentCalibrationMethodUnknown", "reproduce", C::bad_value, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.calibration.method", "ess", "matched_regime", "'closest'"},
       {file("e.json", experiment_with("\"trials\": 1, \"candidates\"", "\"trials\": 1, \"method\": \"closest\", \"candidates\""))}},
      {"ReproduceExperimentMatchedRowsEqual", "reproduce", C::field, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.calibration.target_row", "must differ from mild_row"},
       {file("e.json", experiment_with("\"trials\": 1, \"candidates\"",
                                       "\"trials\": 1, \"method\": \"matched_regime\", \"mild_row\": 0, \"target_row\": 0, "
                                       "\"target_old_rate\": 0.5, \"min_mild_successes\": 1, \"candidates\""))}},
      {"ReproduceExperimentMatchedRowOutOfRange", "reproduce", C::bad_value, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.calibration.target_row", "0..0"},
       {file("e.json", experiment_with("\"trials\": 1, \"candidates\"",
                                       "\"trials\": 1, \"method\": \"matched_regime\", \"mild_row\": 0, \"target_row\": 1, "
                                       "\"target_old_rate\": 0.5, \"min_mild_successes\": 1, \"candidates\""))}},
      {"ReproduceExperimentMatchedMinAboveTrials", "reproduce", C::count, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.calibration.min_mild_successes", "0..1"},
       {file("e.json", replaced(experiment_with("\"trials\": 1, \"candidates\"",
                                                "\"trials\": 1, \"method\": \"matched_regime\", \"mild_row\": 0, \"target_row\": 1, "
                                                "\"target_old_rate\": 0.5, \"min_mild_successes\": 2, \"candidates\""),
                                "\"rows\": [{", "\"rows\": [{\"label\": \"two\", \"settings\": {\"nu\": 0.25}}, {"))}},
      {"ReproduceExperimentMatchedRateAboveOne", "reproduce", C::bad_value, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.calibration.target_old_rate", "[0, 1]", "61"},
       {file("e.json", replaced(experiment_with("\"trials\": 1, \"candidates\"",
                                                "\"trials\": 1, \"method\": \"matched_regime\", \"mild_row\": 0, \"target_row\": 1, "
                                                "\"target_old_rate\": 61, \"min_mild_successes\": 1, \"candidates\""),
                                "\"rows\": [{", "\"rows\": [{\"label\": \"two\", \"settings\": {\"nu\": 0.25}}, {"))}},
      {"ReproduceExperimentMatchedRowGiven", "reproduce", C::field, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.calibration.row", "belongs to the ess method"},
       {file("e.json", experiment_with("\"trials\": 1, \"candidates\"",
                                       "\"trials\": 1, \"row\": 0, \"method\": \"matched_regime\", \"candidates\""))}},
      {"ReproduceExperimentCandidateToleranceUnknown", "reproduce", C::field, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.calibration.candidates[0].success.target_radius", "balance_angle, hold_time"},
       {file("e.json", experiment_with("[{\"lambda\": 1.0}]", "[{\"lambda\": 1.0, \"success\": {\"target_radius\": 2}}]"))}},
      {"ReproduceExperimentCandidateToleranceNegative", "reproduce", C::bad_value, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.calibration.candidates[0].success.balance_angle", "> 0"},
       {file("e.json", experiment_with("[{\"lambda\": 1.0}]", "[{\"lambda\": 1.0, \"success\": {\"balance_angle\": -1}}]"))}},
      {"ReproduceExperimentCandidateToleranceString", "reproduce", C::wrong_type, "reproduce table1 --experiment e.json --out o",
       {"invalid experiment.calibration.candidates[0].success.task_angle", "number"},
       {file("e.json", experiment_with("[{\"lambda\": 1.0}]", "[{\"lambda\": 1.0, \"success\": {\"task_angle\": \"wide\"}}]"))}},
      {"ReproduceExperimentCandidateCartWeightNegative", "reproduce", C::bad_value, "reproduce table1 --experiment e.json --out o",
       {"invalid cart_position_weight", ">= 0", "experiment.calibration.candidates[0]"},
       {file("e.json", experiment_with("[{\"lambda\": 1.0}]", "[{\"lambda\": 1.0, \"cart_position_weight\": -2}]"))}},
      {"ReproduceCalibrationOnlySharded", "reproduce", C::field,
       "reproduce table1 --experiment e.json --shard 0/2 --calibration-only --out o",
       {"invalid calibration-only", "no --shard"}, {file("e.json", kExperiment)}},
  };
  return v;
}

// ---- the runner -----------------------------------------------------------------------------

struct Entry {
  std::string type;  // file, dir, link
  std::string data;  // file: size and contents; link: target
};

std::map<std::string, Entry> snapshot(const fs::path& dir) {
  std::map<std::string, Entry> out;
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied);
       it != fs::recursive_directory_iterator(); ++it) {
    const fs::path& p = it->path();
    const std::string rel = fs::relative(p, dir).string();
    const auto status = fs::symlink_status(p);
    if (fs::is_symlink(status)) {
      out[rel] = {"link", fs::read_symlink(p).string()};
    } else if (fs::is_directory(status)) {
      out[rel] = {"dir", ""};
    } else {
      // Small files by content; large ones (the 50 MB inputs) by size and modification time.
      const auto size = fs::file_size(p);
      std::string fingerprint = std::to_string(fs::last_write_time(p).time_since_epoch().count());
      if (size <= (1u << 20)) {
        std::ifstream in(p, std::ios::binary);
        fingerprint = in ? std::to_string(std::hash<std::string>{}(read_all(p))) : "unreadable:" + fingerprint;
      }
      out[rel] = {"file", std::to_string(size) + ":" + fingerprint + ":" +
                              std::to_string(static_cast<int>(status.permissions()))};
    }
  }
  return out;
}

class Battery : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() / ("mppi_jump_battery_" + std::to_string(::getpid()) + "_" + GetParam().name);
    fs::remove_all(base_);
    fs::create_directories(base_ / "work");
  }
  void TearDown() override {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(base_, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec))
      if (!fs::is_symlink(it->symlink_status())) fs::permissions(it->path(), fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(base_, ec);
  }
  fs::path base_;
};

TEST_P(Battery, RefusedWithExitTwoAndOneLineNamingTheField) {
  const Case& c = GetParam();
  Context context{base_ / "work"};
  for (const Step& step : c.setup) step(context);
  for (const auto& problem : context.problems) ADD_FAILURE() << "setup: " << problem;
  if (!context.problems.empty()) return;
  if (context.unreadable_is_readable)
    GTEST_SKIP() << "running as root: chmod 000 does not stop reads, so an unreadable file cannot be made here";
  const auto before = snapshot(context.dir);

  const int status = run_in(context.dir, c.env, c.args, base_ / "stdout", base_ / "stderr");
  const std::string out = read_all(base_ / "stdout"), err = read_all(base_ / "stderr");
  const std::string shown = err.substr(0, 2000);

  EXPECT_EQ(status, 2) << (status == 124 ? "a hang (killed by timeout 20)"
                           : status > 128 ? "a crash (signal " + std::to_string(status - 128) + ")"
                                          : "exit " + std::to_string(status))
                       << "\n$ mppi-jump " << c.args.substr(0, 300) << "\nstderr: " << shown;
  EXPECT_TRUE(out.empty()) << "stdout: " << out.substr(0, 500);
  ASSERT_FALSE(err.empty()) << "no message";
  const std::size_t newline = err.find('\n');
  EXPECT_EQ(newline, err.size() - 1) << "not exactly one line: " << shown;
  const std::string line = err.substr(0, newline);
  EXPECT_EQ(line.rfind("mppi-jump: error: ", 0), 0u) << line.substr(0, 500);
  for (const auto& part : c.expect)
    EXPECT_NE(line.find(part), std::string::npos) << "expected '" << part << "' in: " << line.substr(0, 1000);
  EXPECT_LE(line.size(), 1100u) << "a message this long echoes the input: " << line.substr(0, 300) << "...";
  for (const char ch : line)
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F) {
      ADD_FAILURE() << "control character " << int(ch) << " in the message: " << line.substr(0, 500);
      break;
    }

  const auto after = snapshot(context.dir);
  for (const auto& [path, entry] : after) {
    const auto was = before.find(path);
    if (was == before.end())
      ADD_FAILURE() << "created '" << path << "'";
    else if (was->second.type != entry.type || was->second.data != entry.data)
      ADD_FAILURE() << "changed '" << path << "'";
  }
  for (const auto& [path, entry] : before)
    if (!after.count(path)) ADD_FAILURE() << "removed '" << path << "'";
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(BadInput, Battery, ::testing::ValuesIn(cases()), case_name);

// The table itself: at least 60 cases, every command and category covered, names unique, and
// every edit of the shared inputs found.
TEST(BatteryTable, CoversEveryCommandAndCategory) {
  const auto all = cases();
  EXPECT_TRUE(table_problems().empty()) << table_problems().front();
  EXPECT_GE(all.size(), 60u);
  std::map<std::string, int> per_command;
  std::map<std::string, int> per_category;
  std::set<std::string> names;
  for (const auto& c : all) {
    ++per_command[c.command];
    ++per_category[category_name(c.category)];
    EXPECT_TRUE(names.insert(c.name).second) << "two cases named " << c.name;
    EXPECT_FALSE(c.expect.empty()) << c.name;
  }
  for (const char* command : {"run", "compare", "simulate", "sample", "update", "bench", "reproduce"})
    EXPECT_GE(per_command[command], 5) << command;
  for (int k = 0; k <= static_cast<int>(Category::resume_file); ++k)
    EXPECT_GE(per_category[category_name(static_cast<Category>(k))], 3) << category_name(static_cast<Category>(k));
  std::ostringstream summary;
  summary << all.size() << " cases;";
  for (const auto& [command, n] : per_command) summary << " " << command << " " << n << ",";
  summary << "\n";
  for (const auto& [category, n] : per_category) summary << "  " << category << ": " << n << "\n";
  std::printf("%s", summary.str().c_str());
}

// The good twins of the battery's inputs: the same commands with the bad part taken out run
// (exit 0), so each case is refused for its bad part and nothing else.
TEST(BatteryTable, TheInputsTheCasesEditAreGood) {
  const fs::path dir = fs::temp_directory_path() / ("mppi_jump_battery_good_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "e.json") << kExperiment;
  std::ofstream(dir / "u.csv") << "u0\n1\n2\n";
  std::ofstream(dir / "q.json") << kQuadSym << R"("sigma_j": [1, 1, 1, 1]})";
  const fs::path out = dir / "out.txt";
  for (const std::string& args : std::vector<std::string>{
           "run " + kTiny + " --checkpoint ck.json --trajectory t.csv", "run " + kTiny + " --checkpoint ck.json",
        "compare " + kTiny + " --results r.json", "compare " + kTiny + " --results r.json --trials 2",
        "run --config q.json", "simulate --controls u.csv --output o.csv", "sample " + kTiny + " --output s.csv",
        "update --samples 4 --horizon 2 --controls u.csv --trace t.json --output o.csv",
        "reproduce table1 --experiment e.json --out o", "reproduce table1 --experiment e.json --out o",
        "bench --quick --repetitions 1"}) {
    const int status = run_in(dir, "", args, out, out);
    EXPECT_EQ(status, 0) << args << "\n" << read_all(out).substr(0, 1000);
  }
  fs::remove_all(dir);
}

}  // namespace
