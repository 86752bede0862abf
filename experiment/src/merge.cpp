#include "mppi_jump/experiment/merge.hpp"

#include <algorithm>

#include "mppi_jump/experiment/records.hpp"
#include "mppi_jump/experiment/report.hpp"
#include "mppi_jump/experiment/results_folder.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::experiment {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// One experiment's shards, joined into out/<name>.
void merge_experiment(const std::string& name, const std::vector<std::string>& from, const fs::path& out, int trials,
                      Progress& progress) {
  json experiment;
  int count = 0;
  std::set<int> seen;
  Folder merged;
  std::vector<fs::path> sources;
  for (const auto& s : from) {
    const fs::path d = fs::path(s) / name;
    if (!fs::exists(d / "manifest.json")) continue;
    const Manifest m = parse_manifest(read_text(d / "manifest.json"), (d / "manifest.json").string());
    if (experiment.is_null()) experiment = m.experiment;
    if (m.experiment != experiment) throw InvalidSetting("from", "'" + d.string() + "' ran another experiment");
    const Shard sh = parse_shard(m.shard);
    if (count && sh.count != count) throw InvalidSetting("from", "'" + d.string() + "' is from another split");
    count = sh.count;
    if (!seen.insert(sh.index).second) throw InvalidSetting("from", "shard " + std::to_string(sh.index) + " given twice");
    sources.push_back(d);
    for (auto& [k, r] : load_folder(d, false).done) {
      auto it = merged.done.find(k);
      if (it != merged.done.end() && it->second != r)
        throw InvalidSetting("from", "'" + d.string() + "' disagrees with another shard on " + k);
      merged.done[k] = r;
    }
  }
  if (static_cast<int>(seen.size()) != count)
    throw InvalidSetting("from", name + ": " + std::to_string(seen.size()) + " of " + std::to_string(count) +
                                     " shards given");
  const Experiment e = experiment_with_trials(experiment, trials > 0 ? trials : std::max(recorded_trials(merged.done), 1));
  if (!complete(e, merged.done))
    throw InvalidSetting("from", name + ": the shards do not hold every trial of " + std::to_string(e.trials) +
                                     " (rerun them, they resume, or give --trials) and merge again");
  const fs::path dest = out / name;
  claim_folder(dest, manifest_of(e, {}));
  merged.dir = dest;
  rewrite_canonically(e, merged);  // every record, as one process would hold them
  for (const auto& s : sources)
    if (fs::exists(s / "trajectories")) {
      fs::create_directories(dest / "trajectories");
      fs::copy(s / "trajectories", dest / "trajectories", fs::copy_options::overwrite_existing | fs::copy_options::recursive);
    }
  write_report(e, dest, merged.done);
  write_provenance(dest, sources);
  progress.line("[" + name + "] merged " + std::to_string(count) + " shards into " + dest.string());
}

}  // namespace

std::set<std::string> merge_shards(const std::vector<std::string>& from, const fs::path& out, int trials,
                                   Progress& progress) {
  // Every experiment any shard holds.
  std::set<std::string> names;
  for (const auto& s : from) {
    if (!fs::is_directory(s)) throw InvalidSetting("from", "'" + s + "' is not a folder");
    for (const auto& d : fs::directory_iterator(s))
      if (fs::exists(d.path() / "manifest.json")) names.insert(d.path().filename().string());
  }
  if (names.empty()) throw InvalidSetting("from", "no experiment folders (with manifest.json) in the given folders");
  for (const auto& name : names) merge_experiment(name, from, out, trials, progress);
  return names;
}

}  // namespace mppi_jump::experiment
