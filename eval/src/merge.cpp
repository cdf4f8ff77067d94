#include "dmoe/eval/merge.h"

#include <fmt/format.h>
#include <algorithm>
#include <map>
#include <system_error>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/py_json.h"

namespace dmoe::eval {
namespace fs = std::filesystem;

const char* input_kind_name(InputKind k) {
  switch (k) {
    case InputKind::kFolder:
      return "folder";
    case InputKind::kCheckpointFile:
      return "checkpoint";
    case InputKind::kMergedFile:
      return "merged";
  }
  return "?";
}

std::vector<fs::path> checkpoint_files(const fs::path& folder) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    if (p.extension() != ".json") continue;
    // §6.2: `if 'merged.json' in file_path: continue` -- a substring test on the path.
    if (p.string().find("merged.json") != std::string::npos) continue;
    std::error_code ec2;
    if (!fs::is_regular_file(p, ec2)) continue;
    out.push_back(p);
  }
  if (ec) throw_no_input(folder.string(), "cannot list folder: " + ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

void note_checkpoint_state(const ResultFile& f, Warnings& w) {
  const auto& es = f.entry_status();
  const auto& pr = f.progress();
  if (es && *es != "Finished")
    w.push_back(fmt::format("{}: entry_status is '{}' (not Finished){}", f.source(), *es,
                            *es == "Crashed" ? ": the leaderboard run crashed" : ""));
  if (pr && (*pr)[0] < (*pr)[1])
    w.push_back(
        fmt::format("{}: _checkpoint.progress {}/{}: the run did not finish every route of its split; "
                    "unfinished routes have no record and count as 0",
                    f.source(), (*pr)[0], (*pr)[1]));
  if (f.records().empty())
    w.push_back(fmt::format("{}: _checkpoint.records is empty (no finished route)", f.source()));
}

void index_records(ResultSet& set) {
  std::map<std::string_view, const RouteRecord*, std::less<>> by_id;
  std::map<std::string_view, std::vector<std::string_view>, std::less<>> by_number;
  for (const ResultFile& f : set.files)
    for (const RouteRecord& r : f.records()) {
      const auto [it, fresh] = by_id.emplace(r.route_id, &r);
      if (!fresh)
        throw Error(
            ExitCode::kDataErr, std::string(r.source),
            fmt::format("_checkpoint.records[{}].route_id", r.position),
            fmt::format("{} is also in {} (_checkpoint.records[{}]): a duplicated route would be counted "
                        "twice in DS and SR; remove the stale run",
                        r.route_id, it->second->source, it->second->position));
      by_number[r.route_number].push_back(r.route_id);
      set.records.push_back(&r);
    }
  for (const auto& [number, ids] : by_number)
    if (ids.size() > 1)
      set.warnings.push_back(
          fmt::format("route {} has {} records ({}): DS and SR count every one over 220, abilities use the "
                      "first in merged "
                      "order (ability_benchmark.py)",
                      number, ids.size(), fmt::join(ids, ", ")));
}

}  // namespace

ResultSet load_results(const fs::path& path) {
  ResultSet set;
  set.path = path.string();
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw_no_input(path.string(), "no such file or folder");
  if (fs::is_directory(st)) {
    set.kind = InputKind::kFolder;
    for (const fs::path& p : checkpoint_files(path)) {
      std::optional<ResultFile> f = ResultFile::parse_if_result(read_file(p), p.string());
      if (!f) {
        set.skipped_files.push_back(p.string());
        set.warnings.push_back(
            fmt::format("{}: skipped: not a leaderboard checkpoint (no _checkpoint object; "
                        "merge_route_json.py would crash on it)",
                        p.string()));
        continue;
      }
      if (f->kind() == ResultKind::kMerged)
        set.warnings.push_back(fmt::format(
            "{}: is a merged result, merged again like a checkpoint (as merge_route_json.py does)",
            p.string()));
      note_checkpoint_state(*f, set.warnings);
      set.files.push_back(std::move(*f));
    }
    if (set.files.empty())
      throw_no_input(path.string(),
                     "no checkpoint files (*.json other than merged.json) in this folder; to evaluate a "
                     "merged.json pass the file itself");
  } else {
    ResultFile f = ResultFile::load(path);
    set.kind = f.kind() == ResultKind::kMerged ? InputKind::kMergedFile : InputKind::kCheckpointFile;
    if (set.kind == InputKind::kCheckpointFile) note_checkpoint_state(f, set.warnings);
    set.files.push_back(std::move(f));
  }
  for (const ResultFile& f : set.files)
    set.warnings.insert(set.warnings.end(), f.warnings().begin(), f.warnings().end());
  index_records(set);
  if (set.kind == InputKind::kMergedFile) {
    // Already merged: keep the file's order (the ability and efficiency scripts read it as is).
    const bool sorted =
        std::is_sorted(set.records.begin(), set.records.end(),
                       [](const RouteRecord* a, const RouteRecord* b) { return a->route_id > b->route_id; });
    if (!sorted)
      set.warnings.push_back(set.path +
                             ": records are not in merge order (route_id descending); used in file order");
  } else {
    // §6.2: sorted(records, key=route_id, reverse=True) -- string comparison,
    // so "RouteScenario_4937..." comes before "RouteScenario_11715...".
    std::stable_sort(set.records.begin(), set.records.end(),
                     [](const RouteRecord* a, const RouteRecord* b) { return a->route_id > b->route_id; });
  }
  return set;
}

std::string merged_json(const ResultSet& set, const DrivingScore& ds) {
  std::string out;
  out.reserve(4096 + set.records.size() * 3072);
  out += "{";
  append_py_newline(out, 1);
  out += "\"_checkpoint\": {";
  append_py_newline(out, 2);
  out += "\"records\": ";
  if (set.records.empty()) {
    out += "[]";
  } else {
    out += "[";
    for (std::size_t i = 0; i < set.records.size(); ++i) {
      if (i) out += ',';
      append_py_newline(out, 3);
      append_py_value(out, set.records[i]->raw, 3, "index");  // rd.pop('index')
    }
    append_py_newline(out, 2);
    out += "]";
  }
  append_py_newline(out, 1);
  out += "},";
  append_py_newline(out, 1);
  out += "\"driving score\": ";
  append_py_float(out, ds.driving_score);
  out += ",";
  append_py_newline(out, 1);
  out += "\"success rate\": ";
  append_py_float(out, ds.success_rate);
  out += ",";
  append_py_newline(out, 1);
  out += "\"eval num\": " + std::to_string(ds.eval_num);
  out += "\n}";
  return out;
}

}  // namespace dmoe::eval
