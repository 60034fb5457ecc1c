#!/usr/bin/env python3
"""independent_rig.py - rig data that cranesim did not make.

A LuGre friction element (Canudas de Wit, Olsson, Astrom, Lischinsky 1995)
driven by an imposed velocity chirp, integrated here in plain Python by an
exponential integrator of the bristle equation (exact for coefficients
frozen over a step; the step is refined until the force changes by less
than 1e-6 N), with seeded Gaussian noise on the force.  None of cranesim's
code, integrators or interpolation is used, so a fit of these data checks
the tool against an implementation it does not share.

    dz/dt = v - sigma0 |v| z / g(v),  g(v) = F_c + (F_s - F_c) exp(-(v/v_s)^2)
    F     = sigma0 z + sigma1 dz/dt + sigma2 v

usage: independent_rig.py OUT.csv [--seed N] [--noise SIGMA] [--duration S]
       [--sigma0 ..] [--sigma1 ..] [--sigma2 ..] [--fc ..] [--fs ..] [--vs ..]
The chirp: frequency swept linearly from 0.2 to 5 Hz, amplitude swept
geometrically from 2 v_s to 100 v_s, over the duration; samples every 1 ms.
"""
import argparse
import math
import random
import sys


def velocity(t, T, vs):
    f0, f1 = 0.2, 5.0
    phase = 2 * math.pi * (f0 * t + 0.5 * (f1 - f0) / T * t * t)
    amp = 2 * vs * (50.0 ** (t / T))
    return amp * math.sin(phase)


def simulate(p, T, dt_out, sub):
    """(t, v, F) every dt_out, with `sub` exponential steps per sample"""
    s0, s1, s2, fc, fs, vs = p
    h = dt_out / sub
    z, t = 0.0, 0.0
    rows = []
    n = int(round(T / dt_out))
    for k in range(n + 1):
        t = k * dt_out
        v = velocity(t, T, vs)
        g = fc + (fs - fc) * math.exp(-(v / vs) ** 2)
        zdot = v - s0 * abs(v) * z / g
        rows.append((t, v, s0 * z + s1 * zdot + s2 * v))
        if k == n:
            break
        for j in range(sub):  # z over (t, t + dt_out): v frozen at each step's midpoint
            vm = velocity(t + (j + 0.5) * h, T, vs)
            gm = fc + (fs - fc) * math.exp(-(vm / vs) ** 2)
            a = s0 * abs(vm) / gm
            if a * h > 1e-12:
                e = math.exp(-a * h)
                z = z * e + vm / a * (1 - e)
            else:
                z += vm * h
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--noise", type=float, default=0.01, help="N, standard deviation of the force noise")
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--sigma0", type=float, default=1e5)
    ap.add_argument("--sigma1", type=float, default=math.sqrt(1e5))
    ap.add_argument("--sigma2", type=float, default=0.4)
    ap.add_argument("--fc", type=float, default=1.0)
    ap.add_argument("--fs", type=float, default=1.5)
    ap.add_argument("--vs", type=float, default=1e-3)
    a = ap.parse_args()
    p = (a.sigma0, a.sigma1, a.sigma2, a.fc, a.fs, a.vs)
    # refine the steps until the force is converged to 1e-6 N
    sub, rows = 16, simulate(p, a.duration, 1e-3, 16)
    while True:
        finer = simulate(p, a.duration, 1e-3, 2 * sub)
        diff = max(abs(x[2] - y[2]) for x, y in zip(rows, finer))
        rows, sub = finer, 2 * sub
        if diff < 1e-6 or sub >= 512:
            break
    rng = random.Random(a.seed)
    with open(a.out, "w") as f:
        f.write("# independent LuGre rig (scripts/independent_rig.py): sigma0 %g sigma1 %g sigma2 %g F_c %g F_s %g "
                "v_s %g; %d exponential steps per ms (last refinement changed F by %.2g N); "
                "Gaussian noise on F: %g N (seed %d)\n" % (p + (sub, diff, a.noise, a.seed)))
        f.write("t,v,F\n")
        for t, v, F in rows:
            f.write("%.6f,%.10g,%.10g\n" % (t, v, F + a.noise * rng.gauss(0, 1)))
    print("%s written: %d samples, %d steps per ms, refinement %.2g N" % (a.out, len(rows), sub, diff),
          file=sys.stderr)


if __name__ == "__main__":
    main()
