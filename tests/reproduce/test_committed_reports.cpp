// The committed reproductions (docs/reproduction/) regenerated from their committed records by
// this build (the defaults keep every output): a change of what the engine writes by default (a
// setting written that was not, a rule read another way) fails here.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "mppi_jump/experiment/records.hpp"
#include "mppi_jump/experiment/report.hpp"
#include "mppi_jump/experiment/reproduce.hpp"
#include "mppi_jump/experiment/results_folder.hpp"

using namespace mppi_jump;
using namespace mppi_jump::engine;
using namespace mppi_jump::experiment;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// The report's text without its build line (commit, compiler, flags: the machine's, not the
// records').
std::string without_build_line(const std::string& md) {
  std::istringstream in(md);
  std::string out, line;
  while (std::getline(in, line))
    if (line.rfind("- Build: ", 0) != 0) out += line + "\n";
  return out;
}

}  // namespace

// The committed reproductions (docs/reproduction/), analysed again from their committed records
// by this build: Table I's, the matched regime's (every folder of matched/) and Table II's
// multiverse folders' (screenings and confirmations) report.md and summary.json are the
// committed bytes (but for the build line); a folder whose rows write trajectories (not
// committed: Table II's) up to its total-variance section, and its summary's every field but
// the trajectories'.
TEST(DefaultsKeepEveryByte, TheCommittedReportsAreRegeneratedFromTheirRecords) {
  const fs::path docs = fs::path(MPPI_JUMP_EXPERIMENTS_DIR) / ".." / "docs" / "reproduction";
  std::vector<fs::path> folders = {docs / "table1", docs / "table2", docs / "first-calibration" / "table2"};
  // The matched regime's tables and Table II's multiverse, reading by reading, as they are committed.
  for (const char* parent : {"matched", "multiverse-table2"})
    if (fs::exists(docs / parent))
      for (const auto& entry : fs::directory_iterator(docs / parent))
        if (fs::exists(entry.path() / "manifest.json")) folders.push_back(entry.path());
  EXPECT_TRUE(std::find(folders.begin(), folders.end(), docs / "matched" / "table1-matched") != folders.end());
  for (const fs::path& folder : folders) {
    SCOPED_TRACE(folder.string());
    const json manifest = json::parse(read_text(folder / "manifest.json"));
    const json committed = json::parse(read_text(folder / "summary.json"));
    Experiment e = experiment_with_trials(manifest["experiment"], committed["trials"].get<int>());
    const Folder records = load_folder(folder, false);
    bool trajectories = false;
    for (auto& row : e.rows) trajectories |= row.trajectories, row.trajectories = false;  // not committed
    const Analysis a = analyze(e, folder, records.done);
    const std::string md = without_build_line(report_markdown(e, a));
    const std::string want = without_build_line(read_text(folder / "report.md"));
    json summary = report_summary(e, a);
    if (a.figure1.row >= 0) summary["figure1"] = figure1_summary(a.figure1);
    if (!trajectories) {
      EXPECT_EQ(md, want);
      EXPECT_EQ(summary.dump(1) + "\n", read_text(folder / "summary.json"));
      continue;
    }
    const std::string cut = "\n### Total variance (Fig. 6)";
    ASSERT_NE(want.find(cut), std::string::npos);
    const std::string head = want.substr(0, want.find("\n## The paper's findings"));
    EXPECT_EQ(md.substr(0, head.size()), head);
    json expected = committed;
    for (auto& row : expected["rows"])
      for (auto& [name, cell] : row["controllers"].items())
        cell.erase("total_variance"), cell.erase("total_variance_with_post_crash"), cell.erase("variance_trials");
    expected["verdicts"] = json::array();
    for (const json& v : committed["verdicts"])
      for (const Verdict& mine : a.findings)
        if (v["finding"] == mine.finding) expected["verdicts"].push_back(v);
    EXPECT_EQ(summary, expected);
  }
}
