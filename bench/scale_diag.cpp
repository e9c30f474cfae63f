// scale_diag — why a DQN planner on a large tree gets some pairs wrong, and why its evaluations swing.
// Trains like `train` (same profiles and training options) and, at every periodic evaluation, looks at every
// decision a test rollout needs: each (state s, goal g) on the shortest path of some test pair, with the action
// the tree prescribes. Per bin of remaining distance d(s, g) it writes:
//   decisions, correct   — how many of them the greedy policy gets right
//   flips                — decisions whose right/wrong status changed since the previous evaluation
//   gap_median           — median of Q(s, a*, g) − max_{a≠a*} Q(s, a, g) (negative: wrong)
//   q_bias_mean          — mean of Q(s, a*, g) − V(d), V(d) the value of the shortest path under eq. 8 without
//                          revisits (what the greedy test rollout gets): the learned values' systematic error
//   wrong_up/down/other/unknown — what the wrong argmax is: the parent when the goal is below, a child when
//                          the goal is above, another child when the goal is below, a move into U
//   pairs, pairs_optimal — test pairs whose tree distance falls in the bin, and how many are optimal
// plus, once per evaluation (bin "all"), the share of replayed transitions whose reward is the revisit penalty,
// for moves to the parent and to a child. The tree distances are used for this analysis only, never by the
// learner. Output: one CSV (--out), one JSON summary line on stdout. bench/README.md says how it is used.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "cli_common.h"
#include "lifelong_nav/dqn.h"
#include "lifelong_nav/json.h"
#include "lifelong_nav/profiles.h"

namespace
{
using namespace lifelong_nav;

struct Decision
{
  int state, goal, best, dist;
};

constexpr int kBinWidth = 10;

int binOf(int d)
{
  return (d - 1) / kBinWidth;
}
}  // namespace

int main(int argc, char** argv)
{
  return cli::runTool("scale_diag", [&]() -> int {
    // Training options come from the core's table (resolveConfig, docs/profiles.md), as in `train`.
    const cli::Args args(argc, argv, cli::withOptions({ "map", "profile", "seed", "out" }));
    if (args.helpRequested())
    {
      std::cout << "usage: scale_diag --map FILE [--profile paper|fast (default fast)] [--seed S] --out DIAG.csv\n"
                   "                  [training options]\n"
                   "Training options (override the profile, docs/profiles.md):\n"
                << cli::optionsUsage();
      return 0;
    }
    const TopoMap map = TopoMap::load(args.required("map"));
    const NavMdp mdp(map);
    const DqnConfig c = resolveConfig(args.str("profile", "fast"), map, cli::optionValues(args));
    const uint64_t seed = static_cast<uint64_t>(args.integer("seed", 0, 0, 1LL << 62));
    std::ofstream out(args.required("out"));
    if (!out)
      throw cli::UsageError("cannot write --out " + args.str("out"));

    // Every decision of every test pair's shortest path, once.
    const ShortestPaths dist(map);
    const int S = mdp.numStates(), unknown = map.unknownState();
    std::vector<char> seen(static_cast<size_t>(S) * S, 0);
    std::vector<Decision> decisions;
    int max_d = 1;
    for (int start : mdp.startStates())
      for (int g : map.goals())
      {
        if (start == g)
          continue;
        max_d = std::max(max_d, dist.distance(start, g));
        for (int s : dist.path(start, g))
          if (s != g && !seen[static_cast<size_t>(s) * S + g])
          {
            seen[static_cast<size_t>(s) * S + g] = 1;
            decisions.push_back({s, g, static_cast<int>(dist.firstAction(s, g)), dist.distance(s, g)});
          }
      }
    const int bins = binOf(max_d) + 1;
    // V(d): the return of the shortest path of d steps, eq. 8 without revisits (the greedy test rollout's).
    std::vector<double> value(static_cast<size_t>(max_d) + 1, 0.0);
    value[1] = mdp.rewards().goal;
    for (int d = 2; d <= max_d; ++d)
      value[static_cast<size_t>(d)] = mdp.rewards().step + c.gamma * value[static_cast<size_t>(d) - 1];
    auto parentOf = [&](int s) { return map.parent(s); };

    out << "episode,bin,d_lo,d_hi,decisions,correct,flips,gap_median,q_bias_mean,wrong_up,wrong_down,wrong_other,"
           "wrong_unknown,pairs,pairs_optimal,revisit_share_to_parent,revisit_share_to_child\n";
    DqnAgent agent(mdp, c, seed);
    Trainer trainer(mdp, agent, seed);
    std::vector<char> was_correct(decisions.size(), -1);
    double last_opt = 0.0;
    int evals = 0;
    trainer.setEvalCallback([&](const EvalRecord& er, const EvaluationResult& ev) {
      std::vector<int> n(bins, 0), ok(bins, 0), flips(bins, 0), up(bins, 0), down(bins, 0), other(bins, 0),
          into_u(bins, 0), pairs(bins, 0), pairs_ok(bins, 0);
      std::vector<double> bias(bins, 0.0);
      std::vector<std::vector<float>> gaps(bins);
      for (size_t i = 0; i < decisions.size(); ++i)
      {
        const Decision& dd = decisions[i];
        float q[kNumActions];
        agent.qValues(dd.state, dd.goal, q);
        const int b = binOf(dd.dist);
        const int chosen = static_cast<int>(agent.greedy(dd.state, dd.goal));
        float other_max = -1e30f;
        for (int a = 0; a < kNumActions; ++a)
          if (a != dd.best)
            other_max = std::max(other_max, q[a]);
        gaps[b].push_back(q[dd.best] - other_max);
        bias[b] += q[dd.best] - value[static_cast<size_t>(dd.dist)];
        ++n[b];
        const bool right = chosen == dd.best;
        ok[b] += right;
        if (was_correct[i] >= 0 && was_correct[i] != static_cast<char>(right))
          ++flips[b];
        was_correct[i] = right;
        if (!right)
        {
          const int to = mdp.transition(dd.state, static_cast<Action>(chosen));
          const bool goal_above = mdp.transition(dd.state, static_cast<Action>(dd.best)) == parentOf(dd.state);
          if (to == unknown)
            ++into_u[b];
          else if (to == parentOf(dd.state))
            ++up[b];
          else if (goal_above)
            ++down[b];
          else
            ++other[b];
        }
      }
      for (const PairResult& r : ev.results)
      {
        const int b = binOf(r.shortest_steps);
        ++pairs[b];
        pairs_ok[b] += r.optimal;
      }
      // Revisit-penalty share of the replayed transitions, by direction.
      const ReplayBuffer& rb = agent.replay();
      const float revisit = static_cast<float>(mdp.rewards().revisit);
      long long to_parent = 0, to_parent_rv = 0, to_child = 0, to_child_rv = 0;
      for (size_t i = 0; i < rb.size(); ++i)
      {
        const Transition& t = rb[i];
        if (t.next == unknown || t.done)
          continue;
        if (t.next == parentOf(t.state))
        {
          ++to_parent;
          to_parent_rv += t.reward == revisit;
        }
        else
        {
          ++to_child;
          to_child_rv += t.reward == revisit;
        }
      }
      const double share_p = to_parent ? static_cast<double>(to_parent_rv) / to_parent : 0.0;
      const double share_c = to_child ? static_cast<double>(to_child_rv) / to_child : 0.0;
      for (int b = 0; b < bins; ++b)
      {
        if (n[b] == 0 && pairs[b] == 0)
          continue;
        std::vector<float>& g = gaps[b];
        float med = 0.f;
        if (!g.empty())
        {
          std::nth_element(g.begin(), g.begin() + static_cast<long>(g.size() / 2), g.end());
          med = g[g.size() / 2];
        }
        char line[512];
        std::snprintf(line, sizeof line, "%d,%d,%d,%d,%d,%d,%d,%.5g,%.5g,%d,%d,%d,%d,%d,%d,%.4f,%.4f\n", er.episode, b,
                      b * kBinWidth + 1, (b + 1) * kBinWidth, n[b], ok[b], flips[b], med,
                      n[b] ? bias[b] / n[b] : 0.0, up[b], down[b], other[b], into_u[b], pairs[b], pairs_ok[b],
                      share_p, share_c);
        out << line;
      }
      out.flush();
      last_opt = er.optimal_path_rate;
      ++evals;
      std::fprintf(stderr, "scale_diag: episode %d  optimal %.4f  revisit share parent %.3f child %.3f\n",
                   er.episode, er.optimal_path_rate, share_p, share_c);
    });
    const TrainingRun res = trainer.run();
    JsonObject json;
    json.add("episodes", res.episodes)
        .add("env_steps", static_cast<long long>(res.env_steps))
        .add("wall_s", res.wall_s)
        .add("evals", evals)
        .add("last_optimal_path_rate", last_opt)
        .add("decisions", static_cast<long long>(decisions.size()))
        .add("converged_episode", res.converged_episode);
    std::cout << json.str() << std::endl;
    return 0;
  });
}
