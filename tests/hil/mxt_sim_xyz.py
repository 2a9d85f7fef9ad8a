#!/usr/bin/env python3
"""lieact_mxt_sim's XYZ feedback from the bytes of the public layout (protocols.md): a null
handshake and 60 moves (one small seeded step per cycle, within the per-cycle limit) ask for
the XYZ of the command (payload 0, type 1), of the filter (slot 1, type 4) and the joints
(slot 2, type 2); x, y, z (mm) must match forward kinematics computed here from the DH table
of host/data/robots/mitsubishi_rv6s.json (standard DH, an implementation of its own) within
0.05 mm, and the rotation Rz(C) Ry(B) Rx(A) of the reply's A, B, C the table's within 2e-5.
  mxt_sim_xyz.py <lieact_mxt_sim> <mitsubishi_rv6s.json> [seed]
Prints PASS or the first mismatch; exit 0 / 1."""
import json, math, random, socket, struct, subprocess, sys, time


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def dh(theta, d, a, alpha):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]


def fk(rows, q):
    t = [[1 if i == j else 0 for j in range(4)] for i in range(4)]
    for r, qi in zip(rows, q):
        t = matmul(t, dh(r["theta_offset"] + qi, r["d"], r["a"], r["alpha"]))
    return t


def rpy(a, b, c):
    ca, sa, cb, sb, cc, sc = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(c), math.sin(c)
    return [[cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa],
            [sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa],
            [-sb, cb * sa, cb * ca]]


def datagram(cmd, q, cc, types):
    b = bytearray(196)
    struct.pack_into("<HHHH", b, 0, cmd, 2 if cmd == 1 else 0, types[0], 0)
    struct.pack_into("<8f", b, 8, *(list(q) + [0.0] * (8 - len(q))))
    struct.pack_into("<I", b, 60, cc)
    for k, t in enumerate(types[1:]):
        struct.pack_into("<H", b, 64 + 44 * k, t)
    return bytes(b)


def check(reply, q, rows, where):
    for off, name in ((8, "command"), (68, "filter")):
        x, y, z, a, b, c = struct.unpack_from("<6f", reply, off)
        t = fk(rows, q)
        want = [t[0][3] * 1e3, t[1][3] * 1e3, t[2][3] * 1e3]
        if max(abs(u - v) for u, v in zip((x, y, z), want)) > 0.05:
            return "%s %s: xyz %s, table %s" % (where, name, (x, y, z), want)
        r = rpy(a, b, c)
        err = max(abs(r[i][j] - t[i][j]) for i in range(3) for j in range(3))
        if err > 2e-5:
            return "%s %s: rotation of A B C %s off by %.2e" % (where, name, (a, b, c), err)
    return None


def main():
    sim, table = sys.argv[1], sys.argv[2]
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 20261224
    print("mxt_sim_xyz: seed %d" % seed)
    rows = json.load(open(table))["dh"]
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.settimeout(2.0)
    port = 21000 + (seed % 20000)
    p = subprocess.Popen([sim, "--port", str(port), "--filter-ms", "0", "--quiet"], stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True)
    try:
        time.sleep(0.3)
        types = (1, 4, 2, 0)
        s.sendto(datagram(0, [0.0] * 6, 1, types), ("127.0.0.1", port))
        reply, _ = s.recvfrom(512)
        q = list(struct.unpack_from("<6f", reply, 112))  # slot 2: the commanded joints
        # the filter without lag (--filter-ms 0) answers the command's pose too
        bad = check(reply, q, rows, "handshake")
        rng = random.Random(seed)
        step = [rng.uniform(-1, 1) * 1e-3 for _ in range(6)]
        for n in range(60):
            if bad:
                break
            if n % 20 == 0:
                step = [rng.uniform(-1, 1) * 1e-3 for _ in range(6)]
            q = [struct.unpack("<f", struct.pack("<f", v + dv))[0] for v, dv in zip(q, step)]
            s.sendto(datagram(1, q, 2 + n, types), ("127.0.0.1", port))
            reply, _ = s.recvfrom(512)
            if struct.unpack_from("<H", reply, 6)[0] != 0:
                bad = "move %d refused (error %d)" % (n, struct.unpack_from("<H", reply, 6)[0])
                break
            if struct.unpack_from("<H", reply, 2)[0] != 1:
                bad = "move %d: reply type %d, not XYZ" % (n, struct.unpack_from("<H", reply, 2)[0])
                break
            bad = check(reply, q, rows, "move %d" % n)
        s.sendto(datagram(255, [0.0] * 6, 100, (0, 0, 0, 0)), ("127.0.0.1", port))
    finally:
        try:
            p.wait(timeout=3)
        except subprocess.TimeoutExpired:
            p.kill()
    if bad:
        print("mxt_sim_xyz: FAIL: " + bad)
        return 1
    print("mxt_sim_xyz: PASS (61 replies, XYZ of the command and the filter against the DH table)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
