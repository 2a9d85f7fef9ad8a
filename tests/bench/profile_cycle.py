#!/usr/bin/env python3
"""Per-function profile of one control cycle on a QEMU Cortex-M board (issue 16).

Usage: profile_cycle.py <machine> <bench_control_target.elf> [image words ...]
  e.g. profile_cycle.py mps2-an385 build/cortex-m3/tests/bench/bench_control_target.elf profile=3 warm=50

QEMU 7.2 of Debian ships no TCG plugins, so the count comes from its execution log: the image
runs with -singlestep (one guest instruction per translation block) and -d exec,nochain (a log
line per executed block), i.e. one line per executed instruction. The instructions between the
calls of lieact_profile_begin and lieact_profile_end (one ControlTask::cycle) are attributed
  - per function: the innermost source function of the instruction (inlined frames resolved
    through the image's DWARF with addr2line -i), "self" instructions;
  - per phase of the cycle: the outermost frame below ControlTask::cycle, through a shadow call
    stack (bl / blx push their return address, reaching it pops), so an out-of-line helper
    (__aeabi_fmul, a Fixed division) is charged to the phase that called it.
Prints two markdown tables. Exact instruction counts (not sampled); the wrapper calls and the
marker functions themselves are outside the window.
"""
import collections
import os
import re
import subprocess
import sys
import tempfile
import threading

PHASES = [  # (name, regex on a demangled frame name) in priority order: the first phase with
    # a matching frame anywhere in the (logical) call stack wins; the servo's own step is the
    # container of several phases, so it comes last.
    ("motion step (generator)", r"MotionGenerator<.*>::step\(|JointMotionGenerator<.*>::step\("),
    ("target update (set_target)", r"::set_global_target|MotionGenerator<.*>::set_target"),
    ("FK + Jacobian (servo)", r"forward_and_jacobian"),
    ("damped solve", r"solve_increment"),
    ("joint limits (rescale, filter)", r"::apply_increment|limit_scale|filter_joint"),
    ("status (FK, fields)", r"::fill_status"),
    ("inbox drain + validation", r"::take_latched|::in_sequence|::handle_feature|::handle_command|::handle\(|admit_feature|SpscQueue|::check_link|::accepts_targets|check_pose_target"),
    ("feedback / overrun checks", r"::check_feedback|::check_overrun"),
    ("gripper", r"::step_gripper|GripperTracker"),
    ("tool frame + pose error", r"spatial_increment|flange_T_tool|SE3<.*>::operator\*"),
    ("singularity / limit look-ahead, servo rest", r"CartesianServo<.*>::step\(|::stop_time|CartesianServo<.*>::finish|::step_motion"),
]


def tool(name):
    return os.environ.get("LIEACT_" + name.upper().replace("-", "_"), "arm-none-eabi-" + name)


def symbols(elf):
    out = subprocess.run([tool("nm"), "-C", elf], capture_output=True, text=True, check=True).stdout
    syms = {}
    for line in out.splitlines():
        parts = line.split(" ", 2)
        if len(parts) == 3:
            syms[parts[2]] = int(parts[0], 16)
    return syms


def calls(elf):
    """Addresses of bl / blx instructions -> return address."""
    out = subprocess.run([tool("objdump"), "-d", "--no-show-raw-insn", elf], capture_output=True, text=True, check=True).stdout
    res = {}
    addrs = []
    for line in out.splitlines():
        m = re.match(r"\s*([0-9a-f]+):\s+(\S+)", line)
        if not m:
            continue
        a = int(m.group(1), 16)
        addrs.append((a, m.group(2)))
    for k, (a, mn) in enumerate(addrs):
        if mn in ("bl", "blx") and k + 1 < len(addrs):
            res[a] = addrs[k + 1][0]
    return res


def trace(machine, elf, words):
    fd, fifo = tempfile.mkstemp(prefix="lieact-trace.")
    os.close(fd)
    os.unlink(fifo)
    os.mkfifo(fifo)
    args = ",".join(["arg=" + os.path.basename(elf)] + ["arg=" + w for w in words])
    cmd = ["qemu-system-arm", "-M", machine, "-nographic", "-monitor", "none", "-serial", "none",
           "-singlestep", "-d", "exec,nochain", "-D", fifo,
           "-chardev", "stdio,id=semihosting,signal=off",
           "-semihosting-config", "enable=on,target=native,chardev=semihosting," + args, "-kernel", elf]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stdin=subprocess.DEVNULL)
    console = []
    t = threading.Thread(target=lambda: console.append(proc.stdout.read()))
    t.start()
    syms = symbols(elf)
    begin, end = syms["lieact_profile_begin"] & ~1, syms["lieact_profile_end"] & ~1
    pcs = []
    state = 0  # 0: before begin, 1: inside begin, 2: recording
    pat = re.compile(r"\[[0-9a-f]+/([0-9a-f]+)/")
    with open(fifo, "r", errors="replace") as f:
        for line in f:
            m = pat.search(line)
            if not m:
                continue
            pc = int(m.group(1), 16)
            if state == 0:
                if pc == begin:
                    state = 1
            elif state == 1:
                if not (begin <= pc < begin + 8):
                    state = 2
                    pcs.append(pc)
            elif state == 2:
                if pc == end:
                    state = 3
                else:
                    pcs.append(pc)
    proc.wait()
    t.join()
    os.unlink(fifo)
    return pcs, b"".join(console).decode(errors="replace")


def inline_chains(elf, addrs):
    """address -> list of function names, outermost first (addr2line -i)."""
    inp = "\n".join("%x" % a for a in addrs) + "\n"
    out = subprocess.run([tool("addr2line"), "-e", elf, "-a", "-i", "-f", "-C"], input=inp,
                         capture_output=True, text=True, check=True).stdout.splitlines()
    res = {}
    cur = None
    names = []
    k = 0
    while k < len(out):
        line = out[k]
        if re.match(r"^0x[0-9a-f]+$", line):
            if cur is not None:
                res[cur] = list(reversed(names))
            cur = int(line, 16)
            names = []
            k += 1
            continue
        names.append(line)
        k += 2  # function, then file:line
    if cur is not None:
        res[cur] = list(reversed(names))
    return res


def short(name, width=90):
    # Drop template arguments for readability: Foo<...>::bar(...) -> Foo<>::bar
    s = name
    prev = None
    while prev != s:
        prev = s
        s = re.sub(r"<[^<>]*>", "<>", s)
    s = re.sub(r"\(.*\)( const)?$", "", s)
    s = s.replace("lieact::", "")
    return s if len(s) <= width else s[: width - 3] + "..."


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    machine, elf, words = sys.argv[1], sys.argv[2], sys.argv[3:]
    pcs, console = trace(machine, elf, words)
    if not pcs:
        print("profile_cycle: no instructions between the markers; console:\n" + console)
        return 1
    ret_of = calls(elf)
    # Shadow call stack: the call sites of the frames below the current instruction.
    stacks = []
    stack = []
    rets = []
    for pc in pcs:
        while rets and pc == rets[-1]:
            rets.pop()
            stack.pop()
        stacks.append(tuple(stack))
        r = ret_of.get(pc)
        if r is not None:
            stack.append(pc)
            rets.append(r)
    uniq = set(pcs)
    for s in set(stacks):
        uniq.update(s)
    chains = inline_chains(elf, sorted(uniq))
    total = len(pcs)
    self_count = collections.Counter()
    phase_count = collections.Counter()
    phase_res = [(n, re.compile(r)) for n, r in PHASES]
    detail = os.environ.get("LIEACT_PROFILE_DETAIL", "") != ""
    child_count = collections.defaultdict(collections.Counter)
    memo = {}
    # LIEACT_PROFILE_SKIP=<regex>: charge "self" to the innermost frame (of the logical call
    # stack) not matching it, e.g. 'detail::|operator|_raw|mul_portable|div_portable|__' shows
    # which source functions spend the arithmetic kernels' instructions.
    skip = os.environ.get("LIEACT_PROFILE_SKIP", "")
    skip_re = re.compile(skip) if skip else None
    for pc, st in zip(pcs, stacks):
        here = chains.get(pc, ["??"])
        if skip_re is None:
            self_count[here[-1] if here else "??"] += 1
        else:
            full = [fr for site in st for fr in chains.get(site, ["??"])] + here
            self_count[next((fr for fr in reversed(full) if not skip_re.search(fr)), "??")] += 1
        key = (st, pc)
        hit = memo.get(key)
        if hit is None:
            chain = []
            for site in st:
                chain.extend(chains.get(site, ["??"]))
            chain.extend(here)
            phase = next((n for n, r in phase_res if any(r.search(fr) for fr in chain)), "rest of cycle()")
            child = None
            if detail:
                # The frame just below the (innermost) one that named the phase.
                rx = dict(phase_res).get(phase)
                at = max((k for k, fr in enumerate(chain) if rx is not None and rx.search(fr)), default=-1)
                child = short(chain[at + 1], 70) if 0 <= at < len(chain) - 1 else "(itself)"
            hit = (phase, child)
            memo[key] = hit
        phase_count[hit[0]] += 1
        if detail:
            child_count[hit[0]][hit[1]] += 1
    print("one control cycle: %d instructions (%s %s)\n" % (total, os.path.basename(elf), " ".join(words)))
    print("| phase of the cycle | instructions | share |\n|---|---:|---:|")
    for n, c in sorted(phase_count.items(), key=lambda x: -x[1]):
        print("| %s | %d | %.1f %% |" % (n, c, 100.0 * c / total))
    if detail:
        print("\n| phase: frames called from it (inclusive) | instructions |\n|---|---:|")
        for n, _ in sorted(phase_count.items(), key=lambda x: -x[1]):
            for ch, c in child_count[n].most_common(6):
                print("| %s: `%s` | %d |" % (n, ch.replace("|", "\\|"), c))
    print("\n| function (self, inlined frames resolved) | instructions | share |\n|---|---:|---:|")
    merged = collections.Counter()
    for n, c in self_count.items():
        merged[short(n)] += c
    top = int(os.environ.get("LIEACT_PROFILE_TOP", "30"))
    for n, c in merged.most_common(top):
        print("| `%s` | %d | %.1f %% |" % (n.replace("|", "\\|"), c, 100.0 * c / total))
    rest = total - sum(c for _, c in merged.most_common(top))
    print("| (%d other functions) | %d | %.1f %% |" % (max(len(merged) - top, 0), rest, 100.0 * rest / total))
    return 0


if __name__ == "__main__":
    sys.exit(main())
