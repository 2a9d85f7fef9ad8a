#!/usr/bin/env python3
"""Compares a lieact_attention run against the full-frame baseline run of the same video.

usage: perception_eval.py <baseline_dir> <attention_dir> [label]
Prints per-frame cost (p50/p99/max of total_ms and per stage), the recall of the attention
pipeline's faces against the baseline's detections (IoU >= 0.5; a tracked face counts), the
cost ratio baseline/attention (of the p50 and of the mean) and the bottom-up motion cost
(convert + flow + regions). Output is one markdown block (docs/perception.md takes it as is).
"""
import csv
import sys


def load_faces(d):
    faces = {}
    for r in csv.DictReader(open(f"{d}/faces.csv")):
        faces.setdefault(int(r["frame"]), []).append(
            (int(r["x"]), int(r["y"]), int(r["w"]), int(r["h"]), r["source"]))
    return faces


def load_timing(d):
    return list(csv.DictReader(open(f"{d}/timing.csv")))


def iou(a, b):
    ax1, ay1, ax2, ay2 = a[0], a[1], a[0] + a[2], a[1] + a[3]
    bx1, by1, bx2, by2 = b[0], b[1], b[0] + b[2], b[1] + b[3]
    iw, ih = max(0, min(ax2, bx2) - max(ax1, bx1)), max(0, min(ay2, by2) - max(ay1, by1))
    i = iw * ih
    u = a[2] * a[3] + b[2] * b[3] - i
    return i / u if u > 0 else 0.0


def pct(v, q):
    v = sorted(v)
    if not v:
        return float("nan")
    k = min(len(v) - 1, max(0, int(round(q * (len(v) - 1)))))
    return v[k]


def stats(v):
    return pct(v, 0.5), pct(v, 0.99), max(v) if v else float("nan"), sum(v) / len(v) if v else float("nan")


def main():
    base, att = sys.argv[1], sys.argv[2]
    label = sys.argv[3] if len(sys.argv) > 3 else att
    bf, af = load_faces(base), load_faces(att)
    bt, at = load_timing(base), load_timing(att)
    total = hit = 0
    for k, boxes in bf.items():
        for b in boxes:
            total += 1
            if any(iou(b, a) >= 0.5 for a in af.get(k, [])):
                hit += 1
    recall = hit / total if total else float("nan")
    n_att = sum(len(v) for v in af.values())
    n_det = sum(1 for v in af.values() for a in v if a[4] == "detect")
    b_tot = [float(r["total_ms"]) for r in bt]
    a_tot = [float(r["total_ms"]) for r in at]
    motion = [float(r["convert_ms"]) + float(r["flow_ms"]) + float(r["regions_ms"]) for r in at]
    bp50, bp99, bmax, bmean = stats(b_tot)
    ap50, ap99, amax, amean = stats(a_tot)
    mp50, mp99, mmax, mmean = stats(motion)
    print(f"### {label}\n")
    print(f"frames: baseline {len(bt)}, attention {len(at)}\n")
    print("| per frame (ms) | p50 | p99 | max | mean |")
    print("|---|---|---|---|---|")
    print(f"| full-frame cascade (baseline) | {bp50:.2f} | {bp99:.2f} | {bmax:.2f} | {bmean:.2f} |")
    print(f"| attention pipeline (total) | {ap50:.2f} | {ap99:.2f} | {amax:.2f} | {amean:.2f} |")
    for c in ["convert_ms", "flow_ms", "regions_ms", "attention_ms", "detect_ms", "track_ms"]:
        v = [float(r[c]) for r in at]
        p50, p99, mx, mean = stats(v)
        print(f"| - {c[:-3]} | {p50:.2f} | {p99:.2f} | {mx:.2f} | {mean:.2f} |")
    print(f"| bottom-up motion (convert+flow+regions) | {mp50:.2f} | {mp99:.2f} | {mmax:.2f} | {mmean:.2f} |")
    print()
    px = [int(r["cascade_pixels"]) for r in at]
    bpx = [int(r["cascade_pixels"]) for r in bt]
    print(f"cost ratio baseline/attention: p50 {bp50 / ap50:.1f}x, mean {bmean / amean:.1f}x; "
          f"cascade pixels per frame: baseline {sum(bpx) / max(1, len(bpx)):.0f}, attention {sum(px) / max(1, len(px)):.0f}\n")
    print(f"recall vs baseline detections (IoU >= 0.5, tracks count): {hit}/{total} = {recall:.3f}; "
          f"pipeline faces reported {n_att} ({n_det} detect, {n_att - n_det} track)\n")


if __name__ == "__main__":
    main()
