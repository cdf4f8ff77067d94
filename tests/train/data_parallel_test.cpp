// Two Gloo processes on 127.0.0.1, each with half of a batch, end with the same
// weights as one process with the whole batch: the test binary runs itself
// twice as the ranks (DataParallelRank.Run, selected by DMOE_DDP_OUT), since
// forking a process that already runs OpenMP threads is not safe.
#include "dmoe/train/data_parallel.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <torch/torch.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <thread>

#include "dmoe/model/drivemoe.h"
#include "dmoe/model/flow.h"
#include "dmoe/model/losses.h"
#include "test_support.h"

namespace {

// A model where one branch ("expert") is used only by the rows with x0 > 0, so
// that a rank can end a step without its gradient (zero-filled before the reduce).
struct NetImpl : torch::nn::Module {
  torch::nn::Linear a{nullptr}, expert{nullptr}, out{nullptr};
  NetImpl() {
    a = register_module("a", torch::nn::Linear(4, 8));
    expert = register_module("expert", torch::nn::Linear(8, 8));
    out = register_module("out", torch::nn::Linear(8, 1));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    torch::Tensor h = torch::relu(a->forward(x));
    const torch::Tensor rows = (x.select(1, 0) > 0).nonzero().squeeze(1);
    if (rows.numel() > 0) h = h.index_add(0, rows, expert->forward(h.index_select(0, rows)));
    return out->forward(h);
  }
};
TORCH_MODULE(Net);

std::vector<torch::Tensor> params_of(Net& n) { return n->parameters(); }

// 3 AdamW steps on rows [begin, end) of a fixed batch; rank 1's half has no x0 > 0 row.
std::vector<torch::Tensor> train(dmoe::train::DataParallel& dp, std::int64_t begin, std::int64_t end) {
  torch::manual_seed(7);
  Net net;
  if (dp.rank() != 0) {  // different init on purpose: broadcast must fix it
    torch::NoGradGuard g;
    for (auto& p : net->parameters()) p.add_(1.0);
  }
  dp.broadcast(params_of(net));
  torch::manual_seed(11);
  torch::Tensor x = torch::randn({8, 4});
  x.select(1, 0).copy_(torch::tensor({1.0, 2.0, -1.0, 0.5, -1.0, -2.0, -0.5, -3.0}));
  const torch::Tensor y = torch::randn({8, 1});
  torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(0.01));
  for (int s = 0; s < 3; ++s) {
    opt.zero_grad();
    const auto xb = x.slice(0, begin, end), yb = y.slice(0, begin, end);
    torch::mse_loss(net->forward(xb), yb).backward();
    dp.average_gradients(params_of(net));
    opt.step();
  }
  std::vector<torch::Tensor> out;
  for (auto& p : net->parameters()) out.push_back(p.detach().clone());
  return out;
}

// The tiny DriveMoE, router-driven (Gumbel view, top-k experts: unused experts get no
// gradient on some ranks), 3 AdamW steps on rows [begin, end) of a fixed batch of 8.
std::vector<torch::Tensor> train_drivemoe(dmoe::train::DataParallel& dp, std::int64_t begin,
                                          std::int64_t end) {
  using namespace dmoe::model;
  const ModelConfig cfg = load_model_config(
      std::filesystem::path(DMOE_SOURCE_DIR) / "train/configs/model/tiny.yaml", {"camera_router.dropout=0"});
  DriveMoE net(cfg);
  net->reset_parameters(dp.rank() == 0 ? 5 : 6);  // different on purpose: broadcast must fix it
  dp.broadcast(net->parameters());
  at::Generator g = at::detail::createCPUGenerator(9);
  const int64_t B = 8, S = cfg.image_size;
  Inputs in{torch::rand({B, kNumImages, 3, S, S}, g) * 2 - 1,
            torch::randn({B, cfg.cond_steps, cfg.proprio_dim}, g), torch::randn({B, 2}, g),
            torch::randint(0, 5, {B}, g, torch::kLong),
            torch::randint(0, cfg.action_moe.skill_experts, {B}, g, torch::kLong)};
  const torch::Tensor traj = torch::rand({B, cfg.horizon, 2}, g) * 2 - 1;
  const Noise noise = draw_noise(cfg, B, g, true);
  const auto rows = [&](const torch::Tensor& t) { return t.slice(0, begin, end); };
  Inputs part{rows(in.images), rows(in.state), rows(in.nav), rows(in.camera_id), rows(in.skill_id)};
  Noise np{rows(noise.x0), rows(noise.t), rows(noise.gumbel), {}};
  LossOptions lo;
  lo.view_mode = ViewMode::kGumbel;
  // SGD, not AdamW: Adam's step g / (sqrt(v) + 1e-8) turns the rounding differences of
  // gradients near 1e-8 (sums that cancel) into ~lr-sized weight differences, whatever the
  // reduction is; SGD keeps the comparison about the reduction itself.
  torch::optim::SGD opt(net->parameters(), torch::optim::SGDOptions(0.1));
  for (int s = 0; s < 3; ++s) {
    for (auto& p : net->parameters()) p.mutable_grad() = torch::Tensor();
    net->loss(part, rows(traj), np, lo).total.backward();
    dp.average_gradients(net->parameters());
    opt.step();
  }
  std::vector<torch::Tensor> out;
  for (auto& p : net->parameters()) out.push_back(p.detach().clone());
  return out;
}

int free_port() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  close(s);
  return ntohs(a.sin_port);
}

TEST(DataParallelRank, Run) {
  const char* out = std::getenv("DMOE_DDP_OUT");
  if (out == nullptr)
    GTEST_SKIP() << "runs only as a rank of DataParallel.TwoGlooRanksEqualOneProcessWithTheWholeBatch";
  const auto env = dmoe::train::read_launch_env();
  dmoe::train::DataParallel dp(env, 60);
  const bool model = std::getenv("DMOE_DDP_MODEL") != nullptr;
  const auto w =
      model ? train_drivemoe(dp, env.rank * 4, env.rank * 4 + 4) : train(dp, env.rank * 4, env.rank * 4 + 4);
  torch::save(w, out);
  const auto sums = dp.sum({1.0, static_cast<double>(env.rank)});
  EXPECT_DOUBLE_EQ(sums[0], 2.0);
  EXPECT_DOUBLE_EQ(sums[1], 1.0);
  dp.barrier();
}

void expect_two_ranks_equal_one(bool model) {
  dmoe::test::TempDir dir;
  const int port = free_port();
  std::vector<std::thread> ranks;
  std::vector<dmoe::test::CommandResult> results(2);
  for (int r = 0; r < 2; ++r) {
    ranks.emplace_back([&, r] {
      results[r] = dmoe::test::run_command(
          std::string(model ? "DMOE_DDP_MODEL=1 " : "") + "RANK=" + std::to_string(r) +
          " WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(port) +
          " OMP_NUM_THREADS=1 DMOE_DDP_OUT='" + (dir / ("rank" + std::to_string(r) + ".pt")).string() +
          "' /proc/" + std::to_string(getpid()) + "/exe --gtest_filter=DataParallelRank.Run");
    });
  }
  for (auto& t : ranks) t.join();
  for (int r = 0; r < 2; ++r) ASSERT_EQ(results[r].exit_code, 0) << results[r].out << results[r].err;

  dmoe::train::DataParallel single(dmoe::train::LaunchEnv{});
  const auto ref = model ? train_drivemoe(single, 0, 8) : train(single, 0, 8);
  for (int r = 0; r < 2; ++r) {
    std::vector<torch::Tensor> w;
    torch::load(w, (dir / ("rank" + std::to_string(r) + ".pt")).string());
    ASSERT_EQ(w.size(), ref.size());
    for (std::size_t i = 0; i < w.size(); ++i) {  // 1e-5, relative for values above 1 (as the parity test)
      const double scale = std::max(1.0, ref[i].abs().max().item<double>());
      EXPECT_LT((w[i] - ref[i]).abs().max().item<double>(), 1e-5 * scale)
          << "rank " << r << " tensor " << i << " of shape " << ref[i].sizes() << ", max |value| " << scale;
    }
  }
}

TEST(DataParallel, TwoGlooRanksEqualOneProcessWithTheWholeBatch) { expect_two_ranks_equal_one(false); }

// The same with the tiny DriveMoE (router-driven: top-k experts, Gumbel view): the weights after
// 3 SGD steps of 2 ranks x 4 samples equal 1 process x 8 samples.
TEST(DataParallel, TwoGlooRanksTrainTheTinyDriveMoELikeOneProcessWithTheDoubledBatch) {
  expect_two_ranks_equal_one(true);
}

}  // namespace
