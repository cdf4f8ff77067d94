#include "dmoe/train/train_data.h"

#include <algorithm>
#include <limits>

#include "dmoe/core/error.h"
#include "dmoe/shards/manifest.h"

namespace dmoe::train {

ShardFacts read_shard_facts(const std::filesystem::path& dir, const std::string& scheme) {
  const shards::Manifest m = shards::Manifest::load(dir);
  const std::string src = (dir / shards::kManifestFile).string();
  ShardFacts f;
  f.dir = dir;
  f.horizon = m.horizon();
  f.scheme = scheme;
  std::string have;
  for (std::size_t k = 0; k < m.schemes().size(); ++k) {
    have += (have.empty() ? "" : ", ") + m.schemes()[k].name;
    if (m.schemes()[k].name == scheme) {
      f.scheme_column = static_cast<int>(k);
      f.classes = m.schemes()[k].classes;
    }
  }
  if (f.scheme_column < 0)
    throw Error(ExitCode::kDataErr, src, "schemes",
                "the shards hold no skill scheme '" + scheme +
                    "' (they have: " + (have.empty() ? "none" : have) + ")");
  f.camera_counts.assign(5, 0);
  f.skill_counts.assign(f.classes.size(), 0);
  for (const shards::ShardInfo& s : m.shards()) {
    if (s.split != "train") continue;
    const Json& ids = s.record.contains("camera_ids") ? s.record["camera_ids"] : Json::array();
    for (std::size_t c = 0; c < 5 && c < ids.size(); ++c) f.camera_counts[c] += ids[c].get<std::int64_t>();
    if (s.record.contains("skills") && s.record["skills"].contains(scheme)) {
      const Json& counts = s.record["skills"][scheme];
      for (std::size_t c = 0; c < f.classes.size(); ++c)
        f.skill_counts[c] += counts.value(f.classes[c], std::int64_t{0});
    }
  }
  f.train_samples = m.samples("train");
  f.val_samples = m.samples("val");
  return f;
}

TrainData::TrainData(DataOptions options, const ShardFacts& facts) : opt_(std::move(options)) {
  column_ = facts.scheme_column;
  shards::LoaderOptions lo = shards::Loader::for_split(opt_.dir, opt_.split);
  const shards::Manifest m = shards::Manifest::load(opt_.dir);
  for (const shards::ShardInfo& s : m.shards())
    if (s.split == opt_.split) shard_samples_.push_back(s.samples);
  stats_ = lo.stats;
  lo.batch_size = opt_.micro_batch;
  lo.drop_last = true;
  lo.stream.rank = opt_.rank;
  lo.stream.world_size = opt_.world_size;
  lo.stream.workers = opt_.workers;
  lo.stream.shuffle_buffer = opt_.shuffle ? static_cast<std::size_t>(opt_.shuffle_buffer) : 0;
  lo.stream.shuffle_shards = opt_.shuffle;
  lo.stream.seed = opt_.seed;
  lo.stream.width = lo.stream.height = opt_.image_size;
  lo.stream.augment = opt_.augment;
  loader_ = std::make_unique<shards::Loader>(std::move(lo));
  seek(0, 0);
}

TrainData::~TrainData() {
  if (pending_.valid()) pending_.wait();
}

std::int64_t TrainData::batches_in_epoch(std::uint64_t epoch) const {
  shards::StreamOptions so;
  so.shards.resize(shard_samples_.size());
  so.world_size = opt_.world_size;
  so.workers = opt_.workers;
  so.shuffle_shards = opt_.shuffle;
  so.seed = opt_.seed;
  so.images = shards::ImageOutput::kNone;
  std::uint64_t smallest = std::numeric_limits<std::uint64_t>::max();
  for (int r = 0; r < opt_.world_size; ++r) {
    so.rank = r;
    std::uint64_t n = 0;
    for (const auto& worker : shards::SampleStream::assignment(so, epoch))
      for (std::size_t i : worker) n += shard_samples_[i];
    smallest = std::min(smallest, n);
  }
  const auto b = static_cast<std::int64_t>(smallest / static_cast<std::uint64_t>(opt_.micro_batch));
  if (b < 1)
    throw Error(ExitCode::kDataErr, opt_.dir.string(), opt_.split,
                "a rank's share of epoch " + std::to_string(epoch) + " (" + std::to_string(smallest) +
                    " samples) is smaller than one micro-batch of " + std::to_string(opt_.micro_batch) +
                    "; use fewer ranks or a smaller data.micro_batch");
  return b;
}

void TrainData::restart(std::uint64_t epoch) {
  loader_->set_epoch(epoch);
  loader_epoch_ = epoch;
  loader_index_ = 0;
}

TrainBatch TrainData::fetch() {
  // The loader's position is (loader_epoch_, loader_index_): read one batch there.
  if (loader_index_ >= batches_in_epoch(loader_epoch_)) restart(loader_epoch_ + 1);
  std::optional<shards::Batch> b = loader_->next();
  if (!b)
    throw Error(ExitCode::kDataErr, opt_.dir.string(), opt_.split,
                "the shards ended before the epoch's count");
  TrainBatch tb;
  tb.epoch = loader_epoch_;
  tb.index = loader_index_++;
  tb.skill_id = b->skill_id.select(1, column_).contiguous();
  tb.batch = std::move(*b);
  return tb;
}

void TrainData::seek(std::uint64_t epoch, std::int64_t index) {
  if (pending_.valid()) pending_.get();
  restart(epoch);
  const std::int64_t n = batches_in_epoch(epoch);
  if (index < 0 || index > n)
    throw Error(ExitCode::kDataErr, opt_.dir.string(), "position",
                "micro-batch " + std::to_string(index) + " is outside epoch " + std::to_string(epoch));
  for (std::int64_t i = 0; i < index; ++i) fetch();
  epoch_ = epoch;
  index_ = index;
  if (index_ >= n) {
    epoch_ = epoch + 1;
    index_ = 0;
  }
}

TrainBatch TrainData::next() {
  TrainBatch b = pending_.valid() ? pending_.get() : fetch();
  epoch_ = b.epoch;
  index_ = b.index + 1;
  if (index_ >= batches_in_epoch(epoch_)) {
    ++epoch_;
    index_ = 0;
  }
  if (opt_.prefetch) pending_ = std::async(std::launch::async, [this] { return fetch(); });
  return b;
}

}  // namespace dmoe::train
