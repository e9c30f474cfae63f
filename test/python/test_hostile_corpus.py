"""The hostile-input corpus (test/hostile/, README.md there) through every C++ tool: validate_map, train, evaluate,
plan_route, transfer and sim_bench. Each bad input must give exit status 2 (never a signal, 1 or a hang), one
stderr line naming the culprit and no "internal error"; no input, corpus or device file may change, and a
refused run leaves no output or temporary behind (docs/cli.md, "Files")."""
import hashlib
import json
import os
import resource
import shutil
import stat
import subprocess

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(os.path.dirname(HERE), "hostile")
DEVICES = ["/dev/null", "/dev/zero", "/dev/full"]
TIMEOUT = 60


def listing(sub, accepted=False):
    names = sorted(os.listdir(os.path.join(CORPUS, sub)))
    return [n for n in names if n.startswith("accepted_") == accepted]


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def device_state():
    out = {}
    for d in DEVICES:
        st = os.lstat(d)
        out[d] = (stat.S_IFMT(st.st_mode), st.st_rdev, st.st_ino)
    return out


def shown(path):
    """A path as the tools print it (text.h printable: control bytes as \\xNN)."""
    return "".join(c if 0x20 <= ord(c) != 0x7f else "\\x%02x" % ord(c) for c in path)


class Run:
    def __init__(self, cmd, **kw):
        self.cmd = cmd
        p = subprocess.run(cmd, capture_output=True, timeout=TIMEOUT, **kw)
        self.code = p.returncode
        self.out = p.stdout
        self.err = p.stderr.decode("utf-8", "strict")  # a message is valid UTF-8 whatever the input

    def refused(self, culprit=None):
        assert self.code >= 0, "%s died of signal %d" % (self.cmd, -self.code)
        assert self.code == 2, "%s: exit %d, stderr %r" % (self.cmd, self.code, self.err[-500:])
        assert self.err.strip(), "%s: no message" % self.cmd
        assert self.err.count("\n") <= 1, "%s: more than one line: %r" % (self.cmd, self.err[-500:])
        assert "internal error" not in self.err and "Traceback" not in self.err, self.err
        if culprit is not None:
            assert shown(culprit) in self.err, "%s: message does not name %s: %r" % (self.cmd, culprit, self.err)
        return self


@pytest.fixture(scope="module")
def lab(tmp_path_factory, tool, build_dir, repo_root):
    """A work folder with copies of the corpus, a small map with a world, a model for it, and special files."""
    root = tmp_path_factory.mktemp("hostile")
    for sub in ("maps", "worlds", "models"):
        shutil.copytree(os.path.join(CORPUS, sub), str(root / sub))
    with open(os.path.join(repo_root, "test", "fixtures", "dqn", "tiny.yaml")) as f:
        (root / "tiny.yaml").write_text("world: tiny_world.yaml\n" + f.read())
    shutil.copy(os.path.join(repo_root, "test", "fixtures", "worlds", "open_field.yaml"), str(root / "tiny_world.yaml"))
    subprocess.run([tool("train"), "--map", str(root / "tiny.yaml"), "--episodes", "20", "--hidden", "4", "--out",
                    str(root / "tiny.model"), "--quiet"], check=True, stdout=subprocess.DEVNULL, timeout=TIMEOUT)
    os.mkfifo(str(root / "fifo.yaml"))
    (root / "folder.yaml").mkdir()
    with open(str(root / "oversized.yaml"), "wb") as f:
        f.truncate((16 << 20) + 1)  # sparse: one byte over the map and world limit
    with open(str(root / "oversized.model"), "wb") as f:
        f.truncate((1 << 30) + 1)
    os.symlink("/dev/zero", str(root / "zero_link.yaml"))
    sim_bench = os.path.join(build_dir, "bench", "sim_bench")
    assert os.access(sim_bench, os.X_OK), sim_bench
    digests = {str(p): digest(str(p)) for p in root.rglob("*") if p.is_file() and not p.is_symlink()
               and p.stat().st_size < (16 << 20)}
    corpus = {os.path.join(d, f): digest(os.path.join(d, f)) for d, _, fs in os.walk(CORPUS) for f in fs}
    devices = device_state()
    yield {"root": root, "tool": tool, "sim_bench": sim_bench}
    # Nothing the tools read may have changed: the copies, the corpus itself, the devices.
    for path, h in digests.items():
        if os.path.basename(path).startswith("out"):
            continue
        assert os.path.exists(path) and digest(path) == h, "%s changed" % path
    for path, h in corpus.items():
        assert digest(path) == h, "%s changed" % path
    assert device_state() == devices
    assert stat.S_ISFIFO(os.lstat(str(root / "fifo.yaml")).st_mode)


def map_commands(lab, path):
    """Every tool invocation that reads a map file, with `path` as that map."""
    t, r = lab["tool"], lab["root"]
    tiny, model, out = str(r / "tiny.yaml"), str(r / "tiny.model"), str(r / "out.model")
    return [
        [t("validate_map"), path],
        [t("train"), "--map", path, "--episodes", "5", "--out", out, "--quiet"],
        [t("evaluate"), "--map", path, "--model", model],
        [t("plan_route"), "--map", path, "--oracle", "--start", "Home", "--goal", "D1"],
        [t("transfer"), "--source-map", path, "--source-model", model, "--map", tiny, "--variant", "beta-decay",
         "--episodes", "5", "--out", out, "--quiet"],
        [t("transfer"), "--source-map", tiny, "--source-model", model, "--map", path, "--variant", "beta-decay",
         "--episodes", "5", "--out", out, "--quiet"],
    ]


def model_commands(lab, path):
    t, r = lab["tool"], lab["root"]
    tiny, out = str(r / "tiny.yaml"), str(r / "out.model")
    return [
        [t("evaluate"), "--map", tiny, "--model", path],
        [t("plan_route"), "--map", tiny, "--model", path, "--start", "Home", "--goal", "D1"],
        [t("transfer"), "--source-map", tiny, "--source-model", path, "--map", tiny, "--variant", "none",
         "--episodes", "5", "--out", out, "--quiet"],
    ]


def no_outputs_left(lab):
    stray = [p.name for p in lab["root"].iterdir() if p.name.startswith(("out", ".out"))]
    assert stray == [], "a refused run left %s" % stray


@pytest.mark.parametrize("name", listing("maps"))
def test_hostile_map_is_refused_by_every_tool_that_reads_maps(lab, name):
    path = str(lab["root"] / "maps" / name)
    for cmd in map_commands(lab, path):
        Run(cmd).refused(path)
    no_outputs_left(lab)


@pytest.mark.parametrize("name", listing("maps", accepted=True))
def test_hostile_but_valid_map_loads_in_bounded_time(lab, name):
    path = str(lab["root"] / "maps" / name)
    t = lab["tool"]
    v = Run([t("validate_map"), path])
    assert v.code == 0, v.err
    json.loads(v.out.decode("utf-8").strip().splitlines()[-1])
    p = Run([t("plan_route"), "--map", path, "--oracle", "--start", "Home", "--goal", "D1"])
    assert p.code == 0, p.err
    json.loads(p.out.decode("utf-8").strip().splitlines()[-1])  # huge coordinates: still valid JSON
    out = str(lab["root"] / "out_accepted.model")
    tr = Run([t("train"), "--map", path, "--episodes", "5", "--out", out, "--quiet"])
    assert tr.code == 0, tr.err
    os.remove(out)


@pytest.mark.parametrize("name", listing("models"))
def test_hostile_model_is_refused_by_every_tool_that_reads_models(lab, name):
    path = str(lab["root"] / "models" / name)
    for cmd in model_commands(lab, path):
        Run(cmd).refused(path)
    no_outputs_left(lab)


@pytest.mark.parametrize("name", listing("worlds"))
def test_hostile_world_is_refused_by_the_world_loader(lab, name):
    path = str(lab["root"] / "worlds" / name)
    Run([lab["sim_bench"], "--seconds", "0.1", path]).refused(path)


@pytest.mark.parametrize("special", ["fifo.yaml", "folder.yaml", "oversized.yaml", "zero_link.yaml", "missing.yaml",
                                     "/dev/zero", "/dev/null", "/dev/full", "a\nb\x01.yaml"])
def test_special_files_are_refused_by_name_without_blocking(lab, special):
    path = special if special.startswith("/") else str(lab["root"] / special)
    cmds = map_commands(lab, path) + model_commands(lab, path) + [[lab["sim_bench"], "--seconds", "0.1", path]]
    for cmd in cmds:
        r = Run(cmd).refused(path)
        if special == "folder.yaml":
            assert "is a directory" in r.err, r.err
    Run(model_commands(lab, str(lab["root"] / "oversized.model"))[0]).refused("oversized.model")
    no_outputs_left(lab)


def test_validate_map_prints_valid_utf8_json_for_binary_input(lab):
    for name in ("random_bytes.yaml", "latin1_comment.yaml", "nul_in_node_name.yaml", "utf16.yaml"):
        r = Run([lab["tool"]("validate_map"), str(lab["root"] / "maps" / name)]).refused()
        result = json.loads(r.out.decode("utf-8", "strict").strip().splitlines()[-1])
        assert result["valid"] is False and name in result["error"]
    r = Run([lab["tool"]("validate_map"), str(lab["root"] / "maps" / "nul_in_node_name.yaml")])
    assert "node 'D\\x00x'" in r.err, r.err  # the NUL is shown, not a cut message


def output_cases(lab):
    """(option, path, what the message must name) for outputs that must be refused before any work."""
    r = lab["root"]
    if not os.path.exists(str(r / "hard.yaml")):
        os.link(str(r / "tiny.yaml"), str(r / "hard.yaml"))
        os.symlink(str(r / "tiny.yaml"), str(r / "soft.yaml"))
    return [
        (str(r / "tiny.yaml"), "is the same file as --map"),
        (str(r) + "/./tiny.yaml", "is the same file as --map"),
        (str(r / "hard.yaml"), "is the same file as --map"),
        (str(r / "soft.yaml"), "is the same file as --map"),
        (str(r / "tiny_world.yaml"), "is the same file as the world file of --map"),
        ("/dev/null", "is a character device"),
        ("/dev/full", "is a character device"),
        (str(r / "fifo.yaml"), "is a FIFO"),
        (str(r / "folder.yaml"), "is a directory"),
        (str(r / "no_such_folder" / "x"), "does not exist"),
    ]


@pytest.mark.parametrize("option", ["--out", "--log", "--curve"])
def test_train_outputs_never_replace_an_input_or_a_device(lab, option):
    t, r = lab["tool"], lab["root"]
    for path, reason in output_cases(lab):
        args = {"--out": str(r / "out.model"), "--log": str(r / "out_log.csv"), "--curve": str(r / "out_curve.csv")}
        args[option] = path
        cmd = [t("train"), "--map", str(r / "tiny.yaml"), "--episodes", "5", "--quiet"]
        for k, v in args.items():
            cmd += [k, v]
        res = Run(cmd).refused(path)
        assert option in res.err and reason in res.err, res.err
        no_outputs_left(lab)
    same = Run([t("train"), "--map", str(r / "tiny.yaml"), "--episodes", "5", "--out", str(r / "out.model"),
                option if option != "--out" else "--log", str(r / "out.model")]).refused()
    assert "every output needs its own file" in same.err, same.err


@pytest.mark.parametrize("option", ["--out", "--log", "--curve"])
def test_transfer_outputs_never_replace_an_input_or_a_device(lab, option):
    t, r = lab["tool"], lab["root"]
    cases = output_cases(lab) + [(str(r / "tiny.model"), "is the same file as --source-model")]
    for path, reason in cases:
        args = {"--out": str(r / "out.model"), "--log": str(r / "out_log.csv"), "--curve": str(r / "out_curve.csv")}
        args[option] = path
        cmd = [t("transfer"), "--source-map", str(r / "tiny.yaml"), "--source-model", str(r / "tiny.model"), "--map",
               str(r / "tiny.yaml"), "--variant", "beta-decay", "--episodes", "5", "--quiet"]
        for k, v in args.items():
            cmd += [k, v]
        res = Run(cmd).refused(path)
        assert option in res.err and (reason in res.err or reason.replace("--map", "--source-map") in res.err), res.err
        no_outputs_left(lab)


def limit_file_size():
    resource.setrlimit(resource.RLIMIT_FSIZE, (2048, 2048))


@pytest.mark.parametrize("tool_name", ["train", "transfer"])
def test_a_write_error_fails_the_run_and_leaves_no_output(lab, tool_name):
    t, r = lab["tool"], lab["root"]
    outs = ["--out", str(r / "out.model"), "--log", str(r / "out_log.csv"), "--curve", str(r / "out_curve.csv")]
    if tool_name == "train":
        cmd = [t("train"), "--map", str(r / "tiny.yaml"), "--episodes", "300", "--quiet"] + outs
    else:
        cmd = [t("transfer"), "--source-map", str(r / "tiny.yaml"), "--source-model", str(r / "tiny.model"), "--map",
               str(r / "tiny.yaml"), "--variant", "none", "--episodes", "300", "--quiet"] + outs
    res = Run(cmd, preexec_fn=limit_file_size).refused()
    assert "cannot write --" in res.err and "File too large" in res.err, res.err
    no_outputs_left(lab)
    ok = Run(cmd)  # without the limit the same run writes all three
    assert ok.code == 0, ok.err
    for p in ("out.model", "out_log.csv", "out_curve.csv"):
        assert (r / p).stat().st_size > 0
        os.remove(str(r / p))


def comb(k, final_destination):
    """Home, a forward chain of k waypoints each with a destination on its left, and optionally one more at the end."""
    lines = ["name: comb", "nodes:", "  - {name: Home, kind: home, x: 0, y: 0}"]
    parent = "Home"
    for i in range(1, k + 1):
        lines.append("  - {name: W%d, kind: waypoint, x: %d, y: 0, parent: %s, branch: forward}" % (i, i, parent))
        lines.append("  - {name: D%d, kind: destination, x: %d, y: 1, parent: W%d, branch: left}" % (i, i, i))
        parent = "W%d" % i
    if final_destination:
        lines.append("  - {name: E, kind: destination, x: %d, y: 0, parent: %s, branch: forward}" % (k + 1, parent))
    return "\n".join(lines) + "\n"


def test_a_map_too_large_to_train_is_refused_up_front_with_the_size(lab):
    t, r = lab["tool"], lab["root"]
    big = r / "big10000.yaml"
    big.write_text(comb(4999, True))  # exactly 10 000 nodes: a valid map
    v = Run([t("validate_map"), str(big)])
    assert v.code == 0, v.err
    assert json.loads(v.out.decode().strip().splitlines()[-1])["nodes"] == 10000
    for profile in ("fast", "paper"):
        res = Run([t("train"), "--map", str(big), "--profile", profile, "--out", str(r / "out.model")]).refused()
        assert "would need at least" in res.err or "more than a model file may have" in res.err, res.err
    assert "GB" in res.err
    no_outputs_left(lab)
    bigger = r / "big10001.yaml"
    bigger.write_text(comb(4999, True).replace("  - {name: E,", "  - {name: F, kind: waypoint, x: 0, y: -1, "
                                                  "parent: Home, branch: right}\n  - {name: E,"))
    Run([t("validate_map"), str(bigger)]).refused(str(bigger))
