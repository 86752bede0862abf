// The program's error paths: one clear message naming the field, exit status 2, and no
// output file half-written.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

struct Result {
  int status;
  std::string output;
};

Result run(const std::string& arguments) {
  const std::string command = std::string(MPPI_JUMP_BINARY) + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  std::array<char, 512> buffer{};
  while (pipe && fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
  const int raw = pipe ? pclose(pipe) : -1;
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, output};
}

// Column k of a CSV line, as a number.
double csv_field(const std::string& line, int k) {
  std::stringstream ss(line);
  std::string item;
  for (int i = 0; i <= k; ++i) std::getline(ss, item, ',');
  return std::stod(item);
}

// A cart-pole episode CSV row (t,x,x_dot,theta,theta_dot,u0,eps0,jump,mark0) holds the noise
// of a `sample` CSV row (sample,step,eps0,jump,mark0).
void expect_same_noise(const std::string& episode_row, const std::string& sample_row, int row) {
  EXPECT_NEAR(csv_field(episode_row, 6), csv_field(sample_row, 2), 1e-12 * (1 + std::abs(csv_field(sample_row, 2)))) << row;
  EXPECT_EQ(csv_field(episode_row, 7), csv_field(sample_row, 3)) << row;
  EXPECT_NEAR(csv_field(episode_row, 8), csv_field(sample_row, 4), 1e-12 * (1 + std::abs(csv_field(sample_row, 4)))) << row;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mppi_jump_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(path(name)) << text; }
  // A failing command: status 2, a message naming `field`, and `output` not created.
  void expect_rejected(const std::string& arguments, const std::string& field, const std::string& output = "") {
    const Result r = run(arguments);
    EXPECT_EQ(r.status, 2) << arguments << "\n" << r.output;
    EXPECT_NE(r.output.find("error"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(field), std::string::npos) << "expected '" << field << "' in: " << r.output;
    if (!output.empty()) {
      EXPECT_FALSE(fs::exists(path(output))) << output;
      for (const auto& entry : fs::directory_iterator(dir_))
        EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
    }
  }
  fs::path dir_;
};

}  // namespace

// The README's first command ends in `mppi-jump compare`; the block it shows is that command's
// output, byte for byte (the numbers do not depend on the machine: SLEEF, -ffp-contract=off,
// and the optimized kernels are bit-identical to reference/).
TEST_F(Cli, TheReadmesMainJobPrintsTheBlockTheReadmeShows) {
  std::ifstream in(std::filesystem::path(MPPI_JUMP_SOURCE_DIR) / "README.md");
  ASSERT_TRUE(in) << "README.md";
  // The README's fenced blocks in order: the first holds the two commands, the second the output.
  std::vector<std::string> blocks;
  bool inside = false;
  for (std::string line; blocks.size() < 3 && std::getline(in, line);) {
    if (line.rfind("```", 0) == 0) {
      if (!inside) blocks.emplace_back();
      inside = !inside;
    } else if (inside) {
      blocks.back() += line + "\n";
    }
  }
  ASSERT_GE(blocks.size(), 2u);
  ASSERT_NE(blocks[0].find("./build/app/mppi-jump compare\n"), std::string::npos) << blocks[0];
  const Result r = run("compare");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output, blocks[1]);
}

TEST_F(Cli, HelpOnEveryCommand) {
  for (const std::string command : {"", "run ", "compare ", "simulate ", "sample ", "update "}) {
    const Result r = run(command + "--help");
    EXPECT_EQ(r.status, 0) << command;
    EXPECT_NE(r.output.find("--"), std::string::npos);
  }
  const Result none = run("");
  EXPECT_NE(none.status, 0);
}

TEST_F(Cli, VersionNamesTheBuildAndTheMachine) {
  const Result r = run("--version");
  EXPECT_EQ(r.status, 0) << r.output;
  for (const char* part : {"mppi-jump 0.", "commit", "g++", "-ffp-contract=off", "kernels"})
    EXPECT_NE(r.output.find(part), std::string::npos) << part << " in " << r.output;
}

TEST_F(Cli, ReproduceRefusesBadArgumentsBeforeAnyWork) {
  write("bad.json", "{\"name\": \"table1\",");
  write("a_file", "x");
  write("unknown.json", "{\"name\": \"x\", \"colour\": 1}");
  expect_rejected("reproduce table3 --out " + path("o1"), "target");
  expect_rejected("reproduce table1 --shard 3/2 --out " + path("o2"), "shard");
  expect_rejected("reproduce table1 --shard 1of2 --out " + path("o3"), "shard");
  expect_rejected("reproduce table1 --trials -1 --out " + path("o4"), "trials");
  expect_rejected("reproduce merge --out " + path("o5"), "from");
  expect_rejected("reproduce merge --out " + path("o6") + " --from " + path("nowhere"), "from");
  expect_rejected("reproduce table1 --experiment " + path("missing.json") + " --out " + path("o7"), "experiment");
  expect_rejected("reproduce table1 --experiment " + path("bad.json") + " --out " + path("o8"), "experiment");
  expect_rejected("reproduce table1 --experiment " + path("unknown.json") + " --out " + path("o9"), "experiment.colour");
  expect_rejected("reproduce table1 --experiment " + dir_.string() + " --out " + path("o10"), "directory");
  expect_rejected("reproduce table1 table2 --experiment " + path("bad.json") + " --out " + path("o11"), "experiment");
  expect_rejected("reproduce table1 --out " + path("a_file") + "/sub", "out");
  expect_rejected("reproduce figures --out " + path("o12"), "figures");
  for (const char* o : {"o1", "o2", "o3", "o4", "o5", "o6", "o7", "o8", "o9", "o10", "o11"})
    EXPECT_FALSE(fs::exists(path(std::string(o)) + "/table1/trials.jsonl")) << o;
}

TEST_F(Cli, UnwritableOutputsAreRefusedBeforeAnyWork) {
  // If the check came after the episode, the checkpoint (written every step) would exist.
  expect_rejected("run --steps 20 --checkpoint " + path("cp.json") + " --checkpoint-every 1 --trajectory " +
                      path("missing/x.csv"), "trajectory", "cp.json");
  expect_rejected("run --steps 20 --trajectory " + dir_.string(), "directory");
  expect_rejected("compare --steps 20 --results " + path("missing/r.json"), "results");
  expect_rejected("update --samples 8 --horizon 4 --trace " + path("t.json") + " --output " + path("missing/u.csv"),
                  "output", "t.json");
  expect_rejected("sample --samples 2 --horizon 3 --output " + path("missing/s.csv"), "output");
  write("u.csv", "u0\n1\n2\n");
  expect_rejected("simulate --controls " + path("u.csv") + " --output " + path("missing/sim.csv"), "output");
}

TEST_F(Cli, RejectsBadNumbersNamingTheField) {
  const std::string out = path("t.csv");
  expect_rejected("run --system pendulum --trajectory " + out, "system", "t.csv");
  expect_rejected("run --samples 0 --trajectory " + out, "samples", "t.csv");
  expect_rejected("run --samples -3", "samples");
  expect_rejected("run --samples 2.5", "samples");
  expect_rejected("run --horizon 0", "horizon");
  expect_rejected("run --lambda -1", "lambda");
  expect_rejected("run --lambda nan", "lambda");
  expect_rejected("run --lambda inf", "lambda");
  expect_rejected("run --dt 0", "dt");
  expect_rejected("run --exploration 0", "exploration");
  expect_rejected("run --nu -0.1", "nu");
  expect_rejected("run --nu 50 --dt 0.02 --trajectory " + out, "nu", "t.csv");  // ν·Δt = 1
  expect_rejected("run --sigma-d -0.5", "sigma_d");
  expect_rejected("run --sigma-d 0", "sigma_d");
  expect_rejected("run --sigma-d 1,2", "sigma_d");  // cart pole: p = 1
  expect_rejected("run --sigma-j abc", "sigma_j");
  expect_rejected("run --sigma-j -1", "sigma_j");
  expect_rejected("run --steps 0", "steps");
  expect_rejected("run --controller newest", "controller");
  expect_rejected("run --law gd", "law");
  expect_rejected("run --jump-scaling none", "jump_scaling");
  expect_rejected("run --importance-noise gaussian", "importance_noise");
  expect_rejected("run --seed -1", "seed");
  expect_rejected("run --alpha 0", "alpha");
  expect_rejected("run --initial-state 1,2,3", "initial_state");
  expect_rejected("compare --trials 0", "trials");
  expect_rejected("run --unknown-flag 3", "unknown-flag");
}

TEST_F(Cli, RejectsBadConfigFiles) {
  const std::string out = path("t.csv");
  expect_rejected("run --config " + path("missing.json"), "config");
  write("bad.json", "{ \"samples\": 10, ");
  expect_rejected("run --config " + path("bad.json") + " --trajectory " + out, "config", "t.csv");
  write("list.json", "[1, 2]");
  expect_rejected("run --config " + path("list.json"), "config");
  write("unknown.json", "{\"sampels\": 10}");
  expect_rejected("run --config " + path("unknown.json"), "sampels");
  write("type.json", "{\"samples\": \"many\"}");
  expect_rejected("run --config " + path("type.json"), "samples");
  // Quadrotor Σ_J: a non-symmetric and an indefinite 4x4 matrix, and the wrong size.
  write("asym.json", "{\"system\": \"quadrotor\", \"sigma_j\": [[1,0.5,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}");
  expect_rejected("run --config " + path("asym.json"), "sigma_j");
  write("indef.json", "{\"system\": \"quadrotor\", \"sigma_d\": [[1,2,0,0],[2,1,0,0],[0,0,1,0],[0,0,0,1]]}");
  expect_rejected("run --config " + path("indef.json"), "sigma_d");
  write("size.json", "{\"system\": \"quadrotor\", \"sigma_d\": [[1,0],[0,1]]}");
  expect_rejected("run --config " + path("size.json"), "sigma_d");
}

TEST_F(Cli, FlagsWinOverTheConfigFile) {
  write("c.json", "{\"samples\": 0}");
  // The file alone is invalid; the flag replaces the value. A tiny, fast episode.
  const Result r = run("run --config " + path("c.json") + " --samples 4 --horizon 5 --steps 2 --json");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("\"samples\": 4"), std::string::npos) << r.output;
}

TEST_F(Cli, RejectsBadControlFiles) {
  const std::string out = "traj.csv";
  expect_rejected("simulate --controls " + path("none.csv") + " --output " + path(out), "controls", out);
  write("two.csv", "u0,u1\n1,2\n");
  expect_rejected("simulate --controls " + path("two.csv") + " --output " + path(out), "columns", out);
  write("text.csv", "u0\n1\nabc\n");
  expect_rejected("simulate --controls " + path("text.csv") + " --output " + path(out), "abc", out);
  write("suffix.csv", "u0\n1\n1.5x\n");
  expect_rejected("simulate --controls " + path("suffix.csv") + " --output " + path(out), "1.5x", out);
  write("ragged.csv", "u0\n1\n2,3\n");
  expect_rejected("simulate --controls " + path("ragged.csv") + " --output " + path(out), "columns", out);
  write("ok.csv", "u0\n1\n2\n");
  expect_rejected("simulate --controls " + path("ok.csv") + " --noise maybe --output " + path(out), "noise", out);
  expect_rejected("update --controls " + path("ok.csv") + " --horizon 5 --samples 3", "controls");
  expect_rejected("run --trajectory /nonexistent-dir/t.csv --samples 2 --horizon 3 --steps 1", "trajectory");
}

// Issue 11: every CSV output opens with "# mppi-jump provenance {json}".
void expect_provenance_line(const std::string& line, const std::string& implementation, unsigned long long seed) {
  const std::string prefix = "# mppi-jump provenance ";
  ASSERT_EQ(line.rfind(prefix, 0), 0u) << line;
  const nlohmann::json p = nlohmann::json::parse(line.substr(prefix.size()));
  EXPECT_EQ(p.at("program"), "mppi-jump");
  EXPECT_EQ(p.at("version"), MPPI_JUMP_TEST_VERSION);
  for (const char* key : {"commit", "compiler", "flags", "cpu", "instruction_set", "vector_lanes", "threads"})
    EXPECT_TRUE(p.contains(key)) << key;
  EXPECT_EQ(p.at("implementation"), implementation);
  EXPECT_EQ(p.at("seed"), seed);
}

void expect_provenance(const nlohmann::json& j, const std::string& implementation, unsigned long long seed,
                       const std::string& where) {
  ASSERT_TRUE(j.is_object() && j.contains("provenance")) << where << " has no provenance";
  expect_provenance_line("# mppi-jump provenance " + j["provenance"].dump(), implementation, seed);
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// Issue 11: every JSON output names the version, commit, compiler, flags, CPU, kernels,
// threads, implementation and seed that made it.
TEST_F(Cli, JsonOutputsCarryProvenance) {
  const std::string small = " --samples 4 --horizon 5 --steps 3 --seed 42";
  Result r = run("run --json" + small + " --checkpoint " + path("cp.json"));
  ASSERT_EQ(r.status, 0) << r.output;
  expect_provenance(nlohmann::json::parse(r.output), "optimized", 42, "run --json");
  expect_provenance(read_json(path("cp.json")), "optimized", 42, "run --checkpoint");
  r = run("compare --json --implementation reference" + small + " --results " + path("res.json"));
  ASSERT_EQ(r.status, 0) << r.output;
  expect_provenance(nlohmann::json::parse(r.output), "reference", 42, "compare --json");
  expect_provenance(read_json(path("res.json")), "reference", 42, "compare --results");
  ASSERT_EQ(run("update" + small + " --trace " + path("t.json") + " --output " + path("u.csv")).status, 0);
  expect_provenance(read_json(path("t.json")), "optimized", 42, "update --trace");
  std::ifstream u(path("u.csv"));
  std::string line;
  std::getline(u, line);
  expect_provenance_line(line, "optimized", 42);
  // The controls it wrote read back as --controls (the provenance line is a comment).
  r = run("update" + small + " --controls " + path("u.csv"));
  EXPECT_EQ(r.status, 0) << r.output;
}

TEST_F(Cli, WritesEveryOutputItPromises) {
  write("u.csv", "u0\n1\n-1\n0.5\n");
  Result r = run("simulate --controls " + path("u.csv") + " --noise off --output " + path("sim.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream sim(path("sim.csv"));
  std::string header;
  std::getline(sim, header);
  expect_provenance_line(header, "reference", 1);
  std::getline(sim, header);
  EXPECT_EQ(header, "t,x,x_dot,theta,theta_dot,u0,eps0,jump,mark0");
  r = run("sample --samples 3 --horizon 4 --nu 10 --output " + path("noise.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  int lines = 0;
  std::ifstream noise(path("noise.csv"));
  for (std::string line; std::getline(noise, line);) ++lines;
  EXPECT_EQ(lines, 2 + 3 * 4);  // provenance, header, rows
  r = run("update --samples 5 --horizon 6 --trace " + path("trace.json") + " --output " + path("u_new.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(path("trace.json")));
  EXPECT_TRUE(fs::exists(path("u_new.csv")));
  r = run("run --samples 4 --horizon 5 --steps 3 --trajectory " + path("run.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(path("run.csv")));
}

TEST_F(Cli, CompareResumesFromItsResultsFile) {
  const std::string results = path("results.json");
  const std::string args = "compare --samples 4 --horizon 5 --steps 3 --trials 2 --json --results " + results;
  Result first = run(args);
  ASSERT_EQ(first.status, 0) << first.output;
  const auto written = fs::last_write_time(results);
  Result again = run(args);  // everything finished: nothing rerun, same answer
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(fs::last_write_time(results), written);
  EXPECT_EQ(first.output, again.output);
  expect_rejected("compare --samples 5 --horizon 5 --steps 3 --trials 2 --results " + results, "results");
}

TEST_F(Cli, RunResumesFromItsCheckpointBitIdentically) {
  const std::string settings = "run --samples 100 --horizon 20 --steps 300 --json";
  const Result whole = run(settings);
  ASSERT_EQ(whole.status, 0) << whole.output;
  // Start, wait for the first checkpoint, and kill the run mid-episode.
  const std::string ck = path("ck.json");
  const std::string script = "sh -c '" + std::string(MPPI_JUMP_BINARY) + " " + settings +
                             " --checkpoint " + ck + " --checkpoint-every 1 > /dev/null 2>&1 & pid=$!; "
                             "while [ ! -f " + ck + " ]; do sleep 0.005; done; kill -9 $pid; wait $pid'";
  (void)std::system(script.c_str());
  std::ifstream in(ck);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("\"next_step\":");
  ASSERT_NE(at, std::string::npos) << text.substr(0, 200);
  const int next_step = std::stoi(text.substr(at + 12));
  EXPECT_LT(next_step, 300) << "the run finished before it could be interrupted";
  const Result resumed = run(settings + " --checkpoint " + ck);
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_EQ(resumed.output, whole.output);
  // A checkpoint of other settings is refused, naming it.
  expect_rejected("run --samples 101 --horizon 20 --steps 300 --checkpoint " + ck, "checkpoint");
  write("bad_ck.json", "{\"settings\": 3}");
  expect_rejected(settings + " --checkpoint " + path("bad_ck.json"), "checkpoint");
  expect_rejected(settings + " --checkpoint-every 0", "checkpoint_every");
}

TEST_F(Cli, SampleWritesTheTrueSystemsStreamsThatRunUses) {
  const std::string common = " --nu 10 --steps 40 --seed 3";
  ASSERT_EQ(run("run --samples 8 --horizon 5" + common + " --trajectory " + path("run.csv")).status, 0);
  ASSERT_EQ(run("sample --stream true" + common + " --output " + path("true.csv")).status, 0);
  std::ifstream a(path("run.csv")), b(path("true.csv"));
  std::string line_a, line_b;
  std::getline(a, line_a);  // # mppi-jump provenance {...}
  std::getline(b, line_b);
  expect_provenance_line(line_a, "optimized", 3);
  expect_provenance_line(line_b, "reference", 3);
  std::getline(a, line_a);  // t,x,x_dot,theta,theta_dot,u0,eps0,jump,mark0
  std::getline(b, line_b);  // sample,step,eps0,jump,mark0
  int rows = 0, jumps = 0;
  while (std::getline(b, line_b) && std::getline(a, line_a)) {
    expect_same_noise(line_a, line_b, rows);
    jumps += static_cast<int>(csv_field(line_b, 3));
    ++rows;
  }
  EXPECT_EQ(rows, 40);
  EXPECT_GT(jumps, 0);
  expect_rejected("sample --stream world --output " + path("x.csv"), "stream", "x.csv");
}

// Issue 10: a directory where a file is expected, and requests whose memory cannot be had, are
// refused up front with exit 2 and the field named (before: an uncaught std::ios_failure, exit
// 134, and std::bad_alloc).
TEST_F(Cli, RejectsDirectoriesAndRequestsTooLargeForMemory) {
  const std::string d = dir_.string();
  expect_rejected("run --steps 2 --config " + d, "config");
  expect_rejected("run --steps 2 --checkpoint " + d, "checkpoint");
  expect_rejected("compare --steps 2 --results " + d, "results");
  expect_rejected("simulate --controls " + d + " --output " + path("x.csv"), "controls file", "x.csv");
  expect_rejected("update --controls " + d + " --trace " + path("t.json"), "controls file", "t.json");
  const Result huge = run("update --samples 2000000000 --horizon 2000000000 --trace " + path("t.json"));
  EXPECT_EQ(huge.status, 2) << huge.output;
  EXPECT_NE(huge.output.find("GiB"), std::string::npos) << huge.output;  // says what it would need
  EXPECT_FALSE(fs::exists(path("t.json")));
  expect_rejected("run --samples 100000000 --horizon 1000", "samples");
  // The bound is a setting: a small one refuses a small request; a bad one is named.
  const auto with_limit = [&](const std::string& limit) {
    const std::string command = "MPPI_JUMP_MEMORY_LIMIT_GIB=" + limit + " " + std::string(MPPI_JUMP_BINARY) +
                                " update --samples 1000 --horizon 100 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    std::string output;
    std::array<char, 512> buffer{};
    while (pipe && fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
    const int raw = pipe ? pclose(pipe) : -1;
    return Result{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, output};
  };
  const Result small = with_limit("0.0001");
  EXPECT_EQ(small.status, 2) << small.output;
  EXPECT_NE(small.output.find("samples"), std::string::npos) << small.output;
  const Result bad = with_limit("lots");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("MPPI_JUMP_MEMORY_LIMIT_GIB"), std::string::npos) << bad.output;
  EXPECT_EQ(with_limit("16").status, 0);
}

// Issue 10: kill -9 at five points of a resumable run and of a resumable compare; each rerun
// ends with output byte-identical to an uninterrupted run, and the file it resumed from was
// always a complete JSON document (atomic writes). The kill points are 0–40 ms after the first
// save; at least three of the five must really interrupt the work (else the machine was too
// fast for the test, which fails rather than pass without testing).
TEST_F(Cli, KilledRunsAndComparesResumeToTheSameOutput) {
  struct Case {
    std::string command, file_flag, progress_key;
    int total;
  };
  const std::vector<Case> cases = {
      {"run --samples 300 --horizon 20 --steps 200 --json --checkpoint-every 1", "--checkpoint", "\"next_step\":", 200},
      // A finished (trial, controller) pair is one "trial" entry: 2 per trial.
      {"compare --samples 300 --horizon 20 --steps 100 --trials 12 --json", "--results", "\"trial\":", 24},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.command);
    const Result whole = run(c.command);
    ASSERT_EQ(whole.status, 0) << whole.output;
    int interrupted = 0;
    for (int k = 0; k < 5; ++k) {
      const std::string file = path(c.file_flag.substr(2) + "_" + std::to_string(k) + ".json");
      const std::string delay = "0.0" + std::to_string(1 + 2 * k);  // 0.01 ... 0.09 s (k = 0..4)
      const std::string script = "sh -c '" + std::string(MPPI_JUMP_BINARY) + " " + c.command + " " + c.file_flag +
                                 " " + file + " > /dev/null 2>&1 & pid=$!; while [ ! -f " + file +
                                 " ]; do sleep 0.002; done; sleep " + delay + "; kill -9 $pid 2>/dev/null; wait $pid'";
      (void)std::system(script.c_str());
      std::ifstream in(file);
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      ASSERT_FALSE(text.empty());
      EXPECT_EQ(text.back(), '\n') << "a half-written file: " << text.substr(text.size() > 80 ? text.size() - 80 : 0);
      // Progress saved: the last step of the checkpoint, or the number of finished trials.
      int progress = 0;
      if (c.file_flag == "--checkpoint") {
        const auto at = text.find(c.progress_key);
        ASSERT_NE(at, std::string::npos);
        progress = std::stoi(text.substr(at + c.progress_key.size()));
      } else {
        for (auto at = text.find(c.progress_key); at != std::string::npos; at = text.find(c.progress_key, at + 1))
          ++progress;
      }
      if (progress < c.total) ++interrupted;
      const Result resumed = run(c.command + " " + c.file_flag + " " + file);
      ASSERT_EQ(resumed.status, 0) << resumed.output;
      EXPECT_EQ(resumed.output, whole.output) << "kill point " << k << ", progress " << progress;
    }
    EXPECT_GE(interrupted, 3) << "the work finished before it could be killed";
  }
}

// Issue 10: a checkpoint or results file holding a non-finite number (an episode whose running
// cost overflowed, λ = 1e308) is read back: before, nlohmann wrote null, and the rerun was refused
// ("checkpoint is malformed", exit 2) or failed as an internal error (compare, exit 1).
TEST_F(Cli, ResumesFilesThatHoldNonFiniteNumbers) {
  const std::string settings = "--samples 4 --horizon 3 --steps 4 --lambda 1e308";
  const Result first = run("run " + settings + " --checkpoint " + path("ck.json") + " --checkpoint-every 1");
  ASSERT_EQ(first.status, 1) << first.output;  // aborted: no sampled cost is finite
  std::ifstream in(path("ck.json"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"running_cost\":\"inf\""), std::string::npos) << text.substr(0, 300);
  const Result again = run("run " + settings + " --checkpoint " + path("ck.json"));
  EXPECT_EQ(again.status, 1) << again.output;
  EXPECT_EQ(again.output, first.output);

  const Result whole = run("compare " + settings + " --trials 2");
  ASSERT_EQ(run("compare " + settings + " --trials 1 --results " + path("r.json")).status, 1);
  const Result resumed = run("compare " + settings + " --trials 2 --results " + path("r.json"));
  EXPECT_EQ(resumed.status, 1) << resumed.output;
  EXPECT_EQ(resumed.output, whole.output);
}

// From the fuzzing work (issue 10): integers read from files, tampered checkpoints and results.
TEST_F(Cli, ConfigFileIntegersMustBeIntegersInRange) {
  const auto rejected = [&](const std::string& name, const std::string& json, const std::string& field) {
    write(name, json);
    expect_rejected("sample --samples 2 --horizon 3 --config " + path(name) + " --output " + path("s.csv"), field,
                    "s.csv");
  };
  rejected("wrap.json", "{\"horizon\": 4294967297}", "horizon");
  rejected("fraction.json", "{\"horizon\": 2.5}", "horizon");
  rejected("huge.json", "{\"horizon\": 1e300}", "horizon");
  rejected("negative_seed.json", "{\"seed\": -1}", "seed");
  rejected("fraction_seed.json", "{\"seed\": 0.5}", "seed");
  rejected("big_seed.json", "{\"seed\": 1e30}", "seed");
  // Integers written as JSON integers work, up to the seed's 2^64 - 1 (3.0 is refused: a
  // number with a fraction part or an exponent is not an integer in a settings file).
  write("ok.json", "{\"horizon\": 3, \"seed\": 18446744073709551615, \"steps\": 10}");
  const Result ok = run("sample --samples 2 --config " + path("ok.json") + " --output " + path("s.csv"));
  EXPECT_EQ(ok.status, 0) << ok.output;
}

// Issue 10 (found reading app/ while writing fuzz/fuzz_checkpoint and fuzz_results): a
// checkpoint or results file of the right settings but with a wrong value is refused naming
// it (exit 2). Before: a jump flag 7 was read as 1 and resumed (a fractional or huge next_step
// was refused only by the episode's later fit check), and a results record without "success"
// or a "trials" that is not a list ended in an internal error (exit 1) or undefined behaviour
// (nlohmann's const operator[] of a missing key).
TEST_F(Cli, TamperedCheckpointsAndResultsAreRefusedNamingTheFile) {
  const std::string ck = path("ck.json");
  const std::string run_args = "run --samples 4 --horizon 5 --steps 4 --checkpoint-every 2 --checkpoint ";
  ASSERT_EQ(run(run_args + ck).status, 0);
  std::ifstream in(ck);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? t : t.replace(at, from.size(), to);
  };
  write("step.json", replaced("\"next_step\":4", "\"next_step\":1.5"));
  expect_rejected(run_args + path("step.json"), "checkpoint");
  write("huge.json", replaced("\"next_step\":4", "\"next_step\":1e300"));
  expect_rejected(run_args + path("huge.json"), "checkpoint");
  write("jump.json", [&] {  // keep the length: replace the first flag
    std::string t = text;
    const auto at = t.find("\"true_jumps\":[") + 14;
    return t.replace(at, 1, "7");
  }());
  expect_rejected(run_args + path("jump.json"), "checkpoint");

  const std::string results = path("r.json");
  const std::string compare_args = "compare --samples 4 --horizon 5 --steps 2 --results ";
  ASSERT_EQ(run(compare_args + results).status, 0);
  std::ifstream rin(results);
  const std::string rtext((std::istreambuf_iterator<char>(rin)), std::istreambuf_iterator<char>());
  const auto settings_end = rtext.find("\"trials\":");
  ASSERT_NE(settings_end, std::string::npos) << rtext;
  const std::string head = rtext.substr(0, settings_end);  // `{"settings": {...},`
  write("number.json", head + "\"trials\": 5}");
  expect_rejected(compare_args + path("number.json"), "results");
  write("missing.json", head + "\"trials\": [{\"trial\": 0, \"controller\": \"new\"}, "
                               "{\"trial\": 0, \"controller\": \"old\"}]}");
  expect_rejected(compare_args + path("missing.json"), "results");
  write("types.json", head + "\"trials\": [{\"trial\": 0, \"controller\": \"new\", \"success\": 1, "
                             "\"running_cost\": 1, \"outcome\": \"x\"}]}");
  expect_rejected(compare_args + path("types.json"), "results");
}

// What `compare` prints is the statistics of the episodes it holds, for the right controller:
// a results file written with chosen outcomes and costs (10 trials; new succeeds in 8, old in 4;
// only new in trials 0–4, only old in trial 8) makes compare compute everything from the file.
// Expected values are the published ones (Wilson 95 % for 8/10 and 4/10; exact McNemar with
// 5 against 1 discordant pairs: 2·(1 + 6)/2⁶), not the program's functions.
TEST_F(Cli, CompareStatisticsAreThoseOfItsEpisodes) {
  const std::string flags = "compare --samples 4 --horizon 5 --steps 2 --results ";
  ASSERT_EQ(run(flags + path("seed.json") + " --trials 1").status, 0);
  std::ifstream in(path("seed.json"));
  nlohmann::json file = nlohmann::json::parse(in);
  const int new_success[10] = {1, 1, 1, 1, 1, 1, 1, 0, 0, 1};
  const int old_success[10] = {0, 0, 0, 0, 0, 1, 1, 0, 1, 1};
  file["trials"] = nlohmann::json::array();
  double mean_new = 0, mean_old = 0;
  for (int t = 0; t < 10; ++t) {
    for (const char* controller : {"old", "new"}) {  // stored old first: the order must not matter
      const bool is_new = std::string(controller) == "new";
      const double cost = is_new ? t + 0.5 : 10.0 * t + 0.25;
      (is_new ? mean_new : mean_old) += cost / 10;
      file["trials"].push_back({{"trial", t}, {"controller", controller},
                                {"success", bool(is_new ? new_success[t] : old_success[t])},
                                {"outcome", "planted"}, {"running_cost", cost},
                                {"min_effective_sample_size", 1.0}, {"median_effective_sample_size", 2.0}});
    }
  }
  write("planted.json", file.dump());
  const Result r = run(flags + path("planted.json") + " --trials 10 --json");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json out = nlohmann::json::parse(r.output);
  EXPECT_EQ(out["trials"], 10);
  EXPECT_EQ(out["new"]["successes"], 8);
  EXPECT_EQ(out["old"]["successes"], 4);
  EXPECT_EQ(out["only_new_succeeded"], 5);
  EXPECT_EQ(out["only_old_succeeded"], 1);
  EXPECT_DOUBLE_EQ(out["mcnemar_exact_p"].get<double>(), 0.21875);
  EXPECT_NEAR(out["new"]["wilson95"][0].get<double>(), 0.49016, 5e-6);
  EXPECT_NEAR(out["new"]["wilson95"][1].get<double>(), 0.94332, 5e-6);
  EXPECT_NEAR(out["old"]["wilson95"][0].get<double>(), 0.16818, 5e-6);
  EXPECT_NEAR(out["old"]["wilson95"][1].get<double>(), 0.68733, 5e-6);
  EXPECT_NEAR(out["new"]["mean_running_cost"].get<double>(), 5.0, 1e-12);
  EXPECT_NEAR(out["old"]["mean_running_cost"].get<double>(), 45.25, 1e-12);
  EXPECT_NEAR(mean_new, 5.0, 1e-12);
  EXPECT_NEAR(mean_old, 45.25, 1e-12);
  // The printed table says the same.
  const Result text = run(flags + path("planted.json") + " --trials 10");
  ASSERT_EQ(text.status, 0) << text.output;
  EXPECT_NE(text.output.find("  8/10         [0.49, 0.94]       5\n"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("  4/10         [0.17, 0.69]       45.25\n"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("only new 5, only old 1; exact McNemar p = 0.219"), std::string::npos) << text.output;
  // The first five trials only: 5 discordant pairs all for new, p = 2/2⁵ = 0.0625; old 0/5.
  const nlohmann::json five = nlohmann::json::parse(run(flags + path("planted.json") + " --trials 5 --json").output);
  EXPECT_EQ(five["only_new_succeeded"], 5);
  EXPECT_EQ(five["only_old_succeeded"], 0);
  EXPECT_DOUBLE_EQ(five["mcnemar_exact_p"].get<double>(), 0.0625);
  EXPECT_EQ(five["old"]["wilson95"][0].get<double>(), 0.0);
  EXPECT_NEAR(five["old"]["wilson95"][1].get<double>(), 0.43448, 5e-6);
}

// Every trial of `compare` faces its own disturbances and samples, and trial 0 is `run`'s
// episode (trial 0 uses the seed as given): a compare that ran every trial as trial 0 would
// print one episode K times. Both controllers are checked, and new against old per trial.
TEST_F(Cli, CompareRunsEachTrialOnItsOwnNoise) {
  const std::string flags = " --samples 8 --horizon 6 --steps 12 --nu 5 --seed 77 --json";
  const Result r = run("compare --trials 3" + flags);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json out = nlohmann::json::parse(r.output);
  std::map<std::pair<int, std::string>, nlohmann::json> episode;
  for (const auto& e : out["episodes"]) episode[{e["trial"].get<int>(), e["controller"].get<std::string>()}] = e;
  ASSERT_EQ(episode.size(), 6u);
  const auto of = [&](int trial, const std::string& controller) -> const nlohmann::json& {
    return episode.at(std::make_pair(trial, controller));
  };
  for (const std::string controller : {"new", "old"}) {
    SCOPED_TRACE(controller);
    const nlohmann::json single = nlohmann::json::parse(run("run --controller " + controller + flags).output);
    EXPECT_EQ(of(0, controller)["final_state"], single["final_state"]);
    EXPECT_EQ(of(0, controller)["running_cost"], single["running_cost"]);
    for (int a = 0; a < 3; ++a)
      for (int b = a + 1; b < 3; ++b) EXPECT_NE(of(a, controller)["final_state"], of(b, controller)["final_state"]);
  }
  for (int t = 0; t < 3; ++t) EXPECT_NE(of(t, "new")["final_state"], of(t, "old")["final_state"]);
}

// `update` end to end, recomputed from its own trace with the laws written here: the sg law
// (Eq. 49) moves U by αᵏ Σ w δu with αᵏ = α₀/(1 + k/k₀)^γ at the --iteration k and weights
// from S; the is law (Eq. 36) by Σ w δu with weights from S̃; both clamped to |F| ≤ 5. The
// configured initial state is the one used; the old controller's samples never jump, the new
// one's do (ν Δt = 0.2 per step).
TEST_F(Cli, UpdateIsTheLawRecomputedFromItsTrace) {
  for (const std::string law : {"sg", "is"})
    for (const std::string controller : {"old", "new"}) {
      SCOPED_TRACE(law + " " + controller);
      const std::string trace = path("trace-" + law + controller + ".json");
      const Result r = run("update --law " + law + " --controller " + controller +
                           " --samples 16 --horizon 5 --lambda 1.5 --nu 10 --iteration 6 --alpha 0.8 --alpha-decay 0.5"
                           " --alpha-offset 2 --initial-state 0.1,0.2,0.3,0.4 --trace " + trace);
      ASSERT_EQ(r.status, 0) << r.output;
      std::ifstream in(trace);
      const nlohmann::json t = nlohmann::json::parse(in);
      EXPECT_EQ(t["initial_state"], nlohmann::json({0.1, 0.2, 0.3, 0.4}));
      const double alpha = law == "sg" ? 0.8 / std::sqrt(1.0 + 6.0 / 2.0) : 1.0;  // 0.4 for sg
      const auto& samples = t["samples"];
      ASSERT_EQ(samples.size(), 16u);
      const char* cost = law == "sg" ? "state_cost" : "importance_cost";
      double min_cost = INFINITY;
      for (const auto& s : samples) min_cost = std::min(min_cost, s[cost].get<double>());
      std::vector<double> w;
      double sum = 0;
      int jumps = 0;
      for (const auto& s : samples) {
        w.push_back(std::exp(-(s[cost].get<double>() - min_cost) / 1.5));
        sum += w.back();
        for (int j : s["jumps"]) jumps += j;
      }
      for (std::size_t m = 0; m < w.size(); ++m) EXPECT_NEAR(samples[m]["weight"].get<double>(), w[m] / sum, 1e-12);
      if (controller == "old") EXPECT_EQ(jumps, 0); else EXPECT_GT(jumps, 0);
      for (int j = 0; j < 5; ++j) {
        double step = 0;
        for (std::size_t m = 0; m < w.size(); ++m) step += w[m] / sum * samples[m]["perturbation"][j][0].get<double>();
        const double expected = std::clamp(t["controls_before"][j][0].get<double>() + alpha * step, -5.0, 5.0);
        EXPECT_NEAR(t["controls_after"][j][0].get<double>(), expected, 1e-12) << "step " << j;
      }
    }
}

// `simulate` steps the true system with the same streams as `run` and `sample --stream true`
// (key: trial 0, sample 0, step t): its noise columns equal sample's, row for row.
TEST_F(Cli, SimulateUsesTheTrueSystemsStreams) {
  const std::string common = " --nu 10 --seed 5 --sigma-j 3";  // simulate: one step per row
  std::string controls = "u0\n";
  for (int t = 0; t < 30; ++t) controls += std::to_string(0.1 * (t % 7) - 0.3) + "\n";
  write("controls.csv", controls);
  ASSERT_EQ(run("simulate --controls " + path("controls.csv") + common + " --output " + path("sim.csv")).status, 0);
  ASSERT_EQ(run("sample --stream true --steps 30" + common + " --output " + path("true.csv")).status, 0);
  std::ifstream a(path("sim.csv")), b(path("true.csv"));
  std::string line_a, line_b;
  for (int header = 0; header < 2; ++header) std::getline(a, line_a), std::getline(b, line_b);
  int rows = 0, jumps = 0;
  while (std::getline(b, line_b) && std::getline(a, line_a)) {
    EXPECT_NEAR(csv_field(line_a, 5), 0.1 * (rows % 7) - 0.3, 1e-9) << rows;  // the control applied
    expect_same_noise(line_a, line_b, rows);
    jumps += static_cast<int>(csv_field(line_b, 3));
    ++rows;
  }
  EXPECT_EQ(rows, 30);
  EXPECT_GT(jumps, 0);
}

// `iterations` reaches the loop, from a flag and from a config file: the checkpoint of a 4-step
// episode records one effective sample size per iteration, 4 × 3.
TEST_F(Cli, RunDoesTheConfiguredIterationsPerStep) {
  write("three.json", "{\"iterations\": 3, \"samples\": 6, \"horizon\": 4, \"steps\": 4}");
  for (const std::string how : {std::string("--samples 6 --horizon 4 --steps 4 --iterations 3"), "--config " + path("three.json")}) {
    SCOPED_TRACE(how);
    const std::string ck = path("ck.json");
    fs::remove(ck);
    const Result r = run("run " + how + " --checkpoint " + ck);
    ASSERT_EQ(r.status, 0) << r.output;
    std::ifstream in(ck);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j["effective_sample_sizes"].size(), 12u);
    EXPECT_EQ(j["next_step"], 4);
  }
}

// `importance_noise` reaches the sampler, end to end (errata E13). The two modes draw the same ε
// and marks (same keys); the trace's noise is what q̃ and δu use: ε under "brownian", η = ε +
// mark under "combined" (Algorithm 1; cart pole: J = 1, marks × √Δt / √Δt). So the two traces'
// noise differ by exactly the mark at the steps where a jump was sampled, and nowhere else; δu
// is that noise / √Δt times one constant in both.
TEST_F(Cli, UpdateKeepsTheMarksOutOfTheLikelihoodWithBrownianImportanceNoise) {
  std::map<std::string, nlohmann::json> trace;
  for (const std::string mode : {"brownian", "combined"}) {
    const std::string file = path("trace-" + mode + ".json");
    const Result r = run("update --controller new --importance-noise " + mode +
                         " --samples 20 --horizon 6 --nu 10 --sigma-j 4 --trace " + file);
    ASSERT_EQ(r.status, 0) << r.output;
    std::ifstream in(file);
    trace[mode] = nlohmann::json::parse(in);
  }
  const auto& brownian = trace["brownian"]["samples"];
  const auto& combined = trace["combined"]["samples"];
  const double ratio = brownian[0]["perturbation"][0][0].get<double>() / brownian[0]["noise"][0][0].get<double>();
  int jumps = 0;
  for (std::size_t m = 0; m < brownian.size(); ++m)
    for (int j = 0; j < 6; ++j) {
      const double eps = brownian[m]["noise"][j][0].get<double>(), eta = combined[m]["noise"][j][0].get<double>();
      const double mark = brownian[m]["marks"][j][0].get<double>();
      ASSERT_EQ(brownian[m]["jumps"][j], combined[m]["jumps"][j]);
      jumps += brownian[m]["jumps"][j].get<int>();
      EXPECT_NEAR(eta - eps, mark, 1e-9 * (1 + std::abs(mark))) << "sample " << m << " step " << j;
      EXPECT_NEAR(brownian[m]["perturbation"][j][0].get<double>(), ratio * eps, 1e-9 * (1 + std::abs(ratio * eps)));
      EXPECT_NEAR(combined[m]["perturbation"][j][0].get<double>(), ratio * eta, 1e-9 * (1 + std::abs(ratio * eta)));
    }
  EXPECT_GT(jumps, 5);  // the marks matter in this case
}
