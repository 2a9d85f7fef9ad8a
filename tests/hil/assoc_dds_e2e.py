#!/usr/bin/env python3
"""End to end without a camera (docs/association.md, docs/transport.md): recorded features
(tests/unit/host/assoc_record.py) -> lieact_assoc --dds -> Cyclone DDS (loopback-only domain) ->
lieact_bridge -> unix stream, wire v2 (a key lieact_keygen makes in <workdir> at test time) ->
lieact_controller (control task, simulated RV-6S) ->
status -> bridge -> DDS rt/lieact/tool_pose -> lieact_assoc. The flange must end where the closed
form puts the visual target's motion (gain * Z * pixel displacement / f, summed), within 1 mm,
and the controller must report no rejected item and its limits respected.
usage: assoc_dds_e2e.py <lieact_assoc> <lieact_bridge> <lieact_controller> <config> <workdir> <domain>
       [--secure <make-security.sh>]   (DDS Security: the association's and the bridge's
       identities, made in <workdir>/security at test time)
       [--direct]   no lieact_bridge: lieact_controller --dds subscribes itself (with the
       bridge's identity when secured)
       [--m4f <qemu-run.sh>]   <lieact_controller> is the Cortex-M4F image, run under QEMU
       (mps2-an386) with its UART on the bridge's unix socket"""
import os, re, signal, subprocess, sys, time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "unit", "host"))
import assoc_record  # noqa: E402

assoc, bridge, controller, cfg, work, domain = sys.argv[1:7]
os.makedirs(work, exist_ok=True)
secure = None
if "--secure" in sys.argv:
    secure = os.path.join(work, "security")
    subprocess.run([sys.argv[sys.argv.index("--secure") + 1], secure, domain, domain], check=True)
rec = os.path.join(work, "e2e.features")
expect = assoc_record.visual_target(rec)
total = [sum(e[i] for e in expect) for i in range(3)]
sock = os.path.join(work, "ctl.sock")
if os.path.exists(sock):
    os.unlink(sock)
sec_b = ["--secure", secure, "bridge"] if secure else []
sec_a = ["--secure", secure, "association"] if secure else []
direct = "--direct" in sys.argv
blog = open(os.path.join(work, "bridge.log"), "w")
if direct:
    b = subprocess.Popen(["true"])
    link = ["--dds", domain] + sec_b[:1] + sec_b[1:]
else:
    # Wire v2 between the bridge and the controller: a fresh key (and the M4F image's boot
    # counter beside it) for this run, in the work directory only.
    key = os.path.join(work, "wire.key")
    for f in (key, key + ".boot"):
        if os.path.exists(f):
            os.unlink(f)
    subprocess.run([os.path.join(os.path.dirname(bridge), "lieact_keygen"), key, "0x4c41e2e0"], check=True,
                   stdout=subprocess.DEVNULL)
    b = subprocess.Popen([bridge, "--link", "unix-listen:" + sock, "--domain", domain, "--seconds", "25",
                          "--status-csv", os.path.join(work, "status.csv"), "--key", key] + sec_b, stdout=blog,
                         stderr=subprocess.STDOUT)
    for _ in range(500):
        if os.path.exists(sock):
            break
        time.sleep(0.01)
    link = ["--link", "unix:" + sock, "--key", key]
clog = open(os.path.join(work, "controller.log"), "w")
if "--m4f" in sys.argv:
    qemu_run = sys.argv[sys.argv.index("--m4f") + 1]
    env = dict(os.environ, LIEACT_QEMU_UART="unix:" + sock, LIEACT_QEMU_TIMEOUT="120")
    c = subprocess.Popen([qemu_run, "mps2-an386", controller, "cycles=1300", "key=" + key, "boot=" + key + ".boot"],
                         stdout=clog, stderr=subprocess.STDOUT, env=env)
else:
    c = subprocess.Popen([controller] + link + ["cycles=1300", "period_us=7110"], stdout=clog,
                         stderr=subprocess.STDOUT)
try:
    a = subprocess.run([assoc, "--config", cfg, "--features", rec, "--dds", domain, "--linger", "3",
                        "--out", os.path.join(work, "assoc.csv")] + sec_a, capture_output=True, text=True, timeout=60)
    rc_c = c.wait(timeout=30)
finally:
    for p in (c, b):
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
            p.wait(timeout=10)
blog.close()
clog.close()
sys.stdout.write(a.stdout)
sys.stderr.write(a.stderr)
ctl = open(os.path.join(work, "controller.log")).read()
brl = open(os.path.join(work, "bridge.log")).read()
if a.returncode != 0:
    print(brl)
    sys.exit("lieact_assoc exited %d" % a.returncode)


def vec(tag):
    m = re.search(r"dds: %s (\S+) (\S+) (\S+)" % tag, a.stdout)
    if not m:
        sys.exit("no '%s' in lieact_assoc's output" % tag)
    return [float(x) for x in m.groups()]


first, final = vec("first_pose"), vec("final_pose")
moved = [final[i] - first[i] for i in range(3)]
err = max(abs(moved[i] - total[i]) for i in range(3))
accepted = re.search(r"features_accepted: (\d+)", ctl)
written = re.search(r"features written (\d+)", a.stdout)
sent = int(written.group(1)) if written else -1
print("e2e: expected flange motion %s m, measured %s m, error %.3e m" % (
    " ".join("%.5f" % x for x in total), " ".join("%.5f" % x for x in moved), err))
# A late tick on a loaded host combines two frames into one output (composed, same motion):
# the number sent may fall below the recording's frames, never what arrives at the controller.
print("e2e: controller features_accepted %s, outputs sent %d (frames above the deadband %d)" % (
    accepted.group(1) if accepted else "?", sent, len(expect)))
bad = []
if err > 1e-3:
    bad.append("flange off the closed form by %.3e m (> 1 mm)" % err)
if not accepted or int(accepted.group(1)) != sent or not 0 < sent <= len(expect):
    bad.append("controller accepted %s features, %d sent" % (accepted.group(1) if accepted else "?", sent))
if "rejected_task[" in ctl:
    bad.append("the controller rejected items: " + ", ".join(re.findall(r"rejected_task\[[^\]]*\]: \d+", ctl)))
if not direct and not ("wire: v2" in ctl and re.search(r"^v2_sessions: 1$", ctl, re.M) and "wire v2 session" in brl):
    bad.append("the bridge and the controller did not run one wire v2 session")
if "limits respected" not in ctl:
    bad.append("controller limits not respected")
if bad:
    print(ctl)
    print(brl)
    sys.exit("; ".join(bad))
