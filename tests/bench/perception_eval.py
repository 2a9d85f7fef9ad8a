#!/usr/bin/env python3
"""Compares a lieact_attention run against the full-frame baseline run of the same video.

usage: perception_eval.py <baseline_dir> <attention_dir> [label] [--list-misses]
Prints per-frame cost (p50/p99/max of total_ms and per stage, wall clock; and of the thread's
CPU time, cpu_total_ms / cpu_motion_ms, which on a shared machine leaves out the time other
processes held the core), the recall of the attention pipeline's faces against the baseline's
detections (IoU >= 0.5; a tracked face counts), the cost ratio baseline/attention (of the p50
and of the mean) and the bottom-up motion cost (convert + flow + regions). Then where the
recall is lost: each missed baseline box classified by what the pipeline had there, and the
baseline's own frame-to-frame stability (how many of its boxes have an IoU >= 0.5 partner in
its previous frame: what even a perfect tracker one frame late could report), and the recall
on the boxes the baseline keeps for 3 frames in a row; the recall on the persistent reference
(a baseline box counts when the baseline reports the same face, IoU >= 0.5 frame to frame, in a
run of >= n frames through it; n = 1 is every box) with the number of boxes each n drops; and
where the CPU time of the pipeline goes, by stage. Output is one markdown block
(docs/perception.md takes it as is). --list-misses (after the arguments) also lists the boxes
of the n = 3 reference the pipeline misses.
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


def load_regions(d):
    regs = {}
    for r in csv.DictReader(open(f"{d}/regions.csv")):
        if r["kind"] == "attention":
            regs.setdefault(int(r["frame"]), []).append(
                (int(r["x"]), int(r["y"]), int(r["w"]), int(r["h"]), float(r["inhibited"])))
    return regs


def hit_any(b, boxes):
    return any(iou(b, a) >= 0.5 for a in boxes)


def stats(v):
    return pct(v, 0.5), pct(v, 0.99), max(v) if v else float("nan"), sum(v) / len(v) if v else float("nan")


def persistence(bf):
    """Per baseline box (frame, index): the length of the longest run of consecutive frames
    through it in which the baseline reports the same face (each box with an IoU >= 0.5
    partner in the next frame's boxes), counting both directions."""
    back, fwd = {}, {}
    for k in sorted(bf):
        for i, b in enumerate(bf[k]):
            back[(k, i)] = 1 + max([back[(k - 1, j)] for j, a in enumerate(bf.get(k - 1, [])) if iou(a, b) >= 0.5],
                                   default=0)
    for k in sorted(bf, reverse=True):
        for i, b in enumerate(bf[k]):
            fwd[(k, i)] = 1 + max([fwd[(k + 1, j)] for j, a in enumerate(bf.get(k + 1, [])) if iou(a, b) >= 0.5],
                                  default=0)
    return {key: back[key] + fwd[key] - 1 for key in back}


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
    cpu = "cpu_total_ms" in at[0] and "cpu_total_ms" in bt[0]
    if cpu:
        b_cpu = [float(r["cpu_total_ms"]) for r in bt]
        a_cpu = [float(r["cpu_total_ms"]) for r in at]
        m_cpu = [float(r["cpu_motion_ms"]) for r in at]
        print("| per frame, thread CPU time (ms) | p50 | p99 | max | mean |")
        print("|---|---|---|---|---|")
        for name, v in [("full-frame cascade (baseline), CPU", b_cpu), ("attention pipeline (total), CPU", a_cpu),
                        ("bottom-up motion (convert+flow+regions), CPU", m_cpu)]:
            p50, p99, mx, mean = stats(v)
            print(f"| {name} | {p50:.2f} | {p99:.2f} | {mx:.2f} | {mean:.2f} |")
        print()
    if "cpu_detect_ms" in at[0]:
        # Where the pipeline's CPU time goes: each stage's sum over the run (the stages are
        # consecutive intervals of the frame), the detect stage split into new-view frames
        # (the whole frame searched) and the region searches of the other frames; and the
        # budget a given ratio to the baseline's mean leaves.
        n = len(at)
        nv = [r for r in at if r["new_view"] == "1"]
        tot = sum(float(r["cpu_total_ms"]) for r in at)
        print(f"pipeline CPU time by stage, summed over {n} frames ({tot:.0f} ms; 20x the baseline's mean "
              f"would be {n * sum(b_cpu) / len(b_cpu) / 20:.0f} ms):\n")
        print("| stage | ms | share | per frame |")
        print("|---|---|---|---|")
        rows = [("bottom-up motion (convert, flow, ego-motion, regions, cut test)", "cpu_motion_ms", at),
                ("tracks (NCC every frame, cascade checks)", "cpu_track_ms", at),
                ("attention map", "cpu_attention_ms", at),
                (f"detect, new views ({len(nv)} frames: whole frame)", "cpu_detect_ms", nv),
                ("detect, region searches (other frames)", "cpu_detect_ms", [r for r in at if r["new_view"] != "1"])]
        for name, col, rs in rows:
            v = sum(float(r[col]) for r in rs)
            print(f"| {name} | {v:.0f} | {v / tot:.2f} | {v / n:.2f} |")
        print()
    if cpu and "cpu_tracker_ms" in at[0]:
        # The thesis' detection-to-tracking cost ratio (5.2.2: about 12.7 with a Haar cascade):
        # the full-frame cascade's CPU time per frame against one tracker update of one face
        # (CamShift or NCC alone; and with the tracks' cascade checks shared out over the updates).
        steps = sum(int(r["tracker_steps"]) for r in at)
        if steps:
            upd = sum(float(r["cpu_tracker_ms"]) for r in at) / steps
            chk = sum(float(r["cpu_track_ms"]) for r in at) / steps
            bm = sum(b_cpu) / len(b_cpu)
            print(f"detection/tracking cost ratio (CPU): full-frame cascade {bm:.2f} ms per frame, tracker update "
                  f"{upd:.3f} ms per face ({steps} updates): {bm / upd:.1f}; with the tracks' cascade checks "
                  f"{chk:.3f} ms per update: {bm / chk:.1f}\n")
    px = [int(r["cascade_pixels"]) for r in at]
    bpx = [int(r["cascade_pixels"]) for r in bt]
    print(f"cost ratio baseline/attention: p50 {bp50 / ap50:.1f}x, mean {bmean / amean:.1f}x; "
          f"cascade pixels per frame: baseline {sum(bpx) / max(1, len(bpx)):.0f}, attention {sum(px) / max(1, len(px)):.0f}\n")
    if cpu:
        cb50, _, _, cbmean = stats(b_cpu)
        ca50, _, _, camean = stats(a_cpu)
        print(f"cost ratio in CPU time: p50 {cb50 / ca50:.1f}x, mean {cbmean / camean:.1f}x\n")
    print(f"recall vs baseline detections (IoU >= 0.5, tracks count): {hit}/{total} = {recall:.3f}; "
          f"pipeline faces reported {n_att} ({n_det} detect, {n_att - n_det} track)\n")
    # Where the recall is lost.
    regs = load_regions(att)
    why = {}
    for k, boxes in bf.items():
        for b in boxes:
            if hit_any(b, af.get(k, [])):
                continue
            best = max([iou(b, a) for a in af.get(k, [])], default=0.0)
            cx, cy = b[0] + b[2] / 2, b[1] + b[3] / 2
            inreg = [r for r in regs.get(k, []) if r[0] <= cx < r[0] + r[2] and r[1] <= cy < r[1] + r[3]]
            if best >= 0.2:
                c = "a pipeline face overlaps it, IoU 0.2-0.5 (other scale or place)"
            elif best > 0:
                c = "a pipeline face overlaps it, IoU < 0.2"
            elif inreg:
                c = "in a region of attention, not found there" + (" (inhibited)" if inreg[0][4] > 0.5 else "")
            else:
                c = "no region of attention, no track there"
            why[c] = why.get(c, 0) + 1
    print("missed baseline boxes by cause:")
    for c, n in sorted(why.items(), key=lambda x: -x[1]):
        print(f"- {c}: {n}")
    print()
    # The reference's own stability: a box with an IoU >= 0.5 partner in the previous frame's
    # baseline boxes could be reported by a perfect tracker one frame late; the others are
    # born in this frame (the detector's frame-to-frame flicker).
    prev = sum(1 for k, boxes in bf.items() for b in boxes if hit_any(b, bf.get(k - 1, [])))
    print(f"baseline boxes with a partner in the baseline's previous frame (IoU >= 0.5): {prev}/{total} = "
          f"{prev / total if total else float('nan'):.3f} (the recall of its own detections one frame late)\n")
    kept = [(k, b) for k, boxes in bf.items() for b in boxes
            if hit_any(b, bf.get(k - 1, [])) and hit_any(b, bf.get(k - 2, []))]
    kh = sum(1 for k, b in kept if hit_any(b, af.get(k, [])))
    print(f"recall on the baseline boxes present 3 frames in a row: {kh}/{len(kept)} = "
          f"{kh / len(kept) if kept else float('nan'):.3f}\n")
    # The persistent reference: a baseline box is ground truth when the baseline reports the
    # same face (IoU >= 0.5 frame to frame) in a run of at least n consecutive frames through
    # it (before or after it: the first frames of a face count). Boxes in shorter runs are the
    # detector's flicker (false positives, a face reported at another scale or place for a
    # frame or two) and are dropped from the reference; how many is printed.
    run = persistence(bf)
    print("persistent reference (baseline boxes in a run of >= n frames of the same face):\n")
    print("| n | reference boxes | dropped | found | recall |")
    print("|---|---|---|---|---|")
    for n in (1, 2, 3, 5):
        ref = [(k, i) for (k, i), r in run.items() if r >= n]
        found = sum(1 for k, i in ref if hit_any(bf[k][i], af.get(k, [])))
        print(f"| {n} | {len(ref)} | {total - len(ref)} | {found} | {found / len(ref) if ref else float('nan'):.3f} |")
        if n == 3:
            summary = (f"recall on the persistent reference (n = 3): {found}/{len(ref)} = "
                       f"{found / len(ref) if ref else float('nan'):.3f} ({total - len(ref)} flickering boxes dropped)")
    print()
    print(summary + "\n")
    if "--list-misses" in sys.argv:
        for (k, i), r in sorted(run.items()):
            b = bf[k][i]
            if r >= 3 and not hit_any(b, af.get(k, [])):
                best = max([(iou(b, a), a) for a in af.get(k, [])], default=(0.0, None))
                print(f"miss frame {k} box {b[:4]} run {r} best IoU {best[0]:.2f} {best[1]}")


if __name__ == "__main__":
    main()
