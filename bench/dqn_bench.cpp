// dqn_bench — trainer throughput on the maze-size network (126 → 190 → 190 → 4, batch 32), one thread, in the build
// it was compiled in (bench/run_bench.sh builds it once per instruction set, docs/bench.md).
//   dqn_bench [SECONDS] [--rollout MAP MODEL]
// Prints one JSON line: how the library was built, the update rate of both profiles' update rules (with every
// hand-written kernel of the build, with the Eigen twins alone, and without each kernel in turn: the margin each
// kernel earns), Eigen's SGEMM rate for the update's own products, a naive dense Eigen update, this build's packet
// multiply-add peak, the training loop's env steps/s and, with --rollout, the planner's greedy rollout time.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/kernels.h"
#include "lifelong_nav/model_file.h"
#include "lifelong_nav/planner.h"
#include "lifelong_nav/profiles.h"

namespace
{
using namespace lifelong_nav;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0)
{
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double threadCpuSeconds()
{
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// Rates (units/s) of `step` over 0.25-s windows within `seconds`: `wall` is the best window by the clock, the
// closest a shared machine gets to an idle core; `cpu` the best window by this thread's CPU time, which leaves out
// the time other processes held the core (not the caches they left cold). `step` does `per_call` units per call.
struct Rate
{
  double wall = 0.0, cpu = 0.0;
};

template <typename F>
Rate bestRate(double seconds, F step, double per_call = 1.0)
{
  Rate best;
  const auto t0 = Clock::now();
  do
  {
    int64_t n = 0;
    const auto w0 = Clock::now();
    const double c0 = threadCpuSeconds();
    while (since(w0) < 0.25)
    {
      step();
      ++n;
    }
    const double wall = since(w0), cpu = threadCpuSeconds() - c0;
    best.wall = std::max(best.wall, n * per_call / wall);
    if (cpu > 0.0)
      best.cpu = std::max(best.cpu, n * per_call / cpu);
  } while (since(t0) < seconds);
  return best;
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

// An agent of `c` with a replay buffer of 50 000 random transitions and 200 warm-up updates.
std::unique_ptr<DqnAgent> filledAgent(const NavMdp& mdp, DqnConfig c, Rng& rng)
{
  c.replay_capacity = 100000;
  auto agent = std::make_unique<DqnAgent>(mdp, c, 1);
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
    agent->remember(t);
  }
  for (int i = 0; i < 200; ++i)
    agent->update(rng);
  return agent;
}

Rate updateRate(const NavMdp& mdp, const DqnConfig& c, double seconds)
{
  Rng rng(7);
  auto agent = filledAgent(mdp, c, rng);
  return bestRate(seconds, [&]() {
    for (int i = 0; i < 50; ++i)
      agent->update(rng);
  }, 50);
}

// Paper-rule updates/s under each kernel setting, measured in interleaved rounds so that a change in the machine's
// load hits every setting alike. Returns one rate per setting.
std::vector<Rate> updateRates(const NavMdp& mdp, const DqnConfig& c, const std::vector<unsigned>& settings,
                              double seconds)
{
  Rng rng(7);
  auto agent = filledAgent(mdp, c, rng);
  std::vector<Rate> best(settings.size());
  const int rounds = 4;
  for (int r = 0; r < rounds; ++r)
    for (size_t i = 0; i < settings.size(); ++i)
    {
      setHandKernels(settings[i]);
      const Rate one = bestRate(seconds / rounds, [&]() {
        for (int k = 0; k < 50; ++k)
          agent->update(rng);
      }, 50);
      best[i].wall = std::max(best[i].wall, one.wall);
      best[i].cpu = std::max(best[i].cpu, one.cpu);
    }
  setHandKernels(compiledHandKernels());
  return best;
}

// A dense-input update done the obvious way (what the "naive dense Eigen" figure refers to), with the same
// flags: dense one-hot inputs, dense first layer forward and backward, separate s and s' passes, dense Adam.
Rate denseReferenceRate(int n, int h, int B, double seconds)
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
  return bestRate(seconds, once);
}

// Eigen's SGEMM rate, GFLOP/s, for the products of one paper update on the h = 190, batch B network: the forward of
// 2B columns W2·H1, dW2 = D2·H1ᵀ and D1 = W2ᵀ·D2; and for the single shape h×h · h×B.
void sgemmRates(int h, int B, double seconds, Rate& update_shapes, Rate& square)
{
  using M = Eigen::MatrixXf;
  M W2 = M::Random(h, h), H1 = M::Random(h, 2 * B), H2(h, 2 * B), D2 = M::Random(h, B), G(h, h), D1(h, B);
  const double flops = 2.0 * h * h * (2 * B + B + B);
  update_shapes = bestRate(seconds, [&]() {
    H2.noalias() = W2 * H1;
    G.noalias() = D2 * H1.leftCols(B).transpose();
    D1.noalias() = W2.transpose() * D2;
    W2(0, 0) = H2(1, 1) * 1e-9f + G(2, 2) * 1e-9f + D1(3, 3) * 1e-9f;
  }, flops / 1e9);
  M A = M::Random(h, h), Bm = M::Random(h, B), C(h, B);
  square = bestRate(seconds, [&]() {
    C.noalias() = A * Bm;
    Bm(0, 0) = C(1, 1) * 1e-9f;
  }, 2.0 * h * h * B / 1e9);
}

// This build's multiply-add peak, float32 GFLOP/s on one core: 12 independent chains of Eigen's widest packet
// multiply-add (one fused instruction where the build has FMA; a multiply and an add in the x86-64 baseline). In
// the native build of an AVX-512 machine this is the machine's FMA peak. On a shared virtual machine it moves with
// the host's load and clock, so the report prints it beside the rates it explains.
__attribute__((noinline)) Rate packetPeakGflops(double seconds)
{
  using Eigen::internal::pmadd;
  using Eigen::internal::pset1;
  using Packet = Eigen::internal::packet_traits<float>::type;
  constexpr int kLanes = Eigen::internal::packet_traits<float>::size;
  // Named accumulators: an array would be kept in memory and the loop would measure store forwarding instead.
  Packet a0 = pset1<Packet>(1.000f), a1 = pset1<Packet>(1.001f), a2 = pset1<Packet>(1.002f),
         a3 = pset1<Packet>(1.003f), a4 = pset1<Packet>(1.004f), a5 = pset1<Packet>(1.005f),
         a6 = pset1<Packet>(1.006f), a7 = pset1<Packet>(1.007f), a8 = pset1<Packet>(1.008f),
         a9 = pset1<Packet>(1.009f), a10 = pset1<Packet>(1.010f), a11 = pset1<Packet>(1.011f);
  const Packet x = pset1<Packet>(0.9999999f), y = pset1<Packet>(1e-9f);
  const int64_t n = 2000000;
  const Rate rate = bestRate(seconds, [&]() {
    for (int64_t k = 0; k < n; ++k)
    {
      a0 = pmadd(a0, x, y);
      a1 = pmadd(a1, x, y);
      a2 = pmadd(a2, x, y);
      a3 = pmadd(a3, x, y);
      a4 = pmadd(a4, x, y);
      a5 = pmadd(a5, x, y);
      a6 = pmadd(a6, x, y);
      a7 = pmadd(a7, x, y);
      a8 = pmadd(a8, x, y);
      a9 = pmadd(a9, x, y);
      a10 = pmadd(a10, x, y);
      a11 = pmadd(a11, x, y);
#if defined(__x86_64__)
      asm volatile("" : "+x"(a0), "+x"(a1), "+x"(a2), "+x"(a3), "+x"(a4), "+x"(a5), "+x"(a6), "+x"(a7), "+x"(a8),
                   "+x"(a9), "+x"(a10), "+x"(a11));
#endif
    }
  }, 2.0 * kLanes * 12 * n / 1e9);
  const float sink = Eigen::internal::predux(a0) + Eigen::internal::predux(a11);
  return sink == 12345.f ? Rate{} : rate;  // keeps the chains alive without a barrier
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

// The planner's greedy rollout exactly as plan_route, evaluate and the planner node run it: RoutePlanner::route, the
// core's one rollout() over greedyPolicy(), one Mlp::predict per step.
int greedyRollout(const RoutePlanner& planner, int start, int goal)
{
  const Rollout r = planner.route(start, goal);
  return r.success() ? r.steps : -r.steps;
}

// Greedy rollouts of every (start, goal) pair of the map with the model: µs per rollout and per step (one predict
// each), best window, with the build's kernels and with the Eigen twins alone.
std::string rolloutJson(const std::string& map_path, const std::string& model_path, double seconds)
{
  const auto map_ptr = std::make_shared<const TopoMap>(TopoMap::load(map_path));
  const TopoMap& map = *map_ptr;
  const auto planner = RoutePlanner::load(map_ptr, model_path);
  const NavMdp& mdp = planner->mdp();
  std::vector<std::pair<int, int>> pairs;
  for (int s : mdp.startStates())
    for (int g : map.goals())
      if (s != g)
        pairs.emplace_back(s, g);
  int64_t steps = 0, successes = 0;
  for (const auto& p : pairs)
  {
    const int r = greedyRollout(*planner, p.first, p.second);
    steps += r < 0 ? -r : r;
    successes += r > 0;
  }
  auto all = [&]() {
    for (const auto& p : pairs)
      greedyRollout(*planner, p.first, p.second);
  };
  JsonObject j;
  j.add("map", map.name())
      .add("model", model_path)
      .add("hidden", planner->info().shape.hidden)
      .add("pairs", static_cast<int>(pairs.size()))
      .add("successes", static_cast<int>(successes))
      .add("steps_per_rollout", static_cast<double>(steps) / pairs.size());
  const unsigned compiled = compiledHandKernels();
  for (unsigned setting : {compiled, 0u})
  {
    setHandKernels(setting);
    const Rate rollouts_per_s = bestRate(seconds, all, static_cast<double>(pairs.size()));
    const std::string suffix = setting == compiled ? "" : "_eigen";
    const double steps_per_rollout = static_cast<double>(steps) / pairs.size();
    j.add("us_per_rollout" + suffix, 1e6 / rollouts_per_s.wall)
        .add("us_per_step" + suffix, 1e6 / rollouts_per_s.wall / steps_per_rollout)
        .add("cpu_us_per_rollout" + suffix, 1e6 / rollouts_per_s.cpu);
    if (compiled == 0)
      break;
  }
  setHandKernels(compiled);
  return j.str();
}
}  // namespace

double loadAverage()
{
  double la[1] = {-1.0};
  return getloadavg(la, 1) == 1 ? la[0] : -1.0;
}

namespace
{
struct Options
{
  double seconds = 2.0;
  std::string rollout_map, rollout_model;
};

// False on a bad command line, once the usage is printed.
bool parseOptions(int argc, char** argv, Options& o)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--rollout" && i + 2 < argc)
    {
      o.rollout_map = argv[++i];
      o.rollout_model = argv[++i];
    }
    else if (a.find_first_not_of("0123456789.") == std::string::npos)
      o.seconds = std::atof(a.c_str());
    else
    {
      std::cerr << "usage: dqn_bench [SECONDS] [--rollout MAP MODEL]" << std::endl;
      return false;
    }
  }
  return true;
}

// Both profiles on the maze-size network; the fast rule also at batch 32.
struct Configs
{
  DqnConfig paper, fast, fast32;
};

Configs benchConfigs(const TopoMap& map)
{
  Configs c{paperProfile(map), fastProfile(map), DqnConfig()};
  c.paper.hidden = 190;
  c.fast.hidden = 190;
  c.fast32 = c.fast;
  c.fast32.batch_size = 32;
  return c;
}

// Paper rule: every compiled kernel, none (Eigen), and every kernel an update uses but one, in interleaved rounds
// (predict's kernel serves action selection and the planner; the rollout measures it).
struct KernelSettings
{
  unsigned compiled = 0;
  std::vector<unsigned> settings;     ///< compiled; with kernels also none, then compiled less each of single_bits
  std::vector<unsigned> single_bits;  ///< the kernel settings[2 + i] leaves out
};

KernelSettings kernelSettings()
{
  KernelSettings k;
  k.compiled = compiledHandKernels();
  k.settings.push_back(k.compiled);
  if (k.compiled)
  {
    k.settings.push_back(0u);
    for (unsigned bit = 1; bit <= k.compiled; bit <<= 1)
      if ((k.compiled & bit) && bit != kKernelPredict)
      {
        k.single_bits.push_back(bit);
        k.settings.push_back(k.compiled & ~bit);
      }
  }
  return k;
}

struct Measurements
{
  std::vector<Rate> paper;  ///< one per KernelSettings::settings
  Rate fast32, fast, sgemm_update, sgemm_square, dense, peak;
  double env_steps_per_s = 0.0, loop_updates_per_s = 0.0;
};

Measurements measure(const NavMdp& mdp, const Configs& c, const KernelSettings& k, double seconds)
{
  Measurements m;
  m.paper = updateRates(mdp, c.paper, k.settings, seconds * 3.0);
  m.fast32 = updateRate(mdp, c.fast32, seconds);
  m.fast = updateRate(mdp, c.fast, seconds);
  sgemmRates(190, 32, seconds, m.sgemm_update, m.sgemm_square);
  m.dense = denseReferenceRate(mdp.inputSize(), 190, 32, seconds);
  m.peak = packetPeakGflops(seconds);
  m.env_steps_per_s = envStepRate(mdp, c.paper, m.loop_updates_per_s, 3000);
  return m;
}

// The JSON line; `rollout` ("" without --rollout) is rolloutJson's object.
std::string reportJson(const TopoMap& map, const Configs& c, const KernelSettings& k, const Measurements& m,
                       const std::string& rollout, double load_start, double seconds)
{
  // Flops of one paper update: 4 products of h×h×B (forward s and s', backward dW2 and dH1) dominate.
  const double flops_per_update = 4.0 * 2.0 * 190 * 190 * 32;
  JsonObject without_wall, without_cpu;
  for (size_t i = 0; i < k.single_bits.size(); ++i)
  {
    without_wall.add(handKernelNames(k.single_bits[i]), m.paper[2 + i].wall);
    without_cpu.add(handKernelNames(k.single_bits[i]), m.paper[2 + i].cpu);
  }
  const Rate eigen_only = k.compiled ? m.paper[1] : m.paper[0];
  // Each rate twice: `..._per_s` by the wall clock (the figure the targets are judged on), `..._per_cpu_s` by this
  // thread's CPU time (robust to other processes sharing the core).
  JsonObject j;
  j.add("build", dqnBuildDescription())
      .add("hand_kernels", handKernelNames(k.compiled))
      .add("eigen_simd", eigenSimd())
      .add("network", "126-190-190-4")
      .add("states", map.numStates())
      .add("goals", map.numGoals())
      .add("batch", 32)
      .add("paper_updates_per_s", m.paper[0].wall)
      .add("paper_updates_per_cpu_s", m.paper[0].cpu)
      .add("paper_updates_per_s_eigen_only", eigen_only.wall)
      .add("paper_updates_per_cpu_s_eigen_only", eigen_only.cpu)
      .raw("paper_updates_per_s_without_kernel", without_wall.str())
      .raw("paper_updates_per_cpu_s_without_kernel", without_cpu.str())
      .add("fast_rule_batch32_updates_per_s", m.fast32.wall)
      .add("fast_rule_batch32_updates_per_cpu_s", m.fast32.cpu)
      .add("fast_updates_per_s", m.fast.wall)
      .add("fast_updates_per_cpu_s", m.fast.cpu)
      .add("fast_batch", c.fast.batch_size)
      .add("dense_reference_updates_per_s", m.dense.wall)
      .add("dense_reference_updates_per_cpu_s", m.dense.cpu)
      .add("sgemm_update_shapes_gflops", m.sgemm_update.wall)
      .add("sgemm_update_shapes_cpu_gflops", m.sgemm_update.cpu)
      .add("sgemm_190x190x32_gflops", m.sgemm_square.wall)
      .add("sgemm_190x190x32_cpu_gflops", m.sgemm_square.cpu)
      .add("packet_peak_gflops", m.peak.wall)
      .add("packet_peak_cpu_gflops", m.peak.cpu)
      .add("paper_update_gflops", m.paper[0].wall * flops_per_update / 1e9)
      .add("paper_update_cpu_gflops", m.paper[0].cpu * flops_per_update / 1e9)
      .add("training_loop_env_steps_per_s", m.env_steps_per_s)
      .add("training_loop_updates_per_s", m.loop_updates_per_s)
      .add("load_average_start", load_start)
      .add("load_average_end", loadAverage())
      .add("seconds_per_measurement", seconds)
      .add("rate_statistic", "best 0.25 s window");
  if (!rollout.empty())
    j.raw("rollout", rollout);
  return j.str();
}
}  // namespace

int main(int argc, char** argv)
{
  const double load_start = loadAverage();
  Options options;
  if (!parseOptions(argc, argv, options))
    return 2;
  const TopoMap map = TopoMap::fromYaml(syntheticMap(107, 18, 11), "synthetic maze-size map");
  const NavMdp mdp(map);
  const Configs configs = benchConfigs(map);
  const KernelSettings kernels = kernelSettings();
  const Measurements measured = measure(mdp, configs, kernels, options.seconds);
  const std::string rollout =
      options.rollout_map.empty() ? "" : rolloutJson(options.rollout_map, options.rollout_model, options.seconds);
  std::cout << reportJson(map, configs, kernels, measured, rollout, load_start, options.seconds) << std::endl;
  return 0;
}
