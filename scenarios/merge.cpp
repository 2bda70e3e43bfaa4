#include "scenarios/merge.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "pipeline/io/yaml_util.hpp"
#include "reports/results.hpp"
#include "scenarios/shard.hpp"

namespace tb::sweep {
namespace {

namespace fs = std::filesystem;
using reports::ResultRow;

// What a run.yaml must agree on across the shards of one sweep.
constexpr const char* kSameKeys[] = {"sweep", "config_hash", "dataset_name", "dataset_hash",
                                     "git_revision"};

struct ShardRun {
  fs::path dir;
  std::map<std::string, std::string> manifest;
  scenarios::Shard shard;
  std::vector<std::string> cells;  // cells.txt, in sweep order
  std::vector<ResultRow> rows;
};

void require_file(const fs::path& f, const std::string& what) {
  if (!fs::is_regular_file(f)) throw std::runtime_error(f.string() + ": missing: " + what);
}

ShardRun read_shard(const fs::path& dir) {
  ShardRun s;
  s.dir = dir;
  const std::string not_a_run =
      "not a sweep's run folder (run `torsobench sweep --shard I/N` "
      "into it first)";
  require_file(dir / "run.yaml", not_a_run);
  require_file(dir / "cells.txt", "the shard's planned cells (made by a sweep of this version)");
  require_file(dir / "results.csv", not_a_run);
  s.manifest = reports::read_run_manifest(dir);
  const auto sh = s.manifest.find("shard");
  try {
    s.shard = sh == s.manifest.end() ? scenarios::Shard{} : scenarios::parse_shard(sh->second);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error((dir / "run.yaml").string() + ": shard: " + e.what());
  }
  std::ifstream cells(dir / "cells.txt");
  for (std::string line; std::getline(cells, line);)
    if (!line.empty()) s.cells.push_back(line);
  const fs::path results = dir / "results.csv";
  const std::string text = io::read_text_file(results);
  if (!text.empty() && text.back() != '\n') {
    const auto lines = std::count(text.begin(), text.end(), '\n');
    throw std::runtime_error(fmt::format(
        "{}: line {} is a torn row (no newline: the shard was stopped while writing it); "
        "resume the shard (sweep --resume with its --shard) before merging",
        results.string(), lines + 1));
  }
  s.rows = reports::read_results(results);
  return s;
}

// "a, b, c and 4 more"
std::string some_of(const std::vector<std::string>& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size() && i < 3; ++i) out += (i ? ", " : "") + v[i];
  if (v.size() > 3) out += fmt::format(" and {} more", v.size() - 3);
  return out;
}

bool inside(const fs::path& p, const fs::path& dir) {
  const fs::path a = fs::weakly_canonical(fs::absolute(p));
  const fs::path d = fs::weakly_canonical(fs::absolute(dir));
  auto ai = a.begin();
  for (auto di = d.begin(); di != d.end(); ++di, ++ai)
    if (ai == a.end() || *ai != *di) return false;
  return true;
}

// The shards are the N shards of one sweep, each once.
void check_shards_agree(std::vector<ShardRun>& shards) {
  const ShardRun& first = shards.front();
  for (const ShardRun& s : shards) {
    for (const char* k : kSameKeys) {
      const auto get = [k](const ShardRun& r) {
        const auto it = r.manifest.find(k);
        return it == r.manifest.end() ? std::string("(none)") : it->second;
      };
      if (get(s) != get(first))
        throw std::runtime_error(
            fmt::format("the shards are not of one sweep: {} has {} {}, {} has {}",
                        (first.dir / "run.yaml").string(), k, get(first),
                        (s.dir / "run.yaml").string(), get(s)));
    }
    if (s.shard.count != first.shard.count)
      throw std::runtime_error(
          fmt::format("the shards are not of one sweep: {} is shard {}, {} "
                      "is shard {}",
                      (first.dir / "run.yaml").string(), first.shard.text(),
                      (s.dir / "run.yaml").string(), s.shard.text()));
  }
  std::sort(shards.begin(), shards.end(),
            [](const ShardRun& a, const ShardRun& b) { return a.shard.index < b.shard.index; });
  for (std::size_t i = 1; i < shards.size(); ++i)
    if (shards[i].shard.index == shards[i - 1].shard.index)
      throw std::runtime_error(fmt::format("shard {} is given twice: {} and {}",
                                           shards[i].shard.text(), shards[i - 1].dir.string(),
                                           shards[i].dir.string()));
  std::vector<std::string> missing;
  std::size_t next = 0;
  for (int i = 0; i < first.shard.count; ++i) {
    if (next < shards.size() && shards[next].shard.index == i) {
      ++next;
    } else {
      missing.push_back(scenarios::Shard{i, first.shard.count}.text());
    }
  }
  if (!missing.empty())
    throw std::runtime_error(
        fmt::format("shard(s) {} missing: their cells would be missing from "
                    "the merged run (give every shard's run folder)",
                    some_of(missing)));
}

// Every planned cell once, every row planned and of the shard's configuration; the rows in
// sweep order.
std::vector<ResultRow> merged_rows(std::vector<ShardRun>& shards) {
  std::map<std::string, fs::path> seen;  // cell -> the results.csv holding it
  std::vector<ResultRow> out;
  for (ShardRun& s : shards) {
    const fs::path file = s.dir / "results.csv";
    const std::string hash = s.manifest["config_hash"];
    const std::set<std::string> planned(s.cells.begin(), s.cells.end());
    std::map<std::string, ResultRow*> by_key;
    for (ResultRow& r : s.rows) {
      const std::string key = r.key();
      if (const auto it = seen.find(key); it != seen.end())
        throw std::runtime_error(fmt::format("cell {} is in the shards twice: {} and {}", key,
                                             it->second.string(), file.string()));
      seen.emplace(key, file);
      if (!planned.count(key))
        throw std::runtime_error(fmt::format("{}: cell {} is not one of this shard's cells ({})",
                                             file.string(), key, (s.dir / "cells.txt").string()));
      if (r.text("config_hash") != hash)
        throw std::runtime_error(
            fmt::format("{}: cell {} was made with configuration {}, the "
                        "shard's run.yaml says {}",
                        file.string(), key, r.text("config_hash"), hash));
      by_key[key] = &r;
    }
    std::vector<std::string> missing;
    for (const auto& k : s.cells)
      if (!by_key.count(k)) missing.push_back(k);
    if (!missing.empty())
      throw std::runtime_error(fmt::format(
          "{}: {} of shard {}'s {} cells missing ({}): the shard did not finish; resume it "
          "(sweep --resume with its --shard) before merging",
          file.string(), missing.size(), s.shard.text(), s.cells.size(), some_of(missing)));
    for (const auto& k : s.cells) out.push_back(*by_key[k]);
  }
  return out;
}

// A hard link where the file system allows, else a copy.
void link_or_copy(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::remove(to, ec);
  fs::create_hard_link(from, to, ec);
  if (ec) fs::copy_file(from, to, fs::copy_options::overwrite_existing);
}

int merge_models(const std::vector<ShardRun>& shards, const fs::path& out) {
  int n = 0;
  for (const ShardRun& s : shards) {
    const fs::path models = s.dir / "models";
    if (!fs::is_directory(models)) continue;
    for (const auto& e : fs::recursive_directory_iterator(models)) {
      if (!e.is_regular_file()) continue;
      const fs::path to = out / "models" / fs::relative(e.path(), models);
      fs::create_directories(to.parent_path());
      link_or_copy(e.path(), to);
      ++n;
    }
  }
  return n;
}

std::string merged_manifest(const std::vector<ShardRun>& shards, std::size_t cells) {
  const auto& m = shards.front().manifest;
  const auto get = [&](const char* k) {
    const auto it = m.find(k);
    return it == m.end() ? std::string() : it->second;
  };
  long jobs = 0;
  std::string started = get("started");
  for (const ShardRun& s : shards) {
    const auto j = s.manifest.find("jobs");
    if (j != s.manifest.end()) jobs += std::strtol(j->second.c_str(), nullptr, 10);
    const auto t = s.manifest.find("started");
    if (t != s.manifest.end() && t->second < started) started = t->second;  // ISO 8601 UTC
  }
  std::string shard_dirs;
  for (const ShardRun& s : shards)
    shard_dirs += "  - " + io::yaml_quoted(fs::absolute(s.dir).string()) + "\n";
  return fmt::format(
      "format: torsobench-run/1\nsweep: {}\nsweep_file: {}\ndataset: {}\ndataset_name: {}\n"
      "dataset_hash: {}\nconfig_hash: {}\ngit_revision: {}\njobs: {}\nstarted: {}\ncells: {}\n"
      "merged_shards: {}\nshard_folders:\n{}",
      io::yaml_quoted(get("sweep")), io::yaml_quoted(get("sweep_file")),
      io::yaml_quoted(get("dataset")), io::yaml_quoted(get("dataset_name")), get("dataset_hash"),
      get("config_hash"), io::yaml_quoted(get("git_revision")), jobs, started, cells, shards.size(),
      shard_dirs);
}

}  // namespace

std::vector<fs::path> shard_folders(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw std::runtime_error(dir.string() + ": not a folder");
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && fs::exists(e.path() / "run.yaml")) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  if (out.empty())
    throw std::runtime_error(dir.string() + ": holds no shard run folders (none with a run.yaml)");
  return out;
}

MergeOutcome merge_runs(const MergeOptions& o) {
  if (o.shards.empty()) throw std::invalid_argument("merge: no shard run folders given");
  for (const fs::path& s : o.shards)
    if (inside(o.out, s))
      throw std::invalid_argument(
          fmt::format("--out {} is {} shard {}: merge never writes into "
                      "a shard; choose another --out",
                      o.out.string(), inside(s, o.out) ? "the" : "inside the", s.string()));
  std::vector<ShardRun> shards;
  for (const fs::path& s : o.shards) shards.push_back(read_shard(s));
  check_shards_agree(shards);
  const std::vector<ResultRow> rows = merged_rows(shards);
  // The shards' plans add up to the whole sweep (each shard's run.yaml says its size).
  const auto whole = shards.front().manifest.find("sweep_cells");
  if (whole != shards.front().manifest.end() && whole->second != std::to_string(rows.size()))
    throw std::runtime_error(fmt::format(
        "the shards plan {} cells, but {} says the sweep has {}: they are not all of its shards",
        rows.size(), (shards.front().dir / "run.yaml").string(), whole->second));
  const fs::path results = o.out / "results.csv";
  if (fs::exists(results) && !o.fresh)
    throw std::invalid_argument(results.string() +
                                " exists: pass --fresh to replace it, or choose another --out");

  // Written only now: everything above has been checked.
  fs::create_directories(o.out);
  MergeOutcome r;
  r.shards = static_cast<int>(shards.size());
  r.cells = static_cast<int>(rows.size());
  for (const auto& row : rows)
    if (row.text("status") != "ok") ++r.failed;
  std::string cells, log;
  for (const ShardRun& s : shards) {
    for (const auto& k : s.cells) cells += k + "\n";
    log += "# shard " + s.shard.text() + ": " + fs::absolute(s.dir).string() + "\n";
    if (fs::exists(s.dir / "sweep.log")) log += io::read_text_file(s.dir / "sweep.log");
  }
  io::write_text_file(o.out / "cells.txt", cells);
  io::write_text_file(o.out / "sweep.log", log);
  if (fs::exists(shards.front().dir / "stages.yaml"))
    io::write_text_file(o.out / "stages.yaml",
                        io::read_text_file(shards.front().dir / "stages.yaml"));
  r.models = merge_models(shards, o.out);
  io::write_text_file(o.out / "run.yaml", merged_manifest(shards, rows.size()));
  reports::write_results(results, rows);  // last: a merged run is whole once it has results.csv
  r.results = results;
  return r;
}

}  // namespace tb::sweep
