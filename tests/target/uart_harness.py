#!/usr/bin/env python3
"""Host side of the UART0 end-to-end test (tests/target/uart_loopback.cpp).

Listens on a unix socket in a private temporary directory, starts the image under QEMU with
UART0 attached to it (LIEACT_QEMU_UART=unix:<path>, boards/cortex-m/qemu-run.sh), and runs the
exchange the image documents. The semihosting console of the image is passed through.
Exit status: 0 when every byte matched and the image exited with 0.
Timeouts here only guard against hangs; no check depends on wall-clock time.
"""
import argparse
import os
import random
import socket
import subprocess
import sys
import tempfile
import threading


class Link:
    def __init__(self, conn):
        self.conn = conn
        self.buf = bytearray()

    def read_exact(self, n):
        while len(self.buf) < n:
            chunk = self.conn.recv(65536)
            if not chunk:
                raise EOFError(f"link closed with {len(self.buf)} of {n} bytes")
            self.buf += chunk
        out = bytes(self.buf[:n])
        del self.buf[:n]
        return out

    def read_line(self):
        while b"\n" not in self.buf:
            chunk = self.conn.recv(65536)
            if not chunk:
                raise EOFError("link closed before end of line")
            self.buf += chunk
        i = self.buf.index(b"\n") + 1
        out = bytes(self.buf[:i])
        del self.buf[:i]
        return out.decode("ascii", "replace")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--run", required=True, help="qemu-run.sh")
    ap.add_argument("--machine", required=True)
    ap.add_argument("--image", required=True)
    ap.add_argument("--seed", type=int, default=int(os.environ.get("LIEACT_SEED", "20261213")))
    ap.add_argument("--echo", type=int, default=3000)
    ap.add_argument("--over", type=int, default=300)
    ap.add_argument("--burst", type=int, default=2000)
    ap.add_argument("--timeout", type=float, default=120.0)
    a = ap.parse_args()
    print(f"uart_harness: seed {a.seed} (override with LIEACT_SEED)", flush=True)
    rng = random.Random(a.seed)
    pattern = bytes(rng.randrange(256) for _ in range(a.echo))

    failures = []
    with tempfile.TemporaryDirectory(prefix="lieact-uart-") as tmp:
        path = os.path.join(tmp, "uart0.sock")
        srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        srv.bind(path)
        srv.listen(1)
        srv.settimeout(a.timeout)
        env = dict(os.environ, LIEACT_QEMU_UART=f"unix:{path}")
        proc = subprocess.Popen(
            [a.run, a.machine, a.image, f"echo={a.echo}", f"over={a.over}", f"burst={a.burst}"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        try:
            conn, _ = srv.accept()
            conn.settimeout(a.timeout)
            link = Link(conn)
            line = link.read_line()
            if line != "LIEACT UART READY\n":
                failures.append(f"banner {line!r}")
            sender = threading.Thread(target=lambda: conn.sendall(pattern))
            sender.start()
            back = link.read_exact(a.echo)
            sender.join()
            want = bytes((b + 1) & 0xFF for b in pattern)
            if back != want:
                bad = next(i for i in range(a.echo) if back[i] != want[i])
                failures.append(f"echo differs first at byte {bad}")
            if link.read_line() != "PHASE2\n":
                failures.append("no PHASE2")
            conn.sendall(bytes(i & 0xFF for i in range(a.over)))
            if link.read_line() != "PHASE3\n":
                failures.append("no PHASE3")
            conn.sendall(bytes((7 * i) & 0xFF for i in range(100)))
            if link.read_line() != "PHASE4\n":
                failures.append("no PHASE4")
            # Held line: sendall returns once the bytes are in the socket; QEMU takes them
            # as the image frees its ring.
            conn.sendall(bytes((11 * i + 3) & 0xFF for i in range(a.over)))
            burst = link.read_exact(a.burst)
            if burst != bytes((13 * i + 5) & 0xFF for i in range(a.burst)):
                failures.append("transmit burst differs")
            done = link.read_line()
            if done != "DONE 0\n":
                failures.append(f"image reported {done.strip()!r}")
            print(f"uart_harness: echo {a.echo} B, overflow phase {a.over} B, held phase {a.over} B, burst {a.burst} B exchanged", flush=True)
        except (OSError, EOFError, StopIteration) as e:
            failures.append(f"link: {e}")
        try:
            out, err = proc.communicate(timeout=a.timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
            failures.append("QEMU did not exit")
        sys.stdout.write(out.decode(errors="replace"))
        sys.stderr.write(err.decode(errors="replace"))
        if proc.returncode != 0:
            failures.append(f"image exit status {proc.returncode}")
    for f in failures:
        print(f"uart_harness: FAIL: {f}")
    print("uart_harness: " + ("PASS" if not failures else "FAILED"))
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
