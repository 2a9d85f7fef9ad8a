"""Recorded features for the association tests (lieact_assoc replay and the DDS end-to-end
run): a target moving in the image of a static camera looking down (config
data/assoc/visual_target.cfg: fx = fy = 500 px, R_bc = rotation pi about x, so a camera
displacement (x, y) is (x, -y) in the base), 30 frames per second, a tick 2 ms after each
frame. The closed form of every output: gain * Z * (du / fx, -dv / fy, 0)."""
import math

FX = FY = 500.0
GAIN, DEPTH, FRAME_NS, DEADBAND = 0.8, 0.9, 33_333_333, 0.0005
READY = "0,0,1.5707963267948966,0,1.5707963267948966,0"


def visual_target(path, t0=1_000_000_000, frames=60, drift=(-0.08, 0.06)):
    """Writes the recording; returns the expected base-frame translation of each output.
    The target drifts by `drift` (m, base x y, after the gain) with a wobble that sums to
    zero, and one frame below the deadband (frame 30)."""
    k = GAIN * DEPTH / FX
    du0, dv0 = drift[0] / k / frames, -drift[1] / k / frames
    lines = ["# joints at the RV-6S ready configuration", "joints,%d,%s" % (t0, READY)]
    expect = []
    u, v = 320.0, 240.0
    for i in range(frames):
        a0, a1 = 2 * math.pi * i / frames, 2 * math.pi * (i + 1) / frames
        du, dv = du0 + 3 * (math.cos(a1) - math.cos(a0)), dv0 + 3 * (math.sin(a1) - math.sin(a0))
        if i == 30:
            du, dv = 0.1, -0.1  # 0.18 mm: below the 0.5 mm deadband
        b, e = t0 + i * FRAME_NS, t0 + (i + 1) * FRAME_NS
        lines.append("pixel,1,%d,%d,%.9f,%.9f,%.12f,%.12f,%.3f" % (b, e, u, v, du, dv, DEPTH))
        lines.append("tick,%d" % (e + 2_000_000))
        d = (DEPTH * du / FX, DEPTH * dv / FY)
        if math.hypot(*d) > DEADBAND:
            expect.append((GAIN * d[0], -GAIN * d[1], 0.0))
        u, v = u + du, v + dv
        lines.append("joints,%d,%s" % (e, READY))  # the arm does not move in the recording
    open(path, "w").write("\n".join(lines) + "\n")
    return expect
