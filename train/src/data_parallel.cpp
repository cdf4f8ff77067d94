#include "dmoe/train/data_parallel.h"

#include <torch/csrc/utils/tensor_flatten.h>
#include <torch/torch.h>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>

#include "dmoe/core/error.h"

namespace dmoe::train {

struct DataParallel::Group {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg;
};

namespace {
constexpr std::size_t kBucketBytes = 25u << 20;  // DDP's default bucket cap (training-reference.md §5)
}

DataParallel::DataParallel(const LaunchEnv& env, double timeout_s) : rank_(env.rank), world_(env.world_size) {
  if (world_ <= 1) return;
  group_ = std::make_unique<Group>();
  const auto timeout = std::chrono::milliseconds(static_cast<std::int64_t>(timeout_s * 1000));
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<std::uint16_t>(env.master_port);
    so.isServer = rank_ == 0;
    so.numWorkers = world_;
    so.waitWorkers = true;
    so.timeout = timeout;
    group_->store = c10::make_intrusive<c10d::TCPStore>(env.master_addr, so);
    auto opts = c10d::ProcessGroupGloo::Options::create(timeout);
    // The master's address picks the interface: loopback for a one-machine job.
    opts->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(
        env.master_addr == "localhost" ? "127.0.0.1" : env.master_addr));
    group_->pg = c10::make_intrusive<c10d::ProcessGroupGloo>(group_->store, rank_, world_, opts);
  } catch (const std::exception& e) {
    throw Error(ExitCode::kUnavailable, env.master_addr + ":" + std::to_string(env.master_port),
                "process group",
                std::string("cannot join the job (rank ") + std::to_string(rank_) + " of " +
                    std::to_string(world_) + "): " + e.what());
  }
}

DataParallel::~DataParallel() = default;

void DataParallel::broadcast(const std::vector<torch::Tensor>& tensors) {
  if (world_ <= 1) return;
  torch::NoGradGuard ng;
  for (const auto& bucket : torch::utils::take_tensors(tensors, kBucketBytes)) {
    std::vector<torch::Tensor> flat{torch::utils::flatten_dense_tensors(bucket.tensors)};
    group_->pg->broadcast(flat)->wait();
    const auto parts = torch::utils::unflatten_dense_tensors(flat[0], bucket.tensors);
    for (std::size_t i = 0; i < parts.size(); ++i) bucket.tensors[i].copy_(parts[i]);
  }
}

void DataParallel::average_gradients(const std::vector<torch::Tensor>& params) {
  if (world_ <= 1) return;
  torch::NoGradGuard ng;
  std::vector<torch::Tensor> grads;
  grads.reserve(params.size());
  for (const torch::Tensor& p : params) {
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    grads.push_back(p.grad());
  }
  // All buckets in flight at once, then wait for them (overlapped reduction).
  std::vector<std::pair<c10::intrusive_ptr<c10d::Work>, std::vector<torch::Tensor>>> pending;
  std::vector<std::vector<torch::Tensor>> flats;
  const auto buckets = torch::utils::take_tensors(grads, kBucketBytes);
  flats.reserve(buckets.size());
  for (const auto& bucket : buckets) {
    flats.push_back({torch::utils::flatten_dense_tensors(bucket.tensors)});
    pending.emplace_back(group_->pg->allreduce(flats.back()), bucket.tensors);
  }
  const double inv = 1.0 / world_;
  for (std::size_t b = 0; b < pending.size(); ++b) {
    pending[b].first->wait();
    flats[b][0].mul_(inv);
    const auto parts = torch::utils::unflatten_dense_tensors(flats[b][0], pending[b].second);
    for (std::size_t i = 0; i < parts.size(); ++i) pending[b].second[i].copy_(parts[i]);
  }
}

std::vector<torch::Tensor> DataParallel::all_gather(const torch::Tensor& t) {
  if (world_ <= 1) return {t};
  std::vector<std::vector<torch::Tensor>> out(1);
  for (int r = 0; r < world_; ++r) out[0].push_back(torch::empty_like(t));
  std::vector<torch::Tensor> in{t.contiguous()};
  group_->pg->allgather(out, in)->wait();
  return out[0];
}

std::vector<double> DataParallel::sum(const std::vector<double>& values) {
  if (world_ <= 1 || values.empty()) return values;
  std::vector<torch::Tensor> t{torch::tensor(values, torch::kFloat64)};
  group_->pg->allreduce(t)->wait();
  std::vector<double> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) out[i] = t[0][static_cast<std::int64_t>(i)].item<double>();
  return out;
}

void DataParallel::barrier() {
  if (world_ <= 1) return;
  group_->pg->barrier()->wait();
}

}  // namespace dmoe::train
