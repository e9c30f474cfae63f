# Recipe `fast` (ours, docs/dqn.md "Profile fast"): the paper's MDP and network family with hindsight relabelling,
# safe exploration, lazy Adam and a stop at the first evaluation with every test pair optimal.
name: fast
base: paper
her: -1                 # every stored move also for every other goal: what makes this recipe work (ablation)
explore-safe: 1         # random actions skip moves already seen to end in U
sparse-adam: 1
lr: 0.002
batch: 64
# Every env step stores |G| + 1 transitions and an exploring episode can last |S| steps: keep 64 such episodes.
replay: {of: relabelled_episode, times: 64, min: 200000}
learning-starts: 256
# An upper bound (the run stops when every pair is optimal); the paper's count grows as |S|^1.64.
episodes: {of: paper_episodes, divide: 4, min: 1000, max: 15000}
epsilon-episodes: {of: episodes, divide: 10, min: 200}
eval-every: {of: states, min: 20}
stop-when-optimal: 1
# On maps of 200 states or more the recipe is fast_large (docs/dqn.md, "Large maps"); train prints which and why.
large-maps: {states: 200, recipe: fast_large}
# On a graph map (docs/map_format.md, "Graph maps") the recipe is fast_graph, whatever its size: fast_large's return
# bound counts unit steps and does not hold where steps last their edge's length.
graph-maps: {recipe: fast_graph}
