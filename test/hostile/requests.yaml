# Hostile train and update_map requests against a running planner and transfer manager (test/planner_hostile.test,
# README.md here). Each must end within `within_s` wall seconds with the outcome given and its words in the message;
# none may swap, and no stored map, model or record may change. `{chain N}` is a valid chain map of N nodes the test
# writes into the manager's map folder; `{state_maps}` is that folder.
train:
  - goal: {options: ['replay=1000000000']}
    words: ["would need at least"]
  - goal: {episodes: 4294967295}
    words: ["out of range"]
  - goal: {episodes: 2147483648}
    words: ["out of range"]
  - goal: {map: "{chain 2000}", episodes: 1}
    words: ["2000 nodes", "more than the 1200"]
  - goal: {map: "/etc/passwd"}
    words: ["not in the maps folder"]
  - goal: {options: ['replay=-1']}
    words: ["replay"]
  - goal: {variant: "beta-decay", options: ['hidden=100000000']}
    words: ["hidden"]
update_map:
  - request: {yaml_text: "{chain 2000 text}"}
    words: ["2000 nodes"]
  - request: {yaml_text: "name: caf\ufffd\nnodes: []\n"}
    words: ["UTF-8"]
  - request: {map_name: "../../etc/passwd"}
    words: ["not a map name"]
