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

// Every decision of every test pair's shortest path, once; max_d the longest test distance.
struct DecisionSet
{
  std::vector<Decision> decisions;
  int max_d = 1;
};

DecisionSet testDecisions(const TopoMap& map, const NavMdp& mdp, const ShortestPaths& dist)
{
  const int S = mdp.numStates();
  std::vector<char> seen(static_cast<size_t>(S) * S, 0);
  DecisionSet set;
  for (int start : mdp.startStates())
    for (int g : map.goals())
    {
      if (start == g)
        continue;
      set.max_d = std::max(set.max_d, dist.distance(start, g));
      for (int s : dist.path(start, g))
        if (s != g && !seen[static_cast<size_t>(s) * S + g])
        {
          seen[static_cast<size_t>(s) * S + g] = 1;
          set.decisions.push_back({s, g, static_cast<int>(dist.firstAction(s, g)), dist.distance(s, g)});
        }
    }
  return set;
}

// V(d): the return of the shortest path of d steps, eq. 8 without revisits (the greedy test rollout's).
std::vector<double> shortestPathValues(const NavMdp& mdp, double gamma, int max_d)
{
  std::vector<double> value(static_cast<size_t>(max_d) + 1, 0.0);
  value[1] = mdp.rewards().goal;
  for (int d = 2; d <= max_d; ++d)
    value[static_cast<size_t>(d)] = mdp.rewards().step + gamma * value[static_cast<size_t>(d) - 1];
  return value;
}

// One evaluation's tallies, per bin of remaining distance (the CSV's columns).
struct BinStats
{
  explicit BinStats(int bins)
    : n(bins, 0), ok(bins, 0), flips(bins, 0), up(bins, 0), down(bins, 0), other(bins, 0), into_u(bins, 0),
      pairs(bins, 0), pairs_ok(bins, 0), bias(bins, 0.0), gaps(bins)
  {}
  std::vector<int> n, ok, flips, up, down, other, into_u, pairs, pairs_ok;
  std::vector<double> bias;
  std::vector<std::vector<float>> gaps;
};

// The greedy policy on every decision; `was_correct` (-1 before the first evaluation) carries each decision's
// status from one evaluation to the next, for the flips.
void scoreDecisions(const DqnAgent& agent, const NavMdp& mdp, const TopoMap& map,
                    const std::vector<Decision>& decisions, const std::vector<double>& value,
                    std::vector<char>& was_correct, BinStats& st)
{
  const int unknown = map.unknownState();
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
    st.gaps[b].push_back(q[dd.best] - other_max);
    st.bias[b] += q[dd.best] - value[static_cast<size_t>(dd.dist)];
    ++st.n[b];
    const bool right = chosen == dd.best;
    st.ok[b] += right;
    if (was_correct[i] >= 0 && was_correct[i] != static_cast<char>(right))
      ++st.flips[b];
    was_correct[i] = right;
    if (!right)
    {
      const int to = mdp.transition(dd.state, static_cast<Action>(chosen));
      const bool goal_above = mdp.transition(dd.state, static_cast<Action>(dd.best)) == map.parent(dd.state);
      if (to == unknown)
        ++st.into_u[b];
      else if (to == map.parent(dd.state))
        ++st.up[b];
      else if (goal_above)
        ++st.down[b];
      else
        ++st.other[b];
    }
  }
}

void countPairs(const EvaluationResult& ev, BinStats& st)
{
  for (const PairResult& r : ev.results)
  {
    const int b = binOf(r.shortest_steps);
    ++st.pairs[b];
    st.pairs_ok[b] += r.optimal;
  }
}

// Revisit-penalty share of the replayed transitions, by direction.
struct RevisitShares
{
  double to_parent = 0.0, to_child = 0.0;
};

RevisitShares revisitShares(const ReplayBuffer& rb, const NavMdp& mdp, const TopoMap& map)
{
  const int unknown = map.unknownState();
  const float revisit = static_cast<float>(mdp.rewards().revisit);
  long long to_parent = 0, to_parent_rv = 0, to_child = 0, to_child_rv = 0;
  for (size_t i = 0; i < rb.size(); ++i)
  {
    const Transition& t = rb[i];
    if (t.next == unknown || t.done)
      continue;
    if (t.next == map.parent(t.state))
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
  RevisitShares shares;
  shares.to_parent = to_parent ? static_cast<double>(to_parent_rv) / to_parent : 0.0;
  shares.to_child = to_child ? static_cast<double>(to_child_rv) / to_child : 0.0;
  return shares;
}

// The CSV rows of one evaluation: one per bin that has a decision or a test pair.
void writeBins(std::ostream& out, int episode, BinStats& st, const RevisitShares& shares)
{
  const int bins = static_cast<int>(st.n.size());
  for (int b = 0; b < bins; ++b)
  {
    if (st.n[b] == 0 && st.pairs[b] == 0)
      continue;
    std::vector<float>& g = st.gaps[b];
    float med = 0.f;
    if (!g.empty())
    {
      std::nth_element(g.begin(), g.begin() + static_cast<long>(g.size() / 2), g.end());
      med = g[g.size() / 2];
    }
    char line[512];
    std::snprintf(line, sizeof line, "%d,%d,%d,%d,%d,%d,%d,%.5g,%.5g,%d,%d,%d,%d,%d,%d,%.4f,%.4f\n", episode, b,
                  b * kBinWidth + 1, (b + 1) * kBinWidth, st.n[b], st.ok[b], st.flips[b], med,
                  st.n[b] ? st.bias[b] / st.n[b] : 0.0, st.up[b], st.down[b], st.other[b], st.into_u[b], st.pairs[b],
                  st.pairs_ok[b], shares.to_parent, shares.to_child);
    out << line;
  }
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

    const ShortestPaths dist(map);
    const DecisionSet set = testDecisions(map, mdp, dist);
    const int bins = binOf(set.max_d) + 1;
    const std::vector<double> value = shortestPathValues(mdp, c.gamma, set.max_d);

    out << "episode,bin,d_lo,d_hi,decisions,correct,flips,gap_median,q_bias_mean,wrong_up,wrong_down,wrong_other,"
           "wrong_unknown,pairs,pairs_optimal,revisit_share_to_parent,revisit_share_to_child\n";
    DqnAgent agent(mdp, c, seed);
    Trainer trainer(mdp, agent, seed);
    std::vector<char> was_correct(set.decisions.size(), -1);
    double last_opt = 0.0;
    int evals = 0;
    trainer.setEvalCallback([&](const EvalRecord& er, const EvaluationResult& ev) {
      BinStats st(bins);
      scoreDecisions(agent, mdp, map, set.decisions, value, was_correct, st);
      countPairs(ev, st);
      const RevisitShares shares = revisitShares(agent.replay(), mdp, map);
      writeBins(out, er.episode, st, shares);
      out.flush();
      last_opt = er.optimal_path_rate;
      ++evals;
      std::fprintf(stderr, "scale_diag: episode %d  optimal %.4f  revisit share parent %.3f child %.3f\n",
                   er.episode, er.optimal_path_rate, shares.to_parent, shares.to_child);
    });
    const TrainingRun res = trainer.run();
    JsonObject json;
    json.add("episodes", res.episodes)
        .add("env_steps", static_cast<long long>(res.env_steps))
        .add("wall_s", res.wall_s)
        .add("evals", evals)
        .add("last_optimal_path_rate", last_opt)
        .add("decisions", static_cast<long long>(set.decisions.size()))
        .add("converged_episode", res.converged_episode);
    std::cout << json.str() << std::endl;
    return 0;
  });
}
