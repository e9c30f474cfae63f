// dqn_bench — trainer throughput on the maze-size network (126 → 190 → 190 → 4, batch 32), one thread.
// Prints one JSON line: the DQN update rate of both profiles' update rules, env steps/s of the training loop,
// and the machine's dense SGEMM rate for the same shapes with a naive dense-input update as the reference.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/profiles.h"

namespace
{
using namespace lifelong_nav;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0)
{
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A random ternary tree with `nodes` real nodes and `dests` leaf destinations (maze-sized by default).
std::string syntheticMap(int nodes, int dests, uint64_t seed)
{
  Rng rng(seed);
  std::vector<std::array<int, 3>> kids(1, {{-1, -1, -1}});
  std::vector<int> parent(1, -1), branch(1, 0);
  while (static_cast<int>(kids.size()) < nodes)
  {
    const int p = static_cast<int>(rng.below(static_cast<uint32_t>(kids.size())));
    const int b = static_cast<int>(rng.below(3));
    if (kids[p][b] >= 0)
      continue;
    kids[p][b] = static_cast<int>(kids.size());
    kids.push_back({{-1, -1, -1}});
    parent.push_back(p);
    branch.push_back(b);
  }
  std::vector<int> leaves;
  for (int i = 1; i < nodes; ++i)
    if (kids[i][0] < 0 && kids[i][1] < 0 && kids[i][2] < 0)
      leaves.push_back(i);
  std::vector<char> dest(nodes, 0);
  for (int k = 0; k < dests && k < static_cast<int>(leaves.size()); ++k)
    dest[leaves[k]] = 1;
  static const char* br[] = {"left", "right", "forward"};
  std::ostringstream y;
  y << "name: synthetic\nframe_id: map\nnodes:\n  - {name: Home, kind: home, x: 0.0, y: 0.0}\n";
  for (int i = 1; i < nodes; ++i)
    y << "  - {name: N" << i << ", kind: " << (dest[i] ? "destination" : "waypoint") << ", x: " << i
      << ".0, y: 0.0, parent: " << (parent[i] == 0 ? std::string("Home") : "N" + std::to_string(parent[i]))
      << ", branch: " << br[branch[i]] << "}\n";
  return y.str();
}

double updateRate(const NavMdp& mdp, DqnConfig c, double seconds)
{
  c.replay_capacity = 100000;
  DqnAgent agent(mdp, c, 1);
  Rng rng(7);
  const int S = mdp.numStates();
  const std::vector<int>& goals = mdp.map().goals();
  for (int i = 0; i < 50000; ++i)
  {
    Transition t;
    t.state = static_cast<int>(rng.below(static_cast<uint32_t>(S - 1)));
    t.goal = goals[rng.below(static_cast<uint32_t>(goals.size()))];
    t.action = static_cast<uint8_t>(rng.below(4));
    t.next = mdp.transition(t.state, static_cast<Action>(t.action));
    t.done = t.next == t.goal || t.next == S - 1;
    t.reward = t.next == t.goal ? 100.f : (t.next == S - 1 ? -100.f : -1.f);
    agent.remember(t);
  }
  for (int i = 0; i < 200; ++i)
    agent.update(rng);
  // Best 0.25-s window: on a shared machine the best window is the closest to an idle core.
  double best = 0.0;
  const auto t0 = Clock::now();
  while (since(t0) < seconds)
  {
    int64_t n = 0;
    const auto w0 = Clock::now();
    while (since(w0) < 0.25)
    {
      for (int i = 0; i < 50; ++i)
        agent.update(rng);
      n += 50;
    }
    best = std::max(best, n / since(w0));
  }
  return best;
}

// A dense-input update done the obvious way (what the "naive dense Eigen" figure refers to), with the same
// flags: dense one-hot inputs, dense first layer forward and backward, separate s and s' passes, dense Adam.
double denseReferenceRate(int n, int h, int B, double seconds, double& gflops)
{
  using M = Eigen::MatrixXf;
  M W1 = M::Random(h, n), W2 = M::Random(h, h), W3 = M::Random(4, h);
  Eigen::VectorXf b1 = Eigen::VectorXf::Zero(h), b2 = b1, b3 = Eigen::VectorXf::Zero(4);
  M X = M::Zero(n, B), X2 = M::Zero(n, B);
  for (int b = 0; b < B; ++b)
  {
    X(b % n, b) = 1.f;
    X((b * 7 + 3) % n, b) = 1.f;
    X2((b * 5 + 1) % n, b) = 1.f;
  }
  M mW1 = M::Zero(h, n), vW1 = mW1, mW2 = M::Zero(h, h), vW2 = mW2;
  auto once = [&]() {
    M a1 = ((W1 * X2).colwise() + b1).cwiseMax(0.f);
    M a2 = ((W2 * a1).colwise() + b2).cwiseMax(0.f);
    M qn = (W3 * a2).colwise() + b3;
    M h1 = ((W1 * X).colwise() + b1).cwiseMax(0.f);
    M h2 = ((W2 * h1).colwise() + b2).cwiseMax(0.f);
    M q = (W3 * h2).colwise() + b3;
    M dq = (q - qn) * (1.f / B);
    M gW3 = dq * h2.transpose();
    M d2 = (W3.transpose() * dq).cwiseProduct((h2.array() > 0.f).matrix().cast<float>());
    M gW2 = d2 * h1.transpose();
    M d1 = (W2.transpose() * d2).cwiseProduct((h1.array() > 0.f).matrix().cast<float>());
    M gW1 = d1 * X.transpose();
    mW1 = 0.9f * mW1 + 0.1f * gW1;
    vW1 = 0.999f * vW1 + 0.001f * gW1.cwiseAbs2();
    W1.array() -= 0.001f * mW1.array() / (vW1.array().sqrt() + 1e-7f);
    mW2 = 0.9f * mW2 + 0.1f * gW2;
    vW2 = 0.999f * vW2 + 0.001f * gW2.cwiseAbs2();
    W2.array() -= 0.001f * mW2.array() / (vW2.array().sqrt() + 1e-7f);
    W3 -= 0.001f * gW3;
  };
  for (int i = 0; i < 50; ++i)
    once();
  double rate = 0.0;
  auto t0 = Clock::now();
  while (since(t0) < seconds)
  {
    int64_t k = 0;
    const auto w0 = Clock::now();
    while (since(w0) < 0.25)
    {
      once();
      ++k;
    }
    rate = std::max(rate, k / since(w0));
  }
  // Pure SGEMM rate for the hidden layer shape (h×h times h×B), the reference ceiling.
  M A = M::Random(h, h), Bm = M::Random(h, B), C(h, B);
  gflops = 0.0;
  t0 = Clock::now();
  while (since(t0) < seconds)
  {
    int64_t g = 0;
    const auto w0 = Clock::now();
    while (since(w0) < 0.25)
    {
      for (int i = 0; i < 100; ++i)
      {
        C.noalias() = A * Bm;
        Bm(0, 0) = C(1, 1) * 1e-9f;
      }
      g += 100;
    }
    gflops = std::max(gflops, 2.0 * h * h * B * g / since(w0) / 1e9);
  }
  return rate;
}

// The core's AVX-512 fused multiply-add rate at this moment, float32 GFLOP/s (12 independent chains); -1 without
// AVX-512. On a shared virtual machine it varies with the host's load and clock (3.9-6.8 G FMA/s seen on one
// day), so the report prints it beside the rates it explains.
__attribute__((noinline)) double fmaPeakGflops(double seconds)
{
#if defined(__AVX512F__)
  // Named accumulators: an array would be kept in memory and the loop would measure store forwarding instead.
  __m512 a0 = _mm512_set1_ps(1.000f), a1 = _mm512_set1_ps(1.001f), a2 = _mm512_set1_ps(1.002f),
         a3 = _mm512_set1_ps(1.003f), a4 = _mm512_set1_ps(1.004f), a5 = _mm512_set1_ps(1.005f),
         a6 = _mm512_set1_ps(1.006f), a7 = _mm512_set1_ps(1.007f), a8 = _mm512_set1_ps(1.008f),
         a9 = _mm512_set1_ps(1.009f), a10 = _mm512_set1_ps(1.010f), a11 = _mm512_set1_ps(1.011f);
  const __m512 x = _mm512_set1_ps(0.9999999f), y = _mm512_set1_ps(1e-9f);
  double best = 0.0;
  const auto t0 = Clock::now();
  while (since(t0) < seconds)
  {
    const auto w0 = Clock::now();
    const int64_t n = 2000000;
    for (int64_t k = 0; k < n; ++k)
    {
      a0 = _mm512_fmadd_ps(a0, x, y);
      a1 = _mm512_fmadd_ps(a1, x, y);
      a2 = _mm512_fmadd_ps(a2, x, y);
      a3 = _mm512_fmadd_ps(a3, x, y);
      a4 = _mm512_fmadd_ps(a4, x, y);
      a5 = _mm512_fmadd_ps(a5, x, y);
      a6 = _mm512_fmadd_ps(a6, x, y);
      a7 = _mm512_fmadd_ps(a7, x, y);
      a8 = _mm512_fmadd_ps(a8, x, y);
      a9 = _mm512_fmadd_ps(a9, x, y);
      a10 = _mm512_fmadd_ps(a10, x, y);
      a11 = _mm512_fmadd_ps(a11, x, y);
      asm volatile("" : "+v"(a0), "+v"(a1), "+v"(a2), "+v"(a3), "+v"(a4), "+v"(a5), "+v"(a6), "+v"(a7), "+v"(a8),
                   "+v"(a9), "+v"(a10), "+v"(a11));
    }
    best = std::max(best, 2.0 * 16 * 12 * n / since(w0) / 1e9);
  }
  return best;
#else
  (void)seconds;
  return -1.0;
#endif
}

double envStepRate(const NavMdp& mdp, const DqnConfig& base, double& updates_per_s, int episodes)
{
  DqnConfig c = base;
  c.episodes = episodes;
  DqnAgent agent(mdp, c, 3);
  Trainer trainer(mdp, agent, 3);
  const TrainingRun r = trainer.run();
  updates_per_s = r.updates / r.wall_s;
  return r.env_steps / r.wall_s;
}
}  // namespace

int main(int argc, char** argv)
{
  const double seconds = argc > 1 ? std::atof(argv[1]) : 2.0;
  const TopoMap map = TopoMap::fromYaml(syntheticMap(107, 18, 11), "synthetic maze-size map");
  const NavMdp mdp(map);
  DqnConfig paper = paperProfile(map);
  paper.hidden = 190;
  DqnConfig fast = fastProfile(map);
  fast.hidden = 190;
  DqnConfig fast32 = fast;
  fast32.batch_size = 32;
  const double paper_rate = updateRate(mdp, paper, seconds);
  const double fast32_rate = updateRate(mdp, fast32, seconds);
  const double fast_rate = updateRate(mdp, fast, seconds);
  double gflops = 0.0;
  const double dense = denseReferenceRate(mdp.inputSize(), 190, 32, seconds, gflops);
  const double fma_gflops = fmaPeakGflops(seconds / 2);
  double loop_updates = 0.0;
  const double env = envStepRate(mdp, paper, loop_updates, 3000);
  // Flops of one paper update: 4 GEMMs of h×h×B (forward s and s', backward dW2 and dH1) dominate.
  const double flops_per_update = 4.0 * 2.0 * 190 * 190 * 32;
  lifelong_nav::JsonObject j;
  j.add("network", "126-190-190-4")
      .add("states", map.numStates())
      .add("goals", map.numGoals())
      .add("batch", 32)
      .add("paper_updates_per_s", paper_rate)
      .add("fast_rule_batch32_updates_per_s", fast32_rate)
      .add("fast_updates_per_s", fast_rate)
      .add("fast_batch", fast.batch_size)
      .add("dense_reference_updates_per_s", dense)
      .add("sgemm_190x190x32_gflops", gflops)
      .add("fma_peak_gflops", fma_gflops)
      .add("paper_update_gflops", paper_rate * flops_per_update / 1e9)
      .add("training_loop_env_steps_per_s", env)
      .add("training_loop_updates_per_s", loop_updates)
      .add("seconds_per_measurement", seconds)
      .add("rate_statistic", "best 0.25 s window");
  std::cout << j.str() << std::endl;
  return 0;
}
