// `dmoe dataset build` and `dmoe dataset merge`: the stages in order — plan
// (build_plan.cpp), shards (shard_writer.cpp, on worker threads with one
// finisher thread), manifest and stats (build_finalize.cpp); the build
// folder's paths and files (build_internal.h).
#include "dmoe/shards/dataset_builder.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <thread>

#include "build_internal.h"
#include "dmoe/core/blocking_queue.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/option_check.h"
#include "dmoe/core/parallel.h"
#include "dmoe/core/progress.h"
#include "dmoe/shards/manifest.h"

namespace dmoe::shards {
namespace fs = std::filesystem;

namespace builder {

fs::path build_dir(const fs::path& out) { return out / ".build"; }
fs::path plan_file(const fs::path& out) { return build_dir(out) / "plan.json"; }
fs::path done_file(const fs::path& out, const std::string& shard) {
  return build_dir(out) / "done" / (shard + ".json");
}
fs::path values_file(const fs::path& out, const std::string& shard) {
  return build_dir(out) / "values" / (shard + ".f32");
}
fs::path partial_file(const fs::path& out, const std::string& shard) {
  return build_dir(out) / "tmp" / (shard + ".partial");
}

Json parse_json_file(const fs::path& p) {
  const std::string text = read_file(p, std::uint64_t{1} << 30);
  try {
    return Json::parse(text);
  } catch (const std::exception& e) {
    throw_data_error(p.string(), "", std::string("bad JSON: ") + e.what());
  }
}

std::string dump(const Json& j) {
  return j.dump(1, ' ', false, nlohmann::json::error_handler_t::strict) + "\n";
}

Durability durability(const BuildConfig& c) { return c.fsync ? Durability::kFsync : Durability::kDeferred; }

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace builder

using namespace builder;

namespace {

int abort_after() {
  const char* v = std::getenv(kAbortEnv);
  if (!v || !*v) return 0;
  return std::max(0, std::atoi(v));
}

// Stores the plan as OUT/.build/plan.json, or refuses a folder whose stored
// plan differs (another config or other inputs).
void store_plan(const BuildConfig& c, const Plan& plan) {
  std::error_code ec;
  fs::create_directories(build_dir(c.out) / "done", ec);
  if (ec)
    throw Error(ExitCode::kCantCreate, c.out.string(), "",
                "cannot create the output folder: " + ec.message());
  const std::string plan_text = dump(plan.json);
  if (fs::exists(plan_file(c.out))) {
    if (read_file(plan_file(c.out)) != plan_text)
      throw Error(ExitCode::kConfig, plan_file(c.out).string(), "",
                  "the output folder holds a build with another config or other inputs; "
                  "use a new --out or remove it");
  } else {
    write_file_atomic(plan_file(c.out), plan_text, durability(c));
  }
}

// This part's shards (plan positions) still to write, largest first so that
// the threads finish together (the output does not depend on the order);
// `reused`: this part's shards already done.
std::vector<std::size_t> shards_to_write(const BuildConfig& c, const Plan& plan, std::size_t& reused) {
  std::vector<std::size_t> todo;
  reused = 0;
  for (std::size_t g = 0; g < plan.shards.size(); ++g) {
    if (static_cast<int>(g % static_cast<std::size_t>(c.num_parts)) != c.part_index) continue;
    if (shard_done(c.out, plan.shards[g].name))
      ++reused;
    else
      todo.push_back(g);
  }
  spdlog::info(
      "dataset build: {} clips ({} skipped), {} shards in the plan; part {}/{}: {} to write, {} done",
      plan.clips.size(), plan.skipped.size(), plan.shards.size(), c.part_index, c.num_parts, todo.size(),
      reused);
  std::stable_sort(todo.begin(), todo.end(), [&](std::size_t a, std::size_t b) {
    return plan.shards[a].samples > plan.shards[b].samples;
  });
  return todo;
}

// Workers write shards; one finisher thread completes them in the order they
// are handed over (waits for each fsync, renames, writes the records), so
// that a worker starts its next shard while the disk catches up. Returns the
// samples written; rethrows the first error (a worker's or the finisher's).
long long write_shards(const ShardContext& ctx, const std::vector<std::size_t>& todo, int threads) {
  const BuildConfig& c = *ctx.config;
  const int stop_after = abort_after();
  std::atomic<int> written{0};
  std::atomic<long long> samples_written{0};
  std::size_t todo_samples = 0;
  for (std::size_t g : todo) todo_samples += static_cast<std::size_t>(ctx.plan->shards[g].samples);
  Progress progress("dataset build", todo.size(), todo_samples, "samples",
                    static_cast<ProgressMode>(c.progress));
  BlockingQueue<ShardDraft> fin_queue;  // unbounded: a worker never waits for the disk
  std::exception_ptr fin_error;         // the finisher's; read after it joined
  std::atomic<bool> fin_failed{false};
  std::thread finisher([&] {
    while (std::optional<ShardDraft> next = fin_queue.pop()) {
      ShardDraft& d = *next;
      if (fin_failed) continue;  // drop what is left after an error
      try {
        const Json rec = complete_shard(c, d);
        samples_written += rec["samples"].get<long long>();
        progress.item_done(rec["samples"].get<std::size_t>());
        const int n = ++written;
        spdlog::debug("dataset build: wrote {} ({} samples, {:.1f} MB) [{}/{}]", d.name,
                      rec["samples"].get<long long>(), rec["bytes"].get<double>() / 1e6, n, todo.size());
        if (stop_after > 0 && n >= stop_after) {
          spdlog::warn("dataset build: {}={} reached, exiting with 137", kAbortEnv, stop_after);
          std::fflush(nullptr);
          ::_exit(137);
        }
      } catch (...) {
        fin_error = std::current_exception();
        fin_failed = true;
      }
    }
  });
  auto stop_finisher = [&] {
    fin_queue.close();
    finisher.join();
  };
  try {
    parallel_for(todo.size(), threads, [&](std::size_t i) {
      if (fin_failed) throw Error(ExitCode::kSoftware, c.out.string(), "", "stopped after an error");
      fin_queue.push(write_shard(ctx, ctx.plan->shards[todo[i]]));
    });
  } catch (...) {
    stop_finisher();
    if (fin_error) std::rethrow_exception(fin_error);  // the first error
    throw;
  }
  stop_finisher();
  if (fin_error) std::rethrow_exception(fin_error);
  return samples_written.load();
}

}  // namespace

void BuildConfig::validate() const {
  options::require(!data_root.empty(), "DATA_ROOT", "a data root is required");
  options::require(!labels.empty(), "--labels", "a labels folder is required");
  options::require(!out.empty(), "--out", "an output folder is required");
  options::require(
      horizon == 10 || horizon == 20, "--horizon",
      "must be 10 or 20 (DriveMoE: 10 closed loop, 20 open loop), got " + std::to_string(horizon));
  options::positive("--shard-size", shard_size_mb, 1024.0 * 1024.0);
  options::at_least("--workers", threads, 0);
  options::part("--num-shards", num_parts, "--shard-index", part_index);
  options::require((resize_width > 0) == (resize_height > 0), "--resize",
                   "expects WIDTHxHEIGHT, both positive");
  options::int_range("--resize", resize_width, 0, 16384);
  options::int_range("--resize", resize_height, 0, 16384);
  options::int_range("--jpeg-quality", jpeg_quality, 1, 100);
  options::finite_range("--box-radius", box_radius, 0.0, 1e6);
  options::at_least("--max-boxes", max_boxes, 0);
}

Json build_dataset(const BuildConfig& c) {
  c.validate();
  const int threads = resolve_workers(c.threads);

  const LabelStore labels = LabelStore::open(c.labels);
  spdlog::info("dataset build: planning ({} threads)", threads);
  const auto t_plan = std::chrono::steady_clock::now();
  const Plan plan = make_plan(c, labels, threads);
  spdlog::debug("dataset build: planned in {:.3f} s", seconds_since(t_plan));
  store_plan(c, plan);

  std::size_t reused = 0;
  const std::vector<std::size_t> todo = shards_to_write(c, plan, reused);
  const long long samples_written = write_shards(ShardContext{&c, &plan, &labels}, todo, threads);

  const auto t_final = std::chrono::steady_clock::now();
  const std::vector<std::string> missing = finalize(c.out, durability(c));
  spdlog::debug("dataset build: finalized in {:.3f} s", seconds_since(t_final));
  Json j;
  j["out"] = c.out.string();
  j["config_hash"] = plan.config_hash;
  j["clips"] = plan.clips.size();
  j["skipped_clips"] = plan.skipped.size();
  j["shards_in_plan"] = plan.shards.size();
  j["part"] = {c.part_index, c.num_parts};
  j["shards_written"] = todo.size();
  j["shards_reused"] = reused;
  j["samples_written"] = samples_written;
  j["complete"] = missing.empty();
  if (!missing.empty()) {
    j["shards_missing"] = missing.size();
    spdlog::info(
        "dataset build: {} shards of other parts still missing; run `dmoe dataset merge {}` when all parts "
        "are done",
        missing.size(), c.out.string());
  }
  return j;
}

Json merge_dataset(const fs::path& out, const std::vector<fs::path>& parts) {
  std::error_code ec;
  fs::create_directories(build_dir(out) / "done", ec);
  if (ec)
    throw Error(ExitCode::kCantCreate, out.string(), "", "cannot create the output folder: " + ec.message());
  std::size_t moved = 0;
  for (const fs::path& part : parts) {
    if (fs::equivalent(part, out, ec)) continue;
    if (!fs::exists(plan_file(part)))
      throw_no_input(plan_file(part).string(), "not a build folder (no .build/plan.json)");
    const std::string ptext = read_file(plan_file(part));
    if (fs::exists(plan_file(out))) {
      if (read_file(plan_file(out)) != ptext)
        throw Error(ExitCode::kConfig, part.string(), "",
                    "this part was built with another plan than " + out.string());
    } else {
      write_file_atomic(plan_file(out), ptext);
    }
    const Json plan = Json::parse(ptext);
    for (const Json& s : plan["shards"]) {
      const std::string name = s["name"].get<std::string>();
      if (!shard_done(part, name) || shard_done(out, name)) continue;
      auto move = [&](const fs::path& from, const fs::path& to) {
        fs::create_directories(to.parent_path());
        std::error_code e;
        fs::rename(from, to, e);
        if (e) {  // another file system: copy
          fs::copy_file(from, to, fs::copy_options::overwrite_existing);
          fs::remove(from);
        }
      };
      move(part / name, out / name);
      if (fs::exists(values_file(part, name))) move(values_file(part, name), values_file(out, name));
      move(done_file(part, name), done_file(out, name));
      ++moved;
    }
  }
  if (!fs::exists(plan_file(out)))
    throw_no_input(plan_file(out).string(), "not a build folder (no .build/plan.json)");
  const std::vector<std::string> missing = finalize(out);
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 10; ++i) list += (i ? ", " : "") + missing[i];
    throw Error(ExitCode::kNoInput, out.string(), "",
                std::to_string(missing.size()) + " shard(s) of the plan are not built yet: " + list +
                    (missing.size() > 10 ? ", ..." : ""));
  }
  const Json manifest = parse_json_file(out / kManifestFile);
  Json j;
  j["out"] = out.string();
  j["shards_moved"] = moved;
  j["shards"] = manifest["shards"].size();
  j["complete"] = true;
  return j;
}

}  // namespace dmoe::shards
