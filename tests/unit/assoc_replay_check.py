#!/usr/bin/env python3
"""lieact_assoc replay against a closed form: a target moving on a circle in the image of a
static camera looking down, recorded at 30 Hz with a tick every frame. Each output must be
gain * R_bc * Z * (du / fx, dv / fy, 0) of its frame (R_bc = rotation pi about x:
(x, y, z) -> (x, -y, -z)); frames below the deadband give no output.
usage: assoc_replay_check.py <lieact_assoc> <config> <workdir>"""
import math, os, subprocess, sys

tool, cfg, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
fx = fy = 500.0
gain, depth, frame_ns = 0.8, 0.9, 33_333_333
t0 = 1_000_000_000
lines = ["# joints at the RV-6S ready configuration", "joints,%d,0,0,1.5707963267948966,0,1.5707963267948966,0" % t0]
expect = []
u, v = 320.0, 240.0
for k in range(60):
    a0, a1 = 2 * math.pi * k / 60, 2 * math.pi * (k + 1) / 60
    du, dv = 40 * (math.cos(a1) - math.cos(a0)), 40 * (math.sin(a1) - math.sin(a0))
    if k == 30:
        du, dv = 0.1, -0.1  # below the 0.5 mm deadband (0.1 px at 0.9 m = 0.18 mm)
    b, e = t0 + k * frame_ns, t0 + (k + 1) * frame_ns
    lines.append("pixel,1,%d,%d,%.9f,%.9f,%.12f,%.12f,%.3f" % (b, e, u, v, du, dv, depth))
    lines.append("tick,%d" % (e + 2_000_000))
    d = (depth * du / fx, depth * dv / fy)
    if math.hypot(*d) > 0.0005:
        expect.append((gain * d[0], -gain * d[1], 0.0))
    u, v = u + du, v + dv
    # the arm does not move in the recording: joints repeat each frame
    lines.append("joints,%d,0,0,1.5707963267948966,0,1.5707963267948966,0" % e)
rec = os.path.join(work, "visual_target.features")
open(rec, "w").write("\n".join(lines) + "\n")
out = os.path.join(work, "visual_target.out.csv")
r = subprocess.run([tool, "--config", cfg, "--features", rec, "--out", out], capture_output=True, text=True)
sys.stderr.write(r.stderr)
if r.returncode != 0:
    sys.exit("lieact_assoc exited %d" % r.returncode)
rows = [l.split(",") for l in open(out).read().splitlines()[1:]]
if len(rows) != len(expect):
    sys.exit("outputs: %d, expected %d" % (len(rows), len(expect)))
worst = 0.0
for row, ex in zip(rows, expect):
    if row[-1] != "sent":
        sys.exit("refused: %s" % row[-1])
    w = [float(x) for x in row[2:5]]
    vv = [float(x) for x in row[5:8]]
    worst = max(worst, max(abs(x) for x in w), max(abs(a - b) for a, b in zip(vv, ex)))
print("assoc replay: %d outputs, worst deviation from the closed form %.3e m" % (len(rows), worst))
if worst > 1e-9:
    sys.exit("deviation above 1e-9")
