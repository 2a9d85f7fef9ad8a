#!/usr/bin/env python3
"""lieact_assoc replay against a closed form (assoc_record.visual_target): every output must be
gain * R_bc * Z * (du / fx, dv / fy, 0) of its frame, with no rotation; the frame below the
deadband gives no output.
usage: assoc_replay_check.py <lieact_assoc> <config> <workdir>"""
import os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import assoc_record  # noqa: E402

tool, cfg, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
rec = os.path.join(work, "visual_target.features")
expect = assoc_record.visual_target(rec)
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
