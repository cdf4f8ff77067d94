#include "dmoe/loader/loader.h"

#include <cstdlib>
#include <cstring>
#include <mutex>

#include "dmoe/core/error.h"
#include "dmoe/core/option_check.h"
#include "dmoe/shards/manifest.h"

namespace dmoe::shards {

// Recycles the batch tensors' memory: a float image batch is tens of MB, and a
// fresh mmap per batch costs a page fault per 4 KB. Tensors own their buffer
// through a deleter that hands it back here (the pool outlives them: shared_ptr).
class Loader::BufferPool {
 public:
  ~BufferPool() {
    for (auto& [size, p] : free_) std::free(p);
  }
  void* get(std::size_t bytes) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (std::size_t i = 0; i < free_.size(); ++i)
        if (free_[i].first == bytes) {
          void* p = free_[i].second;
          free_.erase(free_.begin() + static_cast<std::ptrdiff_t>(i));
          return p;
        }
    }
    void* p = std::aligned_alloc(64, (std::max<std::size_t>(bytes, 1) + 63) / 64 * 64);
    if (!p) throw std::bad_alloc();
    return p;
  }
  void put(void* p, std::size_t bytes) {
    std::lock_guard<std::mutex> lock(mu_);
    if (free_.size() >= kMaxFree) {
      std::free(free_.front().second);
      free_.erase(free_.begin());
    }
    free_.emplace_back(bytes, p);
  }

 private:
  static constexpr std::size_t kMaxFree = 16;
  std::mutex mu_;
  std::vector<std::pair<std::size_t, void*>> free_;
};

namespace {
// The workers always decode to RGB bytes; next() writes float images straight
// into the batch (rgb_to_unit_chw), one pass instead of a float copy per
// sample and a second copy into the batch.
StreamOptions with_output(StreamOptions s) {
  if (s.images != ImageOutput::kNone) s.images = ImageOutput::kUint8HWC;
  return s;
}
}  // namespace

Loader::~Loader() = default;

torch::Tensor Loader::empty(std::vector<int64_t> sizes, torch::ScalarType type) {
  std::size_t bytes = torch::elementSize(type);
  for (int64_t s : sizes) bytes *= static_cast<std::size_t>(s);
  void* p = pool_->get(bytes);
  std::shared_ptr<BufferPool> pool = pool_;
  return torch::from_blob(
      p, sizes, [pool, bytes](void* q) { pool->put(q, bytes); }, torch::TensorOptions().dtype(type));
}

void LoaderOptions::validate() const { options::at_least("batch_size", batch_size, 1); }

Loader::Loader(LoaderOptions options)
    : opt_(std::move(options)), stream_(with_output(opt_.stream)), pool_(std::make_shared<BufferPool>()) {
  opt_.validate();
}

LoaderOptions Loader::for_split(const std::filesystem::path& dir, const std::string& split) {
  const Manifest m = Manifest::load(dir);
  LoaderOptions o;
  o.stream.shards = m.shard_paths(split);
  if (o.stream.shards.empty())
    throw Error(ExitCode::kNoInput, (dir / kManifestFile).string(), split, "no shards in this split");
  if (std::filesystem::exists(dir / kStatsFile) && m.samples("train") > 0)
    o.stats = NormStats::load(dir / kStatsFile);
  return o;
}

void Loader::set_epoch(std::uint64_t epoch) {
  stream_.start_epoch(epoch);
  started_ = true;
}

std::optional<Batch> Loader::next() {
  if (!started_) set_epoch(0);
  rows_.resize(static_cast<std::size_t>(opt_.batch_size));
  std::size_t n = 0;
  while (n < rows_.size() && stream_.next(rows_[n])) ++n;
  if (n == 0 || (opt_.drop_last && n < rows_.size())) return std::nullopt;

  const StreamOptions& so = stream_.options();
  const auto B = static_cast<int64_t>(n);
  const int64_t H = rows_[0].horizon;
  const auto V = static_cast<int64_t>(so.views.size());
  const auto S = static_cast<int64_t>(rows_[0].skill_ids.size());
  Batch b;
  b.state = empty({B, kHistoryFrames, kStateDim}, torch::kFloat32);
  b.nav = empty({B, 2}, torch::kFloat32);
  b.traj = empty({B, H, 2}, torch::kFloat32);
  b.camera_id = empty({B}, torch::kInt64);
  b.skill_id = empty({B, S}, torch::kInt64);
  const bool imgs = so.images != ImageOutput::kNone;
  if (imgs) {
    b.images = opt_.uint8_images ? empty({B, V, so.height, so.width, 3}, torch::kUInt8)
                                 : empty({B, V, 3, so.height, so.width}, torch::kFloat32);
  }
  std::size_t kmax = 0;
  for (std::size_t i = 0; i < n; ++i) kmax = std::max(kmax, rows_[i].box_count);
  if (opt_.with_boxes)
    b.boxes = torch::zeros({B, static_cast<int64_t>(kmax), H, kBoxFields}, torch::kFloat32);

  float* st = b.state.data_ptr<float>();
  float* nv = b.nav.data_ptr<float>();
  float* tr = b.traj.data_ptr<float>();
  int64_t* cam = b.camera_id.data_ptr<int64_t>();
  int64_t* sk = b.skill_id.data_ptr<int64_t>();
  for (std::size_t i = 0; i < n; ++i) {
    StreamSample& r = rows_[i];
    if (r.horizon != H || static_cast<int64_t>(r.skill_ids.size()) != S)
      throw Error(ExitCode::kDataErr, r.key, "", "samples of one batch differ in horizon or scheme count");
    if (opt_.stats) {
      opt_.stats->normalize_state(r.state);
      opt_.stats->normalize_nav(r.nav);
      opt_.stats->normalize_traj(r.traj);
    }
    std::memcpy(st + i * r.state.size(), r.state.data(), r.state.size() * sizeof(float));
    std::memcpy(nv + i * 2, r.nav.data(), 2 * sizeof(float));
    std::memcpy(tr + static_cast<int64_t>(i) * H * 2, r.traj.data(), r.traj.size() * sizeof(float));
    cam[i] = r.camera_id;
    for (int64_t s = 0; s < S; ++s)
      sk[static_cast<int64_t>(i) * S + s] = r.skill_ids[static_cast<std::size_t>(s)];
    if (imgs) {
      if (opt_.uint8_images) {
        std::memcpy(b.images.data_ptr<std::uint8_t>() + i * r.pixels.size(), r.pixels.data(),
                    r.pixels.size());
      } else {
        const auto plane = static_cast<std::size_t>(so.width) * static_cast<std::size_t>(so.height);
        float* dst = b.images.data_ptr<float>() + i * r.pixels.size();
        for (std::size_t v = 0; v < static_cast<std::size_t>(V); ++v)
          rgb_to_unit_chw(r.pixels.data() + v * 3 * plane, plane, dst + v * 3 * plane);
      }
    }
    if (opt_.with_boxes && r.box_count > 0)
      std::memcpy(
          b.boxes.data_ptr<float>() + static_cast<int64_t>(i) * static_cast<int64_t>(kmax) * H * kBoxFields,
          r.boxes.data(), r.boxes.size() * sizeof(float));
    b.keys.push_back(r.key);
  }
  return b;
}

}  // namespace dmoe::shards
