#!/usr/bin/env python3
"""DDS Security of lieact (docs/transport.md "Security"), each participant its own process in a
loopback-only domain, the files made by host/transport/make-security.sh at test time:
  1. association -> bridge on rt/lieact/activation: every feature arrives (reliable, no loss);
  2. intruder (valid identity, no publish grant): its writer is refused ("Not Allowed By
     Security") and the bridge's reader counts nothing;
  3. stranger (certificate from an untrusted CA): no participant; the bridge counts nothing;
  4. an unsecured participant in the same domain: never matched, the bridge counts nothing;
  5. bridge -> monitor on rt/lieact/status: readable; the monitor's own status writer is refused;
  6. intruder reading the activation topic: its reader is refused;
  7. the real controller (lieact_controller --dds with the controller side's identity): while
     the intruder, the stranger and an unsecured participant try to publish, it counts nothing;
     then the association's 50 features reach it (counted, accepted or rejected by the task:
     the benchmark's features carry an identity pose, outside the workspace).
usage: dds_security.py <lieact_dds_bench> <make-security.sh> <workdir> <domain> [<lieact_controller>]"""
import os, subprocess, sys, time

bench, make, work, domain = sys.argv[1:5]
sec = os.path.join(work, "security")
subprocess.run([make, sec, domain, domain], check=True)
failures = []


def run(args, timeout=30):
    return subprocess.run([bench] + args + ["--domain", domain], capture_output=True, text=True, timeout=timeout)


def start_sub(args):
    p = subprocess.Popen([bench] + args + ["--domain", domain], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    line = p.stdout.readline()  # "bench sub: ready" once the reader exists
    if "ready" not in line:
        failures.append("subscriber did not start: " + line.strip())
    return p


def finish(p):
    out = p.communicate(timeout=30)[0]
    return out


def expect(cond, what, detail=""):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what + (": " + detail.strip() if detail else ""))


def secure(who):
    return ["--secure", sec, who]


def received(out):
    for line in out.splitlines():
        if "received" in line:
            return int(line.split("received")[1].split()[0])
    return -1


# 1. authorised
s = start_sub(["sub", "--count", "300", "--timeout", "3"] + secure("bridge"))
p = run(["pub", "--count", "300", "--rate", "1000"] + secure("association"))
out = finish(s)
expect(p.returncode == 0 and received(out) == 300, "association -> bridge: 300 of 300 features", p.stderr + out)
# 2.-4. refused senders, one bridge reader watching all three attempts
s = start_sub(["sub", "--count", "1", "--timeout", "4"] + secure("bridge"))
p2 = run(["pub", "--count", "10", "--rate", "1000", "--timeout", "2"] + secure("intruder"))
expect(p2.returncode == 3 and "Not Allowed By Security" in p2.stderr, "intruder: writer refused", p2.stderr)
p3 = run(["pub", "--count", "10", "--rate", "1000", "--timeout", "2"] + secure("stranger"))
expect(p3.returncode == 3 and "create_participant" in p3.stderr, "stranger: participant refused", p3.stderr)
p4 = run(["pub", "--count", "10", "--rate", "1000", "--timeout", "2"])
expect(p4.returncode == 4, "unsecured participant: never matched", p4.stdout + p4.stderr)
out = finish(s)
expect(received(out) == 0, "bridge counted nothing from intruder, stranger and unsecured", out)
# 5. status readable by the monitor; the monitor may not publish it
s = start_sub(["status-sub", "--count", "20", "--timeout", "5"] + secure("monitor"))
p5 = run(["status-pub", "--count", "20", "--timeout", "5"] + secure("bridge"))
out = finish(s)
expect(p5.returncode == 0 and received(out) == 20, "bridge -> monitor: 20 of 20 status samples", p5.stderr + out)
p6 = run(["status-pub", "--count", "1", "--timeout", "1"] + secure("monitor"))
expect(p6.returncode == 3, "monitor: status writer refused", p6.stderr)
# 6. the intruder may not even read the activation
p7 = run(["sub", "--count", "1", "--timeout", "1"] + secure("intruder"))
expect(p7.returncode == 3 and "Not Allowed By Security" in p7.stderr, "intruder: activation reader refused", p7.stderr)
# 7. the controller itself
if len(sys.argv) > 5:
    import re
    ctl = subprocess.Popen([sys.argv[5], "--dds", domain, "--secure", sec, "bridge", "cycles=700"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    time.sleep(1.0)
    for who in (["--secure", sec, "intruder"], ["--secure", sec, "stranger"], []):
        run(["pub", "--count", "20", "--rate", "1000", "--timeout", "1"] + who)
    p8 = run(["pub", "--count", "50", "--rate", "200", "--timeout", "3"] + secure("association"))
    out = ctl.communicate(timeout=30)[0]
    m = re.search(r"features (\d+), commands", out)
    forwarded = int(m.group(1)) if m else -1
    acc = re.search(r"features_accepted: (\d+)", out)
    rej = sum(int(x) for x in re.findall(r"rejected_task\[[^\]]*\]: (\d+)", out))
    counted = (int(acc.group(1)) if acc else 0) + rej
    expect(p8.returncode == 0 and forwarded == 50 and counted == 50,
           "controller: counted exactly the association's 50 features, none of the refused senders'",
           "forwarded %d, counted %d\n%s" % (forwarded, counted, out))
if failures:
    sys.exit("dds security: %d failure(s): %s" % (len(failures), "; ".join(failures)))
print("dds security: all checks passed")
