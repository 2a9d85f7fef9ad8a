#!/usr/bin/env python3
"""A lost publisher is noticed (docs/transport.md "QoS"): lieact_controller --dds runs, a
publisher of rt/lieact/activation (lieact_dds_bench pub) sends for a second and is killed with
SIGKILL (no goodbye on the wire). Within the 500 ms liveliness lease the controller's DDS input
sees no live writer and sends a Stop: the controller ends in a protective stop with exactly one
stop request, and its DDS input counts one lost publisher.
usage: dds_liveliness.py <lieact_controller> <lieact_dds_bench> <domain>"""
import re, signal, subprocess, sys, time

controller, bench, domain = sys.argv[1:4]
ctl = subprocess.Popen([controller, "--dds", domain, "cycles=500"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True)
time.sleep(0.8)
pub = subprocess.Popen([bench, "pub", "--domain", domain, "--count", "100000", "--rate", "100", "--timeout", "3"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
time.sleep(1.2)
pub.send_signal(signal.SIGKILL)
pub.wait()
t_kill = time.monotonic()
out = ctl.communicate(timeout=30)[0]
state = re.search(r"state: ([^\n]*)", out)
stops = re.search(r"stop_requests: (\d+)", out)
lost = re.search(r"publishers lost (\d+)", out)
print("liveliness: state %s, stop_requests %s, publishers lost %s" % (
    state.group(1) if state else "?", stops.group(1) if stops else "?", lost.group(1) if lost else "?"))
bad = []
if not (state and state.group(1).startswith("protective stop (stop command)")):
    bad.append("controller not in a protective stop by a stop command")
if not (stops and stops.group(1) == "1"):
    bad.append("stop requests != 1")
if not (lost and lost.group(1) == "1"):
    bad.append("lost publishers != 1")
if bad:
    print(out)
    sys.exit("dds liveliness: " + "; ".join(bad))
print("dds liveliness: PASS")
