// flow.h and losses.h: Euler integration of known fields, Beta time sampling, focal loss.
#include <gtest/gtest.h>

#include <cmath>

#include "dmoe/model/flow.h"
#include "dmoe/model/losses.h"

namespace dmoe::model {
namespace {

TEST(Flow, ConstantTargetVelocityReachesDataPlusSigmaNoise) {
  at::Generator g = at::detail::createCPUGenerator(3);
  const torch::Tensor x0 = torch::randn({2, 10, 2}, g), x1 = torch::rand({2, 10, 2}, g);
  const double sigma = 0.001;
  const torch::Tensor u = target_velocity(x0, x1, sigma);
  const torch::Tensor x = euler_integrate(x0, 10, [&](const torch::Tensor&, double) { return u; });
  EXPECT_TRUE(torch::allclose(x, sigma * x0 + x1, 1e-5, 1e-6));
  // psi_t interpolates: psi_0 = x0, psi_1 = sigma x0 + x1, d psi / dt = u.
  const torch::Tensor zero = torch::zeros({2}), one = torch::ones({2}), half = torch::full({2}, 0.5);
  EXPECT_TRUE(torch::allclose(psi_t(x0, x1, zero, sigma), x0));
  EXPECT_TRUE(torch::allclose(psi_t(x0, x1, one, sigma), sigma * x0 + x1, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose((psi_t(x0, x1, one, sigma) - psi_t(x0, x1, half, sigma)) / 0.5, u, 1e-4, 1e-5));
}

TEST(Flow, LinearFieldHasTheKnownEulerError) {
  // dx/dt = a x: Euler with n steps gives x0 (1 + a/n)^n; the exact solution is x0 e^a.
  const double a = -1.3;
  const torch::Tensor x0 = torch::tensor({1.0, -2.0, 0.5}, torch::kFloat64);
  std::vector<double> times;
  const torch::Tensor x = euler_integrate(x0, 10, [&](const torch::Tensor& xs, double t) {
    times.push_back(t);
    return a * xs;
  });
  const double euler = std::pow(1 + a / 10, 10), exact = std::exp(a);
  EXPECT_TRUE(torch::allclose(x, x0 * euler, 1e-12, 1e-12));
  EXPECT_NEAR((x - x0 * exact).abs().max().item<double>(), 2.0 * std::abs(exact - euler), 1e-12);
  EXPECT_GT(std::abs(exact - euler), 0.01);  // the error is real, not rounding
  ASSERT_EQ(times.size(), 10u);
  EXPECT_DOUBLE_EQ(times.front(), 0.0);
  EXPECT_NEAR(times.back(), 0.9, 1e-12);
}

TEST(Flow, BetaTimeSamplingMean) {
  at::Generator g = at::detail::createCPUGenerator(11);
  const int64_t n = 200000;
  const torch::Tensor z = sample_beta(n, 1.5, 1.0, g);
  EXPECT_NEAR(z.mean().item<double>(), 0.6, 0.005);  // alpha / (alpha + beta)
  EXPECT_GE(z.min().item<double>(), 0.0);
  EXPECT_LE(z.max().item<double>(), 1.0);
  const torch::Tensor t = sample_time(n, g, 1.5, 1.0, 0.001);
  EXPECT_NEAR(t.mean().item<double>(), 0.999 * (1 - 0.6), 0.005);
  EXPECT_LE(t.max().item<double>(), 0.999 + 1e-6);
  // The Gamma path (beta != 1): Beta(1.5, 2) has mean 1.5 / 3.5.
  EXPECT_NEAR(sample_beta(n, 1.5, 2.0, g).mean().item<double>(), 1.5 / 3.5, 0.005);
  // Seeded: the same draws again.
  at::Generator g1 = at::detail::createCPUGenerator(5), g2 = at::detail::createCPUGenerator(5);
  EXPECT_TRUE(torch::equal(sample_time(100, g1), sample_time(100, g2)));
}

TEST(Flow, DenormalizeInvertsNormalize) {
  const torch::Tensor lo = torch::tensor({-0.00906, -1.1331}), hi = torch::tensor({8.0945, 0.9689});
  const torch::Tensor traj = torch::tensor({{0.0, 0.0}, {8.0945, 0.9689}, {-0.00906, -1.1331}});
  const torch::Tensor n = normalize(traj, lo, hi);
  EXPECT_NEAR(n[1][0].item<double>(), 1.0, 1e-6);
  EXPECT_NEAR(n[2][1].item<double>(), -1.0, 1e-6);
  EXPECT_TRUE(torch::allclose(denormalize(n, lo, hi), traj, 1e-5, 1e-5));
  EXPECT_TRUE(
      torch::equal(clip_trajectory(torch::tensor({-2.0, 0.5, 3.0}), 1.0), torch::tensor({-1.0, 0.5, 1.0})));
}

TEST(Losses, FocalMatchesHandComputedValue) {
  const torch::Tensor logits = torch::tensor({{2.0, 0.0, -1.0}, {0.5, 0.2, 0.1}, {0.0, 1.0, 3.0}});
  const torch::Tensor target = torch::tensor({0, -1, 2}, torch::kLong);
  const torch::Tensor alpha = torch::tensor({0.2, 0.3, 0.5});
  const auto row = [](double a, double b, double c, int y, double al) {
    const double z = std::exp(a) + std::exp(b) + std::exp(c);
    const double p = (y == 0 ? std::exp(a) : y == 1 ? std::exp(b) : std::exp(c)) / z;
    return -al * (1 - p) * (1 - p) * std::log(p);
  };
  const double expected = (row(2, 0, -1, 0, 0.2) + row(0, 1, 3, 2, 0.5)) / 2;  // row 1 has no label
  EXPECT_NEAR(focal_loss(logits, target, alpha, 2.0).item<double>(), expected, 1e-6);
  const double ce = (-std::log(std::exp(2.0) / (std::exp(2.0) + 1 + std::exp(-1.0))) -
                     std::log(std::exp(3.0) / (1 + std::exp(1.0) + std::exp(3.0)))) /
                    2;
  EXPECT_NEAR(cross_entropy_ignore(logits, target).item<double>(), ce, 1e-6);
  // No label at all: 0 (and differentiable).
  const torch::Tensor l = logits.clone().requires_grad_(true);
  const torch::Tensor none = focal_loss(l, torch::full({3}, -1, torch::kLong), alpha);
  EXPECT_EQ(none.item<double>(), 0.0);
  none.backward();
  EXPECT_EQ(l.grad().abs().sum().item<double>(), 0.0);
}

TEST(Losses, AlphaFromCounts) {
  const torch::Tensor a = alpha_from_counts({10, 0, 40});
  // 1/10, 1/1, 1/40 normalised.
  const double s = 0.1 + 1 + 0.025;
  EXPECT_NEAR(a[0].item<double>(), 0.1 / s, 1e-7);
  EXPECT_NEAR(a[1].item<double>(), 1 / s, 1e-7);
  EXPECT_NEAR(a[2].item<double>(), 0.025 / s, 1e-7);
  EXPECT_NEAR(a.sum().item<double>(), 1.0, 1e-6);
}

}  // namespace
}  // namespace dmoe::model
