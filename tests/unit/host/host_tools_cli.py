"""The command lines of the host tools (host/include/lieact/host/cli.hpp on CLI11), checked from
outside against the interface each tool documents (the option names below are the ones the
scripts in tests/ and the docs use, written here independently of the tools' --help):

- --help exits 0, prints nothing on stderr, names every option, shows each default stated here
  on the option's line, and ends with the exit statuses (0, 1, 2, 3 and any the tool adds);
- an unknown option exits 2 with one line on stderr naming it and pointing at --help;
- an option without its value exits 2 with one line naming the option;
- a bad number (not a number, out of range) exits 2 with one line naming the option and the text;
- a command line that parses reaches the tool's body (its own exit status, not 2).

usage: host_tools_cli.py <workdir> <tool>=<path>...   (tools not built are left out by CMake)"""
import concurrent.futures
import os
import re
import shutil
import subprocess
import sys

# name -> options (positional names too), defaults shown in --help, the extra exit statuses,
# the minimal valid arguments, value options (each checked without its value), bad values
# (arguments, option named, text named) and a command line that parses (arguments, status).
SPEC = {
    "lieact_keygen": dict(
        options=["file", "key_id", "bytes"], defaults={"bytes": "32"}, statuses=[],
        base=["{w}/k0", "1"], values=[],
        bad=[(["{w}/k0", "zz"], "key_id", "zz"), (["{w}/k0", "0x1ffffffff"], "key_id", "0x1ffffffff"),
             (["{w}/k0", "1", "3x"], "bytes", "3x"), (["{w}/k0", "-1"], "key_id", "-1")],
        # 0x accepted for the key id; a leading zero in bytes is decimal (032 = 32, not octal 26)
        ok=[(["{w}/key", "0x4c410001", "032"], 0, "key_id 0x4c410001, 32 bytes")]),
    "gen_robot_models": dict(
        options=["data_dir", "output_dir"], defaults={}, statuses=[],
        base=["{w}/none", "{w}/out"], values=[], bad=[],
        ok=[(["{w}/none", "{w}/out"], 3, "")]),  # a data folder that does not exist: one error line
    "lieact_workspace_bench": dict(
        options=["data_dir", "frames"], defaults={"frames": "40"}, statuses=[],
        base=["{w}/none"], values=[],
        bad=[(["{w}/none", "ten"], "frames", "ten"), (["{w}/none", "2"], "frames", "2")],
        ok=[(["{w}/none", "5"], 1, "cannot read")]),
    "lieact_assoc": dict(
        options=["--config", "--features", "--out", "--dds", "--secure", "--linger"], defaults={"--linger": "2"},
        statuses=[4], base=["--config", "{w}/none.cfg", "--features", "{w}/none.csv"],
        values=["--config", "--features", "--out", "--dds", "--secure", "--linger"],
        bad=[(["--dds", "x7"], "--dds", "x7"), (["--dds", "400"], "--dds", "400"),
             (["--dds", "1", "--linger", "soon"], "--linger", "soon"),
             # --secure takes two words: one alone is a usage error, also before another option
             (["--dds", "1", "--secure", "{w}/sec"], "--secure", "2 values"),
             (["--dds", "1", "--secure", "{w}/sec", "--linger", "1"], "--secure", "2 values")],
        ok=[([], 3, "cannot read")]),
    "lieact_attention": dict(
        options=["--video", "--camera", "--out", "--full-frame", "--frames", "--tracker", "--verify-every", "--cascade",
                 "--exact-regions", "--no-video", "--quiet"],
        defaults={"--tracker": "ncc"}, statuses=[], base=["--out", "{w}/att"],
        values=["--video", "--camera", "--out", "--frames", "--tracker", "--verify-every", "--cascade"],
        bad=[(["--camera", "zero"], "--camera", "zero"), (["--frames", "0"], "--frames", "0"),
             (["--frames", "1e3"], "--frames", "1e3"), (["--verify-every", "-2"], "--verify-every", "-2"),
             (["--tracker", "kcf"], "--tracker", "kcf")],
        ok=[(["--video", "{w}/none.avi"], 1, "no such file")]),
    "lieact_gripper_sim": dict(
        options=["--if", "--node", "--bitrate", "--heartbeat-ms", "--seconds", "--seed", "--object", "--inject"],
        defaults={"--node": "1", "--bitrate": "500000", "--heartbeat-ms": "0", "--seconds": "0", "--seed": "1"},
        statuses=[], base=["--if", "lieactnone0"],
        values=["--if", "--node", "--bitrate", "--heartbeat-ms", "--seconds", "--seed", "--object", "--inject"],
        bad=[(["--node", "128"], "--node", "128"), (["--node", "1.5"], "--node", "1.5"),
             (["--bitrate", "fast"], "--bitrate", "fast"), (["--heartbeat-ms", "70000"], "--heartbeat-ms", "70000"),
             (["--seconds", "-1"], "--seconds", "-1"), (["--object", "30000@x"], "--object", "30000@x"),
             (["--object", "wide@0"], "--object", "wide@0"), (["--inject", "melt@10"], "--inject", "melt"),
             (["--if", "a/b"], "--if", "a/b")],
        # an interface that does not exist: the socket cannot be bound (1), whatever the kernel
        ok=[(["--seconds", "1", "--object", "30000@0", "--inject", "emcy@5", "--inject", "babble@6"], 1, "cannot open")]),
    "lieact_gripper_hil": dict(
        options=["--if", "--node", "--control", "--check"], defaults={"--node": "1"}, statuses=[],
        base=["--node", "1"], values=["--if", "--node", "--check"],
        bad=[(["--node", "0"], "--node", "0"), (["--node", "n1"], "--node", "n1")],
        ok=[(["--check", "{w}/none.log"], 1, "cannot read"), (["--node", "127", "--check", "{w}/none.log"], 1, "cannot read"),
            (["--if", "lieactnone0"], 1, "cannot open"), (["--if", "lieactnone0", "--control"], 1, "cannot start")]),
    "lieact_timing": dict(
        options=["--period-us", "--cycles", "--out", "--priority", "--cpu", "--no-cyclictest", "--cyclictest",
                 "--m4f-image", "--qemu-run", "--m4f-cycles", "--mxt-sim", "--mxt-controller", "--mxt-cycles",
                 "--mxt-m4f-image", "--mxt-m4f-script", "--mxt-m4f-cycles"],
        defaults={"--cycles": "5000", "--priority": "80", "--cpu": "-1", "--cyclictest": "cyclictest",
                  "--m4f-cycles": "700", "--mxt-cycles": "1400", "--mxt-m4f-cycles": "700"},
        statuses=[], base=[],
        values=["--period-us", "--cycles", "--out", "--priority", "--cpu", "--cyclictest", "--m4f-image", "--qemu-run",
                "--m4f-cycles", "--mxt-sim", "--mxt-controller", "--mxt-cycles", "--mxt-m4f-image", "--mxt-m4f-script",
                "--mxt-m4f-cycles"],
        bad=[(["--period-us", "49"], "--period-us", "49"), (["--period-us", "1000", "--period-us", "1ms"], "--period-us", "1ms"),
             (["--cycles", "9"], "--cycles", "9"), (["--cycles", "1e3"], "--cycles", "1e3"),
             (["--priority", "0"], "--priority", "0"), (["--cpu", "-2"], "--cpu", "-2"),
             (["--m4f-cycles", "49"], "--m4f-cycles", "49"), (["--mxt-cycles", "ten"], "--mxt-cycles", "ten"),
             (["--m4f-image", "{w}/m4f.elf"], "--m4f-image", "--qemu-run"),
             (["--mxt-sim", "{w}/sim"], "--mxt-sim", "--mxt-controller"),
             (["--mxt-controller", "{w}/ctl"], "--mxt-controller", "--mxt-sim"),
             (["--mxt-m4f-image", "{w}/m4f.elf", "--qemu-run", "{w}/q.sh", "--mxt-sim", "{w}/sim", "--mxt-controller",
               "{w}/ctl"], "--mxt-m4f-image", "--mxt-m4f-script"),
             (["--mxt-m4f-image", "{w}/m4f.elf", "--mxt-m4f-script", "{w}/r.sh"], "--mxt-m4f-image", "--qemu-run"),
             (["--mxt-m4f-cycles", "19"], "--mxt-m4f-cycles", "19")],
        # a report folder that cannot be made: one error line before any run
        ok=[(["--period-us", "1000", "--cycles", "010", "--cpu", "-1", "--no-cyclictest", "--out", "/proc/lieact-none/out"],
             3, "cannot create /proc/lieact-none/out")]),
    "lieact_bridge": dict(
        options=["--link", "--domain", "--secure", "--status-csv", "--seconds", "--heartbeat-ms", "--key", "--insecure-v1"],
        defaults={"--domain": "0", "--seconds": "0", "--heartbeat-ms": "100"}, statuses=[],
        base=["--link", "unix:{w}/none.sock"],
        values=["--link", "--domain", "--secure", "--status-csv", "--seconds", "--heartbeat-ms", "--key"],
        bad=[(["--insecure-v1", "--domain", "233"], "--domain", "233"), (["--insecure-v1", "--domain", "d1"], "--domain", "d1"),
             (["--insecure-v1", "--seconds", "soon"], "--seconds", "soon"),
             (["--insecure-v1", "--heartbeat-ms", "-1"], "--heartbeat-ms", "-1"),
             (["--insecure-v1", "--heartbeat-ms", "60001"], "--heartbeat-ms", "60001"),
             (["--insecure-v1", "--secure", "{w}/sec"], "--secure", "2 values"),
             # the board link's wire version: exactly one of --key and --insecure-v1
             (["--domain", "1"], "--key", "--insecure-v1"),
             (["--insecure-v1", "--key", "{w}/k"], "--key", "--insecure-v1")],
        # a unix socket nobody listens on: one error line
        ok=[(["--insecure-v1", "--seconds", "1", "--secure", "{w}/sec", "bridge"], 3, "connect unix:"),
            (["--insecure-v1", "--heartbeat-ms", "0"], 3, "connect unix:")]),  # 0: no heartbeats
    "lieact_stream": dict(
        options=["--link", "--scenario", "--rate", "--csv", "--print", "--sync", "--linger-ms", "--seed", "--heartbeat-ms",
                 "--key", "--insecure-v1", "--attack", "--list"],
        defaults={"--scenario": "all", "--rate": "100", "--sync": "8", "--linger-ms": "300", "--seed": "20261213",
                  "--heartbeat-ms": "100"},
        statuses=[], base=["--link", "unix:{w}/none.sock"],
        values=["--link", "--scenario", "--rate", "--csv", "--sync", "--linger-ms", "--seed", "--heartbeat-ms", "--key"],
        bad=[(["--insecure-v1", "--rate", "0"], "--rate", "0"), (["--insecure-v1", "--rate", "fast"], "--rate", "fast"),
             (["--insecure-v1", "--sync", "2.5"], "--sync", "2.5"), (["--insecure-v1", "--sync", "1001"], "--sync", "1001"),
             (["--insecure-v1", "--linger-ms", "-1"], "--linger-ms", "-1"), (["--insecure-v1", "--seed", "-3"], "--seed", "-3"),
             (["--insecure-v1", "--heartbeat-ms", "1e7"], "--heartbeat-ms", "1e7"),
             # the link's wire version: exactly one of --key and --insecure-v1; --attack only on v2
             (["--sync", "1"], "--key", "--insecure-v1"), (["--insecure-v1", "--key", "{w}/k"], "--key", "--insecure-v1"),
             (["--insecure-v1", "--attack"], "--attack", "--key")],
        ok=[(["--list"], 0, "workspace"), (["--insecure-v1", "--sync", "0", "--seed", "07"], 1, "connect unix:"),
            (["--insecure-v1", "--scenario", "{w}/none.scn"], 3, "cannot open scenario file")]),
    "lieact_dds_bench": dict(
        options=["mode", "--domain", "--count", "--rate", "--timeout", "--best-effort", "--waitset", "--poll", "--spin",
                 "--secure"],
        defaults={"--domain": "0", "--count": "1000", "--rate": "1000", "--timeout": "5"}, statuses=[4],
        base=["sub"], values=["--domain", "--count", "--rate", "--timeout", "--secure"],
        bare=[([], "mode"), (["--domain", "1"], "mode")],  # the mode is required
        bad=[(["ping-pong"], "mode", "ping-pong"), (["--domain", "233"], "--domain", "233"),
             (["--count", "0"], "--count", "0"), (["--count", "1k"], "--count", "1k"), (["--rate", "0"], "--rate", "0"),
             (["--timeout", "never"], "--timeout", "never"), (["--poll", "--waitset"], "--poll", "--waitset"),
             (["--secure", "{w}/sec"], "--secure", "2 values")],
        # the XML needs no DDS; a reader alone in domain 232 (no test's domain) loses its one sample
        ok=[(["xml", "--secure", "{w}/sec", "bench"], 0, "<CycloneDDS>"),
            (["sub", "--domain", "232", "--count", "1", "--timeout", "0.2"], 1, "received 0 of 1")]),
    "lieact_mxt_sim": dict(
        options=["--bind", "--port", "--robot", "--filter-ms", "--period-us", "--seed", "--log", "--drop", "--drop-burst",
                 "--delay-cycles", "--late-us", "--duplicate", "--reorder", "--corrupt", "--silent-after", "--exit-after",
                 "--sessions", "--speed-scale", "--allow-non-loopback", "--quiet"],
        defaults={"--bind": "127.0.0.1", "--port": "10000", "--robot": "rv6s", "--filter-ms": "0", "--period-us": "7110",
                  "--seed": "1", "--drop": "0", "--delay-cycles": "0", "--sessions": "1", "--speed-scale": "1"},
        statuses=[4], base=["--quiet"],
        values=["--bind", "--port", "--robot", "--filter-ms", "--period-us", "--seed", "--log", "--drop", "--drop-burst",
                "--delay-cycles", "--late-us", "--duplicate", "--reorder", "--corrupt", "--silent-after", "--exit-after",
                "--sessions", "--speed-scale"],
        bad=[(["--port", "0"], "--port", "0"), (["--port", "65536"], "--port", "65536"), (["--port", "x1"], "--port", "x1"),
             (["--drop", "1.5"], "--drop", "1.5"), (["--drop", "often"], "--drop", "often"),
             (["--corrupt", "-0.1"], "--corrupt", "-0.1"), (["--drop-burst", "4"], "--drop-burst", "4"),
             (["--drop-burst", "0@5"], "--drop-burst", "0@5"), (["--drop-burst", "2@x"], "--drop-burst", "2@x"),
             (["--speed-scale", "0"], "--speed-scale", "0"), (["--speed-scale", "2"], "--speed-scale", "2"),
             (["--robot", "rv7"], "--robot", "rv7"), (["--bind", "10.0.0"], "--bind", "10.0.0"),
             (["--sessions", "-1"], "--sessions", "-1"), (["--delay-cycles", "1.5"], "--delay-cycles", "1.5"),
             (["--period-us", "0"], "--period-us", "0"), (["--filter-ms", "3ms"], "--filter-ms", "3ms")],
        # a log that cannot be written: one error line after the bind (or the bind itself refused)
        ok=[(["--port", "1", "--drop-burst", "2@200", "--period-us", "007110", "--log", "{w}/nodir/sim.csv"], 3,
             "lieact_mxt_sim: cannot")]),
    "lieact_hil": dict(
        options=["--board", "--qemu-run", "--image", "--controller", "--controller-arg", "--report", "--seed", "--speed",
                 "--pace", "--m4f-clock", "--period-us", "--key", "--insecure-v1"],
        defaults={"--board": "linux", "--seed": "20261213", "--speed": "0.05", "--pace": "controller",
                  "--m4f-clock": "idle", "--period-us": "7110"},
        statuses=[], base=["--insecure-v1", "--controller", "/bin/true"],
        values=["--board", "--qemu-run", "--image", "--controller", "--controller-arg", "--report", "--seed", "--speed",
                "--pace", "--m4f-clock", "--period-us", "--key"],
        # the link's wire version is required; --board m4f needs the runner and the image
        bare=[(["--controller", "/bin/true"], "--key", "--insecure-v1"),
              (["--board", "m4f", "--insecure-v1", "--image", "/bin/true"], "--qemu-run", "--image")],
        bad=[(["--speed", "0.5"], "--speed", "0.5"), (["--speed", "fast"], "--speed", "fast"), (["--seed", "-1"], "--seed", "-1"),
             (["--board", "x86"], "--board", "x86"), (["--pace", "wall"], "--pace", "wall"),
             (["--m4f-clock", "cycles"], "--m4f-clock", "cycles"), (["--period-us", "499"], "--period-us", "499"),
             (["--period-us", "1000"], "--period-us", "--board m4f"),  # the period is the image's
             (["--controller", "{w}/none"], "--controller", "{w}/none"),  # a file that is not there: before any start
             (["--key", "{w}/k"], "--key", "--insecure-v1")],
        ok=[]),
    "lieact_controller": dict(
        options=["--link", "--pty", "--dds", "--secure", "--robot", "--key", "--insecure-v1", "--cycles", "--period_us",
                 "--deadman_ms", "--watchdog_cycles", "--mxt_lost_after", "--mxt_deadline_cycles"],
        defaults={"--cycles": "1400", "--period_us": "7110", "--deadman_ms": "500", "--watchdog_cycles": "8",
                  "--mxt_lost_after": "3", "--mxt_deadline_cycles": "2"},
        statuses=[64], base=["--link", "none"],
        values=["--link", "--dds", "--secure", "--robot", "--key", "--cycles", "--period_us", "--deadman_ms",
                "--watchdog_cycles", "--mxt_lost_after", "--mxt_deadline_cycles"],
        bare=[([], "--link", "--pty", "--dds")],  # one host link (or none) is required
        # the words as the scripts write them (key=value) and as options; the table's ranges
        bad=[(["--link", "none", "cycles=abc"], "--cycles", "abc"), (["--cycles", "1e3"], "--cycles", "1e3"),
             (["--link", "none", "cycles=0"], "--cycles", "0"), (["--link", "none", "period_us=100"], "--period_us", "100"),
             (["--link", "none", "period_us=100001"], "--period_us", "100001"),
             (["--link", "none", "mxt_lost_after=-3"], "--mxt_lost_after", "-3"),
             (["--link", "none", "deadman_ms="], "--deadman_ms", "needs a value"),
             (["--link", "none", "cylces=5"], "cylces=5"),  # an unknown word: refused, not ignored
             (["--link", "none", "cycles=3", "cycles=4"], "--cycles"),  # given twice
             (["--link", "unix"], "--link", "unix"), (["--robot", "mxt:127.0.0.1"], "--robot", "mxt:127.0.0.1"),
             (["--robot", "mxt:127.0.0.1:70000"], "--robot", "70000"), (["--dds", "233"], "--dds", "233"),
             (["--pty"], "--link", "--pty"), (["--secure", "{w}/sec", "bridge"], "--secure", "--dds"),
             # --secure takes two words: none or one is a usage error that says so
             (["--secure"], "--secure", "2 values"), (["--secure", "{w}/sec"], "--secure", "2 values"),
             (["--key", "{w}/k", "--insecure-v1"], "--key", "--insecure-v1")],
        # a few cycles without a host; a host link nobody listens on (2 s of retries): one error line
        ok=[(["--link", "none", "cycles=3", "period_us=1000", "deadman_ms=0"], 0, "cycles: 3"),
            (["--cycles", "2", "--watchdog_cycles", "30", "mxt_lost_after=30"], 0, "controller: ready"),
            (["--link", "unix:{w}/none.sock", "--insecure-v1", "cycles=2"], 3, "cannot connect")]),
}

def one_line(err):
    return len(err.splitlines()) == 1


def cases_of(name, path, work):
    """(tool, arguments, check(status, stdout, stderr) -> problem or None) for one tool."""
    s = SPEC[name]
    sub = lambda args: [a.replace("{w}", work) for a in args]
    base = sub(s["base"])
    out = []

    def help_check(rc, so, se):
        if rc != 0 or se != "":
            return "status %d, stderr %r" % (rc, se)
        lines = so.splitlines()
        for o in s["options"]:
            pat = re.compile(r"(^|[\s,])" + re.escape(o) + r"(\s|$)")
            hit = [l for l in lines if pat.search(l)]
            if not hit:
                return "does not name " + o
            if o in s["defaults"] and "=" + s["defaults"][o] not in hit[0]:
                return "%s does not show its default %s: %r" % (o, s["defaults"][o], hit[0])
        if "Exit status:" not in so:
            return "no exit statuses"
        for code in [0, 1, 2, 3] + s["statuses"]:
            if not re.search(r"^\s+%d\s+\S" % code, so, re.M):
                return "does not say what status %d means" % code
        return None

    def usage(*named):
        def f(rc, so, se):
            if rc == 2 and one_line(se) and all(n in se for n in named) and "--help" in se:
                return None
            return "status %d, stderr %r (wanted status 2 and one line naming %s)" % (rc, se, ", ".join(named))
        return f

    out.append((["--help"], help_check))
    # unknown option, before and after the valid arguments
    out.append((["--no-such-option"] + base, usage("--no-such-option")))
    out.append((base + ["--no-such-option", "7"], usage("--no-such-option")))
    # missing values (the option last, its value dropped from the base)
    for o in s["values"]:
        args = list(base)
        if o in args:
            i = args.index(o)
            del args[i:i + 2]
        out.append((args + [o], usage(o)))
    if not s["values"]:  # positional tools: a missing required argument
        out.append(([], usage(s["options"][0])))
    for args in s.get("bare", []):  # command lines run as they are (without the base)
        out.append((sub(args[0]), usage(*args[1:])))
    # bad numbers and words
    for args, *named in s["bad"]:
        a = sub(args)
        out.append((a if not a[0].startswith("-") else base + a, usage(*sub(named))))
    # command lines that parse reach the tool's body
    for args, status, said in s["ok"]:
        a = sub(args)
        full = a if a and not a[0].startswith("-") else base + a

        def body(rc, so, se, status=status, said=said):
            if rc == status and said in so + se:
                return None
            return "status %d (wanted %d), output %r (wanted %r)" % (rc, status, so + se, said)
        out.append((full, body))
    return [(name, path, args, f) for args, f in out]


def run(case):
    name, path, args, f = case
    r = subprocess.run([path] + args, capture_output=True, text=True, timeout=30)
    return f(r.returncode, r.stdout, r.stderr)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    work = sys.argv[1]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    tools = dict(a.split("=", 1) for a in sys.argv[2:])
    cases = [c for name, path in sorted(tools.items()) for c in cases_of(name, path, work)]
    # The OpenCV tools take ~0.2 s each to load: run the command lines 4 at a time.
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        problems = list(pool.map(run, cases))
    failures = 0
    for (name, path, args, f), p in zip(cases, problems):
        if p is not None:
            failures += 1
            print("FAIL: %s %s: %s" % (name, " ".join(args), p))
    for name in sorted(tools):
        print("%s: %d command lines" % (name, sum(1 for c in cases if c[0] == name)))
    key = os.path.join(work, "key")
    if "lieact_keygen" in tools and not (os.path.exists(key) and (os.stat(key).st_mode & 0o777) == 0o600):
        failures += 1
        print("FAIL: lieact_keygen: %s not written with mode 0600" % key)
    missing = sorted(set(SPEC) - set(tools))
    if missing:
        print("not built here: " + ", ".join(missing))
    print("host_tools_cli: %d tools, %d command lines, %s" % (len(tools), len(cases), "PASS" if failures == 0 else "%d FAILED" % failures))
    sys.exit(1 if failures else 0)


main()
