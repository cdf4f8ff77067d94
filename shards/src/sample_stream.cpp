#include "dmoe/shards/sample_stream.h"

#include <algorithm>
#include <cstring>
#include <exception>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <thread>

#include "dmoe/core/blocking_queue.h"
#include "dmoe/core/error.h"
#include "dmoe/core/json.h"
#include "dmoe/core/option_check.h"
#include "dmoe/core/random.h"
#include "dmoe/dataset/npy.h"
#include "dmoe/shards/image_codec.h"

namespace dmoe::shards {
using dataset::NpyType;
using dataset::NpyView;
using dataset::parse_npy;

void StreamOptions::validate() const {
  options::part("world_size", world_size, "rank", rank);
  options::at_least("workers", workers, 1);
  options::require(queue_capacity >= 1, "queue_capacity", "must be >= 1");
  if (images == ImageOutput::kNone) return;
  options::int_range("width", width, 1, 16384);
  options::int_range("height", height, 1, 16384);
  options::require(!views.empty(), "views", "at least one view when images are decoded");
}

std::vector<std::vector<std::size_t>> SampleStream::assignment(const StreamOptions& o, std::uint64_t epoch) {
  o.validate();
  return plan(o, epoch);
}

std::vector<std::vector<std::size_t>> SampleStream::plan(const StreamOptions& o, std::uint64_t epoch) {
  std::vector<std::size_t> perm(o.shards.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  if (o.shuffle_shards) SplitMix64(seed_from_parts({o.seed, epoch, 0x5348415244ull})).shuffle(perm);
  std::vector<std::size_t> mine;
  for (std::size_t p = 0; p < perm.size(); ++p)
    if (static_cast<int>(p % static_cast<std::size_t>(o.world_size)) == o.rank) mine.push_back(perm[p]);
  std::vector<std::vector<std::size_t>> out(static_cast<std::size_t>(o.workers));
  for (std::size_t q = 0; q < mine.size(); ++q) out[q % out.size()].push_back(mine[q]);
  return out;
}

namespace {

void expect_shape(const NpyView& v, std::initializer_list<long long> shape, const std::string& src,
                  const std::string& field) {
  if (v.type != NpyType::kFloat32) throw_data_error(src, field, "dtype is not <f4");
  if (v.shape.size() != shape.size()) throw_data_error(src, field, "wrong number of dimensions");
  std::size_t i = 0;
  for (long long d : shape) {
    if (d >= 0 && v.shape[i] != static_cast<std::size_t>(d)) throw_data_error(src, field, "wrong shape");
    ++i;
  }
}

void copy_floats(const NpyView& v, float* dst) {
  if (v.count()) std::memcpy(dst, v.data.data(), v.count() * sizeof(float));
}

}  // namespace

void rgb_to_unit_chw(const std::uint8_t* hwc, std::size_t pixels, float* chw) {
  // A table of the 256 values (each computed as the expression would be).
  static const std::array<float, 256> unit = [] {
    std::array<float, 256> t{};
    for (std::size_t x = 0; x < t.size(); ++x) t[x] = static_cast<float>(x) * (1.0f / 127.5f) - 1.0f;
    return t;
  }();
  float* r = chw;
  float* g = chw + pixels;
  float* b = chw + 2 * pixels;
  for (std::size_t p = 0; p < pixels; ++p) {
    r[p] = unit[hwc[3 * p]];
    g[p] = unit[hwc[3 * p + 1]];
    b[p] = unit[hwc[3 * p + 2]];
  }
}

void decode_sample(const RawSample& raw, const StreamOptions& o, std::uint64_t epoch, StreamSample& out,
                   const std::string& source) {
  thread_local std::unique_ptr<ViewDecoder> decoder;
  if (!decoder) decoder = std::make_unique<ViewDecoder>();
  out.key = raw.key;
  auto field = [&](Member m) { return raw.key + "." + std::string(kMemberExtensions[member_index(m)]); };
  const NpyView st = parse_npy(raw[Member::kState], source, field(Member::kState));
  expect_shape(st, {kHistoryFrames, kStateDim}, source, field(Member::kState));
  copy_floats(st, out.state.data());
  const NpyView nav = parse_npy(raw[Member::kNav], source, field(Member::kNav));
  expect_shape(nav, {2}, source, field(Member::kNav));
  copy_floats(nav, out.nav.data());
  const NpyView traj = parse_npy(raw[Member::kTraj], source, field(Member::kTraj));
  expect_shape(traj, {-1, 2}, source, field(Member::kTraj));
  out.horizon = static_cast<int>(traj.shape[0]);
  out.traj.resize(traj.count());
  copy_floats(traj, out.traj.data());
  const NpyView boxes = parse_npy(raw[Member::kBoxes], source, field(Member::kBoxes));
  expect_shape(boxes, {-1, out.horizon, kBoxFields}, source, field(Member::kBoxes));
  out.box_count = boxes.shape[0];
  out.boxes.resize(boxes.count());
  copy_floats(boxes, out.boxes.data());

  out.meta = raw[Member::kMeta];
  const std::string mfield = field(Member::kMeta);
  thread_local json::Document doc;
  doc.reparse(out.meta, source);
  const json::Value meta = doc.root();
  const json::Value cam = meta.find("camera_id");
  if (!cam.is_integer() || cam.as_int64() < 0 || cam.as_int64() > 4)
    throw_data_error(source, mfield + ".camera_id", "expected an integer 0..4");
  out.camera_id = static_cast<int>(cam.as_int64());
  out.skill_ids.clear();
  const json::Value skills = meta.find("skills");
  for (std::size_t i = 0; i < skills.size(); ++i) {
    const json::Value id = skills.value_at(i).find("id");
    if (!id.is_integer()) throw_data_error(source, mfield + ".skills", "expected integer ids");
    out.skill_ids.push_back(static_cast<int>(id.as_int64()));
  }

  const std::size_t W = static_cast<std::size_t>(o.width), H = static_cast<std::size_t>(o.height);
  const std::size_t per_view = W * H * 3;
  if (o.images == ImageOutput::kNone) return;
  thread_local std::vector<std::uint8_t> hwc;
  std::uint8_t* dst = nullptr;
  if (o.images == ImageOutput::kUint8HWC) {
    out.pixels.resize(per_view * o.views.size());
  } else {
    hwc.resize(per_view);
    out.fpixels.resize(per_view * o.views.size());
  }
  thread_local cv::Mat full;
  for (std::size_t v = 0; v < o.views.size(); ++v) {
    const Member m = o.views[v];
    dst = o.images == ImageOutput::kUint8HWC ? out.pixels.data() + v * per_view : hwc.data();
    const std::string& jpg = raw[m];
    AugmentParams aug;
    if (o.augment) {
      SplitMix64 rng(seed_from_parts({o.seed, epoch, fnv1a(raw.key), static_cast<std::uint64_t>(m)}));
      aug = draw_augment(rng);
    }
    if (o.decoder == Decoder::kTurboScaled) {
      decoder->decode_to(jpg, source + ": " + field(m), o.width, o.height, o.augment ? &aug : nullptr, dst);
    } else {
      // Full-size BGR with the accurate IDCT: cv::imdecode's pixels.
      decoder->codec().decode_into(jpg, source + ": " + field(m), {}, full);
      cv::Mat d(o.height, o.width, CV_8UC3, dst);
      cv::resize(full, d, d.size(), 0, 0, cv::INTER_AREA);
      cv::cvtColor(d, d, cv::COLOR_BGR2RGB);
      if (o.augment) apply_color_jitter(d, aug);
    }
    if (o.images == ImageOutput::kFloatCHW) rgb_to_unit_chw(dst, W * H, out.fpixels.data() + v * per_view);
  }
}

// A worker thread and its queue of decoded samples. The worker closes the
// queue when it is done (after storing its error, if any); stop() closes it to
// stop the worker.
struct SampleStream::Worker {
  explicit Worker(std::size_t capacity) : queue(std::max<std::size_t>(1, capacity)), spare(capacity + 2) {}
  BlockingQueue<std::unique_ptr<StreamSample>> queue;
  BlockingQueue<std::unique_ptr<StreamSample>> spare;  // recycled samples (their buffers are reused)
  std::exception_ptr error;                            // set before the worker closes the queue
  std::thread thread;
};

SampleStream::SampleStream(StreamOptions options) : opt_(std::move(options)) { opt_.validate(); }

SampleStream::~SampleStream() { stop(); }

void SampleStream::stop() {
  for (auto& w : workers_) w->queue.close();
  for (auto& w : workers_)
    if (w->thread.joinable()) w->thread.join();
  workers_.clear();
  active_.clear();
}

void SampleStream::start_epoch(std::uint64_t epoch) {
  stop();
  const auto shard_plan = plan(opt_, epoch);
  for (std::size_t wi = 0; wi < shard_plan.size(); ++wi) {
    auto w = std::make_unique<Worker>(opt_.queue_capacity);
    Worker* wp = w.get();
    std::vector<std::filesystem::path> files;
    for (std::size_t s : shard_plan[wi]) files.push_back(opt_.shards[s]);
    const StreamOptions& o = opt_;
    const std::uint64_t wseed = static_cast<std::uint64_t>(wi);
    wp->thread = std::thread([wp, files, &o, epoch, wseed] {
      try {
        SplitMix64 rng(
            seed_from_parts({o.seed, epoch, static_cast<std::uint64_t>(o.rank), wseed, 0x42554646ull}));
        std::vector<std::pair<RawSample, std::string>> buffer;
        const std::size_t cap = std::max<std::size_t>(1, o.shuffle_buffer);
        auto emit = [&](std::pair<RawSample, std::string>& item) {
          std::unique_ptr<StreamSample> s = wp->spare.try_pop().value_or(nullptr);
          if (!s) s = std::make_unique<StreamSample>();
          decode_sample(item.first, o, epoch, *s, item.second);
          return wp->queue.push(std::move(s));  // false: stopped
        };
        for (const auto& f : files) {
          SampleReader reader(f);
          const std::string src = f.string();
          std::pair<RawSample, std::string> item;
          while (reader.next(item.first, o.images != ImageOutput::kNone)) {
            item.second = src;
            if (cap <= 1) {
              if (!emit(item)) return;
              continue;
            }
            if (buffer.size() < cap) {
              buffer.push_back(std::move(item));
              item = {};
              continue;
            }
            const std::size_t j = static_cast<std::size_t>(rng.below(buffer.size()));
            std::swap(buffer[j], item);
            if (!emit(item)) return;
          }
          if (wp->queue.closed()) return;
        }
        rng.shuffle(buffer);
        for (auto& item : buffer)
          if (!emit(item)) return;
      } catch (...) {
        wp->error = std::current_exception();
      }
      wp->queue.close();
    });
    workers_.push_back(std::move(w));
    active_.push_back(wi);
  }
  turn_ = 0;
}

bool SampleStream::next(StreamSample& out) {
  while (!active_.empty()) {
    if (turn_ >= active_.size()) turn_ = 0;
    Worker& w = *workers_[active_[turn_]];
    if (std::optional<std::unique_ptr<StreamSample>> item = w.queue.pop()) {
      // Swap, so that `out`'s old buffers go back to the worker for reuse
      // (no page faults for a fresh multi-MB image buffer per sample).
      std::swap(out, **item);
      (void)w.spare.try_push(std::move(*item));  // dropped when the spares are full
      ++turn_;
      return true;
    }
    if (w.error) {  // the queue is closed and drained: the worker has stored its error
      const std::exception_ptr e = w.error;
      stop();
      std::rethrow_exception(e);
    }
    active_.erase(active_.begin() +
                  static_cast<std::ptrdiff_t>(turn_));  // finished: the next one takes its turn
  }
  return false;
}

}  // namespace dmoe::shards
