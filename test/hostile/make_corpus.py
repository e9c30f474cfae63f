#!/usr/bin/python3
"""Writes the hostile-input corpus of test/hostile/ (see README.md there). Run once from the repository root
after `make build`; the files it writes are committed, so `make test` does not run this.

    /usr/bin/python3 test/hostile/make_corpus.py BUILD_DIR
"""
import os
import random
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
HEAD = "name: hostile\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n"


def node(name, extra="", kind="destination", x="1", y="0"):
    return "  - {name: %s, kind: %s, x: %s, y: %s, parent: Home, branch: forward%s}\n" % (name, kind, x, y, extra)


def write(sub, name, data):
    os.makedirs(os.path.join(HERE, sub), exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(os.path.join(HERE, sub, name), mode) as f:
        f.write(data)


def maps():
    rng = random.Random(14)
    m = {
        # crashes: a name the old std::regex check recursed on; nesting a recursive parser would follow
        "long_node_name.yaml": HEAD + node("N" * 40000),
        "long_map_name.yaml": "name: " + "m" * 40000 + "\n" + HEAD.split("\n", 1)[1] + node("D1"),
        "deep_flow_nesting.yaml": HEAD + "  - " + "[" * 20000 + "\n",
        "deep_block_nesting.yaml": HEAD + "  - " + "- " * 10000 + "x\n",
        "deep_mapping_nesting.yaml": "name: " + "{a: " * 10000 + "\n",
        # unclear output: NUL and escape bytes in names, text that is not UTF-8 or not text at all
        "nul_in_node_name.yaml": HEAD + node('"D\\0x"'),
        "escape_in_node_name.yaml": HEAD + node('"D\\e[31mred"'),
        "newline_in_map_name.yaml": 'name: "two\\nlines"\n' + HEAD.split("\n", 1)[1] + node("D1"),
        "latin1_comment.yaml": (HEAD + node("D1") + "# caf\xe9\n").encode("latin-1"),
        "random_bytes.yaml": bytes(rng.randrange(256) for _ in range(4096)),
        "control_bytes.yaml": (HEAD + node("D1")).replace("Home, kind", "Home,\x01 kind"),
        "utf16.yaml": (HEAD + node("D1")).encode("utf-16"),
        # the loaders' value rules (issue 13's disagreements, other files than test/fixtures/maps)
        "quoted_y.yaml": HEAD + node("D1", y='"0.5"'),
        "numeric_node_name.yaml": HEAD + node("42"),
        "float_node_name.yaml": HEAD + node("1.5"),
        "numeric_map_name.yaml": "name: 2024\n" + HEAD.split("\n", 1)[1] + node("D1"),
        "bool_parent.yaml": HEAD + "  - {name: D1, kind: destination, x: 1, y: 0, parent: false, branch: left}\n",
        "null_frame.yaml": "frame_id: ~\n" + HEAD + node("D1"),
        "blank_frame.yaml": "frame_id: ''\n" + HEAD + node("D1"),
        "via_tilde.yaml": HEAD + node("D1", ", via: ~"),
        "via_scalar.yaml": HEAD + node("D1", ", via: 3"),
        "home_parent_null.yaml": "name: h\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0, parent: ~}\n" + node("D1"),
        "home_via_empty.yaml": "name: h\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0, via: []}\n" + node("D1"),
        "repeated_kind.yaml": HEAD + node("D1", ", kind: waypoint"),
        "repeated_nodes.yaml": HEAD + node("D1") + "nodes: []\n",
        "tagged_string_x.yaml": HEAD + node("D1", x="!!str 1"),
        "hex_x.yaml": HEAD + node("D1", x="0x10"),
        "exponent_overflow.yaml": HEAD + node("D1", x="1e99999999999"),
        "digits_overflow.yaml": HEAD + node("D1", y="1" + "0" * 400),
        "nan_via.yaml": HEAD + node("D1", ", via: [[.NaN, 0]]"),
        # structure
        "long_cycle.yaml": "name: c\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n"
        + "  - {name: D0, kind: destination, x: 0, y: 1, parent: Home, branch: left}\n"
        + "".join("  - {name: C%d, kind: waypoint, x: %d, y: 0, parent: C%d, branch: forward}\n"
                  % (i, i, (i - 1) % 1000) for i in range(1000)),
        "alias_bomb.yaml": "description:\n  l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n"
        + "".join("  l%d: &l%d [*l%d, *l%d, *l%d, *l%d, *l%d, *l%d, *l%d, *l%d, *l%d, *l%d]\n"
                  % ((i, i) + (i - 1,) * 10) for i in range(1, 10)) + HEAD + node("D1", ", via: *l9"),
        "alias_nodes.yaml": "name: a\nnodes: &n\n  - {name: Home, kind: home, x: 0, y: 0}\n  - *n\n",
        "merge_key.yaml": HEAD + "  - {<<: {kind: destination}, name: D1, x: 1, y: 0, parent: Home, branch: left}\n",
        "key_is_list.yaml": HEAD + "  - {[name]: D1, kind: destination, x: 1, y: 0, parent: Home, branch: left}\n",
        "tabs.yaml": "name: t\nnodes:\n\t- {name: Home, kind: home, x: 0, y: 0}\n",
        "two_documents.yaml": HEAD + node("D1") + "---\n" + HEAD + node("D2"),
        "only_bom.yaml": "\ufeff",
        "nodes_mapping.yaml": "name: m\nnodes: {Home: {kind: home}}\n",
        "empty_node_list_item.yaml": HEAD + "  -\n" + node("D1"),
    }
    # Beyond the coordinate bound (docs/map_format.md) or in a frame of the robot's body.
    m.update({
        "huge_coordinates.yaml": HEAD.replace("x: 0, y: 0", "x: -1.7e308, y: 1.7e308") + node("D1"),
        "coordinate_1e300.yaml": HEAD + node("D1", x="1e300"),
        "via_beyond_bound.yaml": HEAD + node("D1", ", via: [[1000000.5, 0]]"),
        "robot_frame.yaml": "frame_id: base_footprint\n" + HEAD + node("D1"),
    })
    # Hostile but valid: each must load in bounded time and the tools must not crash on them.
    m.update({
        "accepted_alias_bomb_in_description.yaml": "description:\n  l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n"
        + "".join("  l%d: &l%d [*l%d, *l%d, *l%d, *l%d, *l%d, *l%d, *l%d, *l%d, *l%d, *l%d]\n"
                  % ((i, i) + (i - 1,) * 10) for i in range(1, 10))
        + HEAD + node("D1", ", description: *l9"),
        "accepted_bounded_coordinates.yaml": HEAD.replace("x: 0, y: 0", "x: -1e6, y: 1e6")
        + node("D1", ", via: [[1e6, -1e6]]", x="1e6", y="-1e6"),
        "accepted_world_is_a_device.yaml": "world: /dev/zero\n" + HEAD + node("D1"),
        "accepted_quoted_digits_name.yaml": HEAD + node("'42'")
        + "  - {name: D1, kind: destination, x: 0, y: 1, parent: Home, branch: left}\n",
    })
    for name, text in m.items():
        write("maps", name, text)


def worlds():
    w = {
        "x_beyond_float.yaml": "robot: {x: 1.0e39, y: 0.0}\nwalls: []\n",
        "yaw_1e300.yaml": "robot: {x: 0.0, y: 0.0, yaw: 1.0e300}\n",
        "wall_yaw_huge.yaml": "walls:\n  - {x: 1, y: 0, length: 1, thickness: 0.1, yaw: -1.0e308}\n",
        "obstacle_1e30_over_robot.yaml": "obstacles:\n  - {name: slab, x: 0, y: 0, size_x: 1.0e30, size_y: 1.0e30}\n",
        "wall_length_1e20.yaml": "walls:\n  - {x: 0, y: 5, length: 1.0e20, thickness: 0.1}\n",
        "wall_denormal_thickness.yaml": "walls:\n  - {x: 0, y: 5, length: 1, thickness: 4.9e-324}\n",
        "duplicate_robot.yaml": "robot: {x: 0, y: 0}\nrobot: {x: 5, y: 5}\n",
        "duplicate_wall_key.yaml": "walls:\n  - {x: 0, y: 5, length: 1, thickness: 0.1, length: 2}\n",
        "quoted_yaw.yaml": "robot: {x: 0, y: 0, yaw: '0.5'}\n",
        "numeric_obstacle_name.yaml": "obstacles:\n  - {name: 7, x: 3, y: 0, size_x: 0.2, size_y: 0.2}\n",
        "long_obstacle_name.yaml": "obstacles:\n  - {name: " + "o" * 40000 + ", x: 3, y: 0, size_x: 0.2, size_y: 0.2}\n",
        "nul_obstacle_name.yaml": 'obstacles:\n  - {name: "a\\0b", x: 3, y: 0, size_x: 0.2, size_y: 0.2}\n',
        "walls_tilde.yaml": "walls: ~\n",
        "obstacles_mapping.yaml": "obstacles: {name: a}\n",
        "frame_blank.yaml": "frame_id: ''\n",
        "frame_number.yaml": "frame_id: 0\n",
        "nan_x.yaml": "walls:\n  - {x: .NaN, y: 0, length: 1, thickness: 0.1}\n",
        "deep_nesting.yaml": "walls: " + "[" * 20000 + "\n",
        "random_bytes.yaml": bytes(random.Random(15).randrange(256) for _ in range(4096)),
        "alias_bomb_walls.yaml": "a: &a [1]\nwalls: *a\n",
        "top_scalar.yaml": "just a sentence\n",
    }
    for name, text in w.items():
        write("worlds", name, text)


def models(build_dir):
    train = os.path.join(build_dir, "devel", "lib", "lifelong_nav", "train")
    tiny = os.path.join(ROOT, "test", "fixtures", "dqn", "tiny.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        base = os.path.join(tmp, "base.model")
        subprocess.run([train, "--map", tiny, "--episodes", "20", "--hidden", "4", "--seed", "1", "--out", base,
                        "--quiet"], check=True, stdout=subprocess.DEVNULL)
        with open(base, "rb") as f:
            data = f.read()
    end = data.index(b"\nend\n") + 1
    check = data.index(b"checksum=")
    header = data[:end]
    variants = {
        "lines_after_checksum.model": data[:end] + b"profile=FORGED\nepisodes=-7\n" + data[end:],
        "repeated_key.model": data[:check] + b"profile=FORGED\n" + data[check:],
        "negative_states.model": data.replace(b"states=8\n", b"states=-8\n", 1),
        "huge_hidden.model": data.replace(b"hidden=4\n", b"hidden=2147483647\n", 1),
        "params_overflow.model": data[:data.index(b"params=")] + b"params=18446744073709551615"
        + data[data.index(b"\n", data.index(b"params=")):],
        "seed_negative.model": data.replace(b"seed=1\n", b"seed=-1\n", 1),
        "nul_in_header.model": data.replace(b"map=tiny", b"map=ti\0ny", 1),
        "header_only.model": header,
        "truncated_payload.model": data[:-7],
        "trailing_bytes.model": data + b"\0" * 16,
        "flipped_payload_bit.model": data[:-3] + bytes([data[-3] ^ 1]) + data[-2:],
        "bad_magic.model": b"LNDQM" + data[5:],
        "version_2.model": data.replace(b"LNDQN 1\n", b"LNDQN 2\n", 1),
        "version_text.model": data.replace(b"LNDQN 1\n", b"LNDQN one\n", 1),
        "no_end.model": data[:end - 4] + data[end:],
        "long_header_line.model": data[:check] + b"note=" + b"x" * 10000 + b"\n" + data[check:],
        "empty.model": b"",
        "a_map.model": open(tiny, "rb").read(),
    }
    for name, blob in variants.items():
        write("models", name, blob)


if __name__ == "__main__":
    maps()
    worlds()
    models(os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build")))
