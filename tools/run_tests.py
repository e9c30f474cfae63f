#!/usr/bin/python3
"""Run every lifelong_nav test and print one closing line "N passed, N failed".

Suites, in order:
  gtest    every binary in BUILD/gtest (ROS-free core and simulator world, no roscore)
  pytest   test/python (ROS-free Python modules, command-line tools)
  rostest  every test/*.test (each starts its own master on a free port and cleans up after itself)

Counts come from the JUnit XML each runner writes; a runner that crashes or times out before writing
one counts as one failure. Exit status 0 only when nothing failed.
"""
import argparse
import glob
import os
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def ros_environment(build_dir):
    """The environment after sourcing the devel space, with ROS_HOME etc. kept inside the build dir."""
    setup = os.path.join(build_dir, "devel", "setup.bash")
    if not os.path.exists(setup):
        sys.exit("run_tests: %s is missing; run `make build` first" % setup)
    out = subprocess.check_output(["bash", "-c", 'source "%s" && env -0' % setup])
    env = dict(item.split("=", 1) for item in out.decode().split("\0") if "=" in item)
    env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
    env["ROS_HOME"] = os.path.join(build_dir, "ros_home")
    env["ROS_LOG_DIR"] = os.path.join(build_dir, "ros_home", "log")
    env["LN_BUILD_DIR"] = build_dir
    return env


def count_junit(path):
    """(passed, failed, skipped, failed test names) of one JUnit XML file."""
    passed = failed = skipped = 0
    names = []
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        return 0, 1, 0, ["%s: unreadable results (%s)" % (os.path.basename(path), e)]
    for case in root.iter("testcase"):
        name = "%s.%s" % (case.get("classname", ""), case.get("name", ""))
        if case.find("failure") is not None or case.find("error") is not None:
            failed += 1
            names.append(name)
        elif case.find("skipped") is not None:
            skipped += 1
        else:
            passed += 1
    return passed, failed, skipped, names


def run(cmd, env, timeout, log_path, cwd=ROOT):
    """Run cmd in its own process group; kill the whole group on timeout or when it is done."""
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, env=env, cwd=cwd, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            rc = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            rc = None
        finally:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()
    return rc


def rostest_kill_after(launch):
    """Seconds after which a rostest file is killed: 300, or its longest <test time-limit> (rostest's default 60 s)
    and 60 s for the launch and the teardown, so that rostest's own limit ends a slow test first and names it."""
    try:
        limits = [float(t.get("time-limit", 60.0)) for t in ET.parse(launch).getroot().iter("test")]
    except (ET.ParseError, OSError, ValueError):
        limits = []
    return max(300.0, max(limits or [60.0]) + 60.0)


class Tally:
    def __init__(self):
        self.passed = self.failed = self.skipped = 0
        self.failures = []

    def add(self, suite, passed, failed, skipped, names):
        self.passed += passed
        self.failed += failed
        self.skipped += skipped
        self.failures += ["%s: %s" % (suite, n) for n in names]


def report(label, rc, xml_files, log_path, tally, seconds, expect_cases=True):
    passed = failed = skipped = 0
    names = []
    for x in xml_files:
        p, f, s, n = count_junit(x)
        passed += p
        failed += f
        skipped += s
        names += n
    if rc is None:
        failed += 1
        names.append("timed out (log: %s)" % log_path)
    elif rc != 0 and failed == 0:
        failed += 1
        names.append("exited %d with no failing case recorded (log: %s)" % (rc, log_path))
    elif expect_cases and passed + failed + skipped == 0:
        failed += 1
        names.append("ran no test case (log: %s)" % log_path)
    tally.add(label, passed, failed, skipped, names)
    status = "ok" if failed == 0 else "FAILED"
    print("  %-42s %4d passed %3d failed %6.1fs  %s" % (label, passed, failed, seconds, status), flush=True)
    if failed:
        with open(log_path, errors="replace") as f:
            tail = f.read()[-3000:]
        print("    --- last output of %s ---\n    " % label + tail.replace("\n", "\n    "), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    ap.add_argument("--only", choices=["gtest", "pytest", "rostest"], action="append",
                    help="run only these suites (repeatable)")
    args = ap.parse_args()
    build_dir = os.path.abspath(args.build_dir)
    suites = args.only or ["gtest", "pytest", "rostest"]
    results = os.path.join(build_dir, "test_results")
    shutil.rmtree(results, ignore_errors=True)
    os.makedirs(results)
    env = ros_environment(build_dir)
    tally = Tally()
    started = time.time()

    if "gtest" in suites:
        print("gtest (no roscore):", flush=True)
        for binary in sorted(glob.glob(os.path.join(build_dir, "gtest", "*"))):
            if not os.access(binary, os.X_OK) or os.path.isdir(binary):
                continue
            name = os.path.basename(binary)
            xml = os.path.join(results, "gtest_%s.xml" % name)
            log = os.path.join(results, "gtest_%s.log" % name)
            t0 = time.time()
            rc = run([binary, "--gtest_output=xml:%s" % xml], env, 600, log)
            report(name, rc, [xml] if os.path.exists(xml) else [], log, tally, time.time() - t0)

    if "pytest" in suites:
        print("pytest:", flush=True)
        xml = os.path.join(results, "pytest.xml")
        log = os.path.join(results, "pytest.log")
        t0 = time.time()
        rc = run(["/usr/bin/python3", "-m", "pytest", "-q", "-p", "no:cacheprovider", "--junitxml", xml,
                  os.path.join(ROOT, "test", "python")], env, 900, log)
        report("test/python", rc, [xml] if os.path.exists(xml) else [], log, tally, time.time() - t0)

    if "rostest" in suites:
        print("rostest (own master per file):", flush=True)
        for launch in sorted(glob.glob(os.path.join(ROOT, "test", "*.test"))):
            name = os.path.splitext(os.path.basename(launch))[0]
            out_dir = os.path.join(results, "rostest_" + name)
            os.makedirs(out_dir)
            tenv = dict(env, ROS_TEST_RESULTS_DIR=out_dir)
            log = os.path.join(results, "rostest_%s.log" % name)
            t0 = time.time()
            rc = run(["/usr/bin/rostest", launch], tenv, rostest_kill_after(launch), log)
            # rostest writes one summary file (rostest-*.xml) that repeats the test nodes' own cases.
            xmls = [x for x in glob.glob(os.path.join(out_dir, "**", "*.xml"), recursive=True)
                    if not os.path.basename(x).startswith("rostest-")]
            report(name, rc, xmls, log, tally, time.time() - t0)

    print("")
    if tally.failures:
        print("Failures:")
        for f in tally.failures:
            print("  " + f)
    print("total %.0fs, %d skipped" % (time.time() - started, tally.skipped))
    print("%d passed, %d failed" % (tally.passed, tally.failed))
    return 0 if tally.failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
