#!/usr/bin/env python3
"""independent_rig.py - rig data that cranesim did not make.

A LuGre friction element (Canudas de Wit, Olsson, Astrom, Lischinsky 1995)
simulated here from the equations alone; none of cranesim's code,
integrators or interpolation is used, so a fit of these data checks the
tool against an implementation it does not share.

    g(v)  = F_c + (F_s - F_c) exp(-(v/v_s)^2)
    dz/dt = v - sigma0 |v| z / g(v)
    F     = sigma0 z + sigma1 dz/dt + sigma2 v      (opposing the motion)

usage:
  independent_rig.py OUT.csv [--seed N] [--noise SIGMA] [--duration S]
       [--sigma0 ..] [--sigma1 ..] [--sigma2 ..] [--fc ..] [--fs ..] [--vs ..]
     the chirp (columns t,v,F), plain Python, no numpy needed (also as
     `independent_rig.py chirp OUT.csv ...`).  Frequency swept linearly from
     0.2 to 5 Hz, amplitude geometrically from 2 v_s to 100 v_s over the
     duration, samples every 1 ms, Gaussian noise on F (N).  Integrated by an
     exponential integrator of the bristle equation (exact for coefficients
     frozen over a step), the step refined until F changes by < 1e-6 N.
  independent_rig.py spring OUT.csv [--columns t,x[,v,u]] [--mass --spring
       --pull-speed --duration --noise-x --noise-v --noise-u] [truth] [--fisher]
     the mass m at rest at x = 0, z = 0 at t = 0, pulled through a spring k
     whose far end moves at v_d from t = 0:  m dv/dt = k (v_d t - x) - F;
     u = k (v_d t - x) is the spring force.  40 s at 1 ms by default.
  independent_rig.py force OUT.csv [--columns t,u,x,v] [--mass --duration
       --pulse-width --noise-x --noise-v] [truth] [--fisher]
     the mass at rest at x = 0, z = 0 at t = 0, driven by the known force
     u(t):  m dv/dt = u - F.  20 s at 1 ms by default.  u (written noiseless)
     is a train of smooth pulses  F_s A_k sin^2(pi (t - t_k) / 1 s)  on
     t_k <= t <= t_k + 1 s, t_k = 0.5 s + 3 s k, A_k = 1.2, -1.4, 1.7, -2.0,
     2.4, -1.6 in turn (7 pulses in 20 s), u = 0 between them.  Each pulse
     loads the stuck mass (pre-sliding) through F_s, breaks it away and lets
     it slip, alternately each way; the 2 s pauses are longer than any slip
     can coast (momentum <= (A F_s / 2 - F_c) x 1 s, friction >= F_c), so
     every pulse starts from stick.  The peak speeds depend on the truth
     (about (A F_s / 2 - F_c) / m x 1 s, often hundreds of v_s for a light
     mass: a slowly varying force cannot hold a slip at tens of v_s); the
     file comment and truth.ini state the peak |v| / v_s, the share of
     samples below v_s and the slips each way.  u is C1 and slow, so a
     linear interpolation of its 1 ms samples is within 5e-6 F_s of it.
  independent_rig.py steady OUT.csv [--noise-F] [truth] [--fisher]
     steady-state friction at 80 speeds log-spaced 0.1 v_s .. 100 v_s:
     F_ss = g(v) + sigma2 v; columns v,F.
  independent_rig.py suite OUTDIR [--seed N] [--count 20] [--jobs J]
       [--chirp-duration 20] [--spring-duration 40] [--force-duration 20]
       [--fd-step 1e-4] [--fd-check 1e-3]
     `count` truths drawn log-uniformly (random.Random(seed), in this order):
     sigma0 1e4-1e6 N/m, sigma1 10-1e3 N s/m, sigma2 0.05-2 N s/m,
     F_c 0.2-5 N, F_s/F_c 1.1-2, v_s 3e-4-1e-2 m/s; then the spring rig
     m 0.2-5 kg, k 2-50 N/m, v_d 0.01-0.1 m/s, redrawn (m, k, v_d only,
     counted as `redraws` in truth.ini) while the pull gives fewer than two
     slips; after 50 failed rig draws the LuGre values are redrawn too
     (`lugre_redraws`).  OUTDIR/truth_NN/ gets chirp.csv (20 s, t,v,F),
     spring.csv (40 s, t,x), steady.csv (v,F), force.csv (20 s, t,u,x,v),
     truth.ini and determinability.csv.  One line per truth on stderr.
  [truth] = --sigma0 --sigma1 --sigma2 --fc --fs --vs (defaults 1e5,
     sqrt(1e5), 0.4, 1, 1.5, 1e-3).  Noise defaults: x 1e-7 m, v 1e-5 m/s,
     F and u 1 % of F_c (Gaussian, numpy default_rng; in the suite seeded per
     file by SeedSequence([seed, truth number, file number])).

Integration (spring, force, and the suite's chirp): scipy's odeint (LSODA,
switching to BDF when stiff) with the analytic Jacobian, rtol 1e-11, atol
1e-13 m, 1e-11 m/s, 1e-11 F_s/sigma0 (z), at most 0.025 ms per step (the
step limit, not the tolerance, governs the error at the |v| kinks of the
mass records; the Fisher runs below take 0.05 ms), output at the sample
times.  The spring pull integrates the spring stretch
s = v_d t - x (bounded) rather than x.  The suite's chirp is cut at the
analytic zeros of the imposed v, so no step crosses the |v| kink.  Every
record is integrated a second time with tolerances 100x tighter and half
the step limit; the largest difference in each written channel is stated
in the file (second comment line) and truth.ini.  Where it exceeds 1 % of
that channel's noise, the finer run is written and checked against one with
half its step, up to 3 times while that lowers the change (`refined` in the
comment and truth.ini); a warning is printed if even that is not converged
(seen only for a stiff, light, strongly Stribeck rig over 40 s, e.g. sigma0
1e6, sigma1 1e3, m 0.2, F_c 5, F_s 9: x to 2.4e-9 m, the breakaways amplify
rounding).  Numbers are written
with %.12g (t exact to the ms).

Slips (spring pull; also counted in the force record): on the noiseless
1 ms samples of v, the mass is `stuck` once |v| < 1 % of v_d (force record:
the larger of 0.1 v_s and 3 |du/dt|max / sigma0, the pre-sliding creep) for
20 consecutive samples (20 ms; it starts stuck); a slip is counted when,
stuck, |v| rises above 10 % of v_d (force: 10 v_s, each sign counted).
The dwell keeps the ringing of a freshly stuck mass (which passes through
v = 0 at each half period) from counting as new slips.

determinability.csv (suite; columns set,parameter,truth,rel_se,determined,
rel_se_check): for each record set chirp (F), spring (x), chirp+spring,
force (x and v), and as a check steady (F): each LuGre parameter's relative
standard error from the Fisher information at the truth:
J = d(outputs / noise) / d(log parameter) by central differences (relative
step 1e-4, --fd-step; each side integrated as above; rel_se_check is the
same with the step 1e-3, --fd-check, 0 to skip it), covariance = inv(J^T J)
by the SVD of J; a parameter with a share in a null direction of J
(singular value below 1e-9 of the largest) has rel_se = inf (never NaN).
determined = yes when rel_se < 0.5.  The inputs are held at the truth's
values while a parameter is varied (the chirp's amplitude 2 v_s .. 100 v_s,
the steady table's speeds, the force's F_s A_k): they are what the record
states.  Chirp, force and steady give the same rel_se at both steps; the
spring pull's differ by up to ~10x (x over 40 s is strongly nonlinear in
the parameters through the slip times), all far below 0.5 in the cases
tried, so the verdict does not depend on the step.
"""
import argparse
import math
import os
import random
import sys
import time


# ---------------------------------------------------------------- the chirp (plain Python, no numpy)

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


def main_chirp(argv):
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
    a = ap.parse_args(argv)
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


# ---------------------------------------------------------------- numpy / scipy from here on

np = None
odeint = None


def need_scipy(what):
    """import numpy and scipy's odeint, or stop with the way to get them"""
    global np, odeint
    if np is None:
        try:
            import numpy
            from scipy.integrate import odeint as _odeint
        except ImportError as e:
            sys.exit("independent_rig.py %s: needs numpy and scipy, which this python (%s) lacks (%s).\n"
                     "  On Debian: apt-get install python3-scipy, then run this script with /usr/bin/python3."
                     % (what, sys.executable, e))
        np, odeint = numpy, _odeint


LUGRE = ("sigma0", "sigma1", "sigma2", "fc", "fs", "vs")
RIG = ("mass", "spring", "pull_speed")
DEFAULTS = dict(sigma0=1e5, sigma1=math.sqrt(1e5), sigma2=0.4, fc=1.0, fs=1.5, vs=1e-3,
                mass=1.0, spring=2.0, pull_speed=0.1)
DT = 1e-3                       # s, the sample interval of every time record
BASE = (1e-11, 1.0, 2.5e-5)     # rtol, atol factor, largest step (s): the records written
FINE = (1e-13, 0.01, 1.25e-5)   # the convergence check: tolerances 100x tighter, half the step
FISHER = (1e-11, 1.0, 5e-5)     # the runs of the central differences
REFINE_LEVELS = 3               # halvings of the step when a record is not converged to 1 % of its noise
PULSE_AMPS = (1.2, -1.4, 1.7, -2.0, 2.4, -1.6)  # the force pulses' peaks / F_s, in turn
PULSE_WIDTH = 1.0               # s, each pulse
PULSE_PERIOD = 3.0              # s, from one pulse's start to the next
PULSE_START = 0.5               # s, the first pulse's start
FD_STEP = 1e-4                  # relative step of the central differences (Fisher information)
FD_CHECK = 1e-3                 # the step of the check
NULL_RATIO = 1e-9               # singular values of J below this share of the largest: null directions
DWELL = 20                      # samples below the stick threshold before the mass counts as stuck


def _atol(tr, scale):
    return np.array([1e-13, 1e-11, 1e-11 * tr["fs"] / tr["sigma0"]]) * scale


def _run(f, jac, y0, t, rtol, atol, hmax):
    y, info = odeint(f, y0, t, Dfun=jac, tfirst=True, rtol=rtol, atol=atol, hmax=hmax,
                     mxstep=1000000, full_output=True)
    if info["message"] != "Integration successful.":
        raise RuntimeError("odeint: %s (t = %g)" % (info["message"], info["tcur"][-1]))
    return y, int(info["nst"][-1])


def _lugre(tr, ext):
    """rhs and Jacobian of (q, v, z) with dq/dt = sq*v + dq0 and m dv/dt = ext(t, q) - F;
    ext(t, q) = a + b*q + c(t): returns (f, jac) for odeint"""
    s0, s1, s2, fc, fs, vs = (tr[k] for k in LUGRE)
    dg = fs - fc
    iv2 = 1.0 / (vs * vs)
    m = tr["mass"]
    ext_f, dext_dq, sq, dq0 = ext

    def f(t, y):
        q, v, z = y.tolist()
        e = math.exp(-v * v * iv2)
        g = fc + dg * e
        zd = v - s0 * abs(v) * z / g
        F = s0 * z + s1 * zd + s2 * v
        return [sq * v + dq0, (ext_f(t, q) - F) / m, zd]

    def jac(t, y):
        q, v, z = y.tolist()
        e = math.exp(-v * v * iv2)
        g = fc + dg * e
        gp = -2.0 * v * iv2 * dg * e
        sg = 0.0 if v == 0 else math.copysign(1.0, v)
        dzv = 1.0 - s0 * z * (sg * g - abs(v) * gp) / (g * g)
        dzz = -s0 * abs(v) / g
        return [[0.0, sq, 0.0], [dext_dq / m, -(s1 * dzv + s2) / m, -(s0 + s1 * dzz) / m], [0.0, dzv, dzz]]
    return f, jac


def sim_spring(tr, T, tol=BASE):
    """the spring pull: t, x, v, u = k (v_d t - x) at every sample; the state integrated is
    the stretch s = v_d t - x, v and z"""
    rtol, ascale, hmax = tol
    k, vd = tr["spring"], tr["pull_speed"]
    f, jac = _lugre(tr, (lambda t, s: k * s, k, -1.0, vd))
    t = np.arange(int(round(T / DT)) + 1) * DT
    y, nst = _run(f, jac, [0.0, 0.0, 0.0], t, rtol, _atol(tr, ascale), hmax)
    s = y[:, 0]
    return dict(t=t, x=vd * t - s, v=y[:, 1], u=k * s, steps=nst)


def _force_scalar(fs, T, width=PULSE_WIDTH):
    """u(t): smooth pulses F_s A_k sin^2(pi (t - t_k) / width), t_k = PULSE_START + k PULSE_PERIOD,
    A_k from PULSE_AMPS in turn, as many as end by T; u = 0 between them"""
    npulse = max(0, int(math.floor((T - PULSE_START - width) / PULSE_PERIOD + 1e-9)) + 1)
    amps = [fs * PULSE_AMPS[k % len(PULSE_AMPS)] for k in range(npulse)]
    w = math.pi / width

    def u(t, q=None):
        k = int(math.floor((t - PULSE_START) / PULSE_PERIOD))
        sk = t - PULSE_START - k * PULSE_PERIOD
        if k < 0 or k >= npulse or sk > width:
            return 0.0
        return amps[k] * math.sin(w * sk) ** 2
    return u


def force_input(t, fs, T, width=PULSE_WIDTH):
    u = _force_scalar(fs, T, width)
    return np.array([u(ti) for ti in t.tolist()])


def sim_force(tr, T, tol=BASE, width=PULSE_WIDTH, fs_force=None):
    """the force-driven mass: t, u, x, v at every sample; u scaled by fs_force (default: the
    truth's F_s), the input, held when F_s is varied"""
    rtol, ascale, hmax = tol
    fsu = tr["fs"] if fs_force is None else fs_force
    f, jac = _lugre(tr, (_force_scalar(fsu, T, width), 0.0, 1.0, 0.0))
    t = np.arange(int(round(T / DT)) + 1) * DT
    y, nst = _run(f, jac, [0.0, 0.0, 0.0], t, rtol, _atol(tr, ascale), hmax)
    return dict(t=t, u=force_input(t, fsu, T, width), x=y[:, 0], v=y[:, 1], steps=nst)


def sim_chirp(tr, T, tol=BASE, vs_chirp=None):
    """the chirp of the plain-Python generator, z by odeint between the zeros of v: t, v, F; the
    amplitude is set by vs_chirp (default: the truth's v_s), the input, held when v_s is varied"""
    rtol, ascale, hmax = tol
    s0, s1, s2, fc, fs, vs = (tr[k] for k in LUGRE)
    vsc = vs if vs_chirp is None else vs_chirp
    dg, iv2 = fs - fc, 1.0 / (vs * vs)
    f0, f1 = 0.2, 5.0
    a2 = 0.5 * (f1 - f0) / T
    w = 2 * math.pi

    def vel(t):
        return 2 * vsc * (50.0 ** (t / T)) * math.sin(w * (f0 * t + a2 * t * t))

    def f(t, y):
        v = vel(t)
        return [v - s0 * abs(v) * y[0] / (fc + dg * math.exp(-v * v * iv2))]

    def jac(t, y):
        v = vel(t)
        return [[-s0 * abs(v) / (fc + dg * math.exp(-v * v * iv2))]]

    n = int(round(T / DT))
    t = np.arange(n + 1) * DT
    # the zeros of v: f0 t + a2 t^2 = j / 2
    cuts, j = [0.0], 1
    while True:
        tj = (-f0 + math.sqrt(f0 * f0 + 2 * a2 * j)) / (2 * a2)
        ts = round(tj / DT) * DT
        if abs(tj - ts) < 1e-9:     # a zero on a sample (within rounding): cut at the sample
            tj = ts
        if tj >= T - 1e-9:
            break
        cuts.append(tj)
        j += 1
    cuts.append(t[-1])
    z = np.zeros(n + 1)
    z0, nst = 0.0, 0
    atol = np.array([1e-11 * fs / s0 * ascale])
    for ta, tb in zip(cuts[:-1], cuts[1:]):
        inside = np.nonzero((t > ta) & (t <= tb))[0]       # the samples in (ta, tb]
        tt = np.concatenate(([ta], t[inside]))
        if t[inside[-1]] != tb if inside.size else True:
            tt = np.append(tt, tb)
        y, ns = _run(f, jac, [z0], tt, rtol, atol, hmax)
        nst += ns
        z[inside] = y[1:1 + inside.size, 0]
        z0 = y[-1, 0]
    v = np.array([vel(ti) for ti in t])
    g = fc + dg * np.exp(-(v / vs) ** 2)
    zd = v - s0 * np.abs(v) * z / g
    return dict(t=t, v=v, F=s0 * z + s1 * zd + s2 * v, steps=nst)


def steady(tr, n=80, vs_grid=None):
    """F_ss at 80 speeds log-spaced from 0.1 to 100 vs_grid (default: the truth's v_s)"""
    v = (tr["vs"] if vs_grid is None else vs_grid) * np.logspace(-1.0, 2.0, n)
    return dict(v=v, F=tr["fc"] + (tr["fs"] - tr["fc"]) * np.exp(-(v / tr["vs"]) ** 2) + tr["sigma2"] * v)


def count_slips(v, stuck_below, slip_above, dwell=DWELL):
    """stick -> slip transitions on the samples v: [(index, +1 or -1)] (see the docstring)"""
    out, stuck, run = [], True, dwell
    for i, vi in enumerate(v.tolist()):
        a = abs(vi)
        run = run + 1 if a < stuck_below else 0
        if not stuck and run >= dwell:
            stuck = True
        if stuck and a > slip_above:
            out.append((i, 1 if vi > 0 else -1))
            stuck = False
    return out


# ---------------------------------------------------------------- records: noiseless channels, noise, checks

KINDS = ("chirp", "spring", "force", "steady")


def record(kind, tr, opts, tol=BASE):
    """the noiseless channels of one record kind; the inputs (chirp amplitude, speeds of the
    steady table, force amplitude) from opts["input_vs"] and opts["input_fs"] when given"""
    if kind == "chirp":
        return sim_chirp(tr, opts["chirp_duration"], tol, opts.get("input_vs"))
    if kind == "spring":
        return sim_spring(tr, opts["spring_duration"], tol)
    if kind == "force":
        return sim_force(tr, opts["force_duration"], tol, opts.get("pulse_width", PULSE_WIDTH), opts.get("input_fs"))
    return steady(tr, vs_grid=opts.get("input_vs"))


def fisher_outputs(kind, tr, opts, noise):
    """the channels the determinability uses, divided by their noise, in one vector"""
    r = record(kind, tr, opts, FISHER)
    if kind == "chirp":
        return r["F"] / noise["F"]
    if kind == "spring":
        return r["x"] / noise["x"]
    if kind == "force":
        return np.concatenate((r["x"] / noise["x"], r["v"] / noise["v"]))
    return r["F"] / noise["F"]


def _task(args):
    return fisher_outputs(*args)


def jacobian_tasks(kind, tr, opts, noise, h):
    """the runs of the central differences: p_j exp(+h), p_j exp(-h) for each LuGre parameter"""
    tasks = []
    for name in LUGRE:
        for sgn in (1.0, -1.0):
            p = dict(tr)
            p[name] = tr[name] * math.exp(sgn * h)
            tasks.append((kind, p, opts, noise))
    return tasks


def jacobian_from(ys, h):
    return np.column_stack([(ys[2 * j] - ys[2 * j + 1]) / (2 * h) for j in range(len(LUGRE))])


def jacobian(kind, tr, opts, noise, h, pmap=map):
    """d(outputs / noise) / d(log p) for the six LuGre parameters, central differences"""
    return jacobian_from(list(pmap(_task, jacobian_tasks(kind, tr, opts, noise, h))), h)


def _call(job):
    fn, args = job
    return fn(args)


def _record_task(args):
    kind, tr, opts, tol = args
    return record(kind, tr, opts, tol)


def rel_se(J):
    """sqrt(diag(inv(J^T J))) by the SVD of J: the relative standard errors (the parameters are
    logarithmic); inf for a parameter with a share in a null direction"""
    _, s, vt = np.linalg.svd(J, full_matrices=False)
    smax = s.max() if s.size and s.max() > 0 else 0.0
    null = s <= NULL_RATIO * smax if smax > 0 else np.ones_like(s, dtype=bool)
    out = []
    for j in range(J.shape[1]):
        if np.any(np.abs(vt[null, j]) > 1e-8):
            out.append(math.inf)
        else:
            out.append(math.sqrt(float(np.sum(vt[~null, j] ** 2 / s[~null] ** 2))))
    return out


def convergence(base, fine, chans):
    """the largest difference in each channel between `base` and `fine` (a run 100x tighter, half
    the step); zeros without `fine` (the steady table, analytic)"""
    if fine is None:
        return {c: 0.0 for c in chans}
    return {c: float(np.max(np.abs(fine[c] - base[c]))) for c in chans}


def add_noise(r, chans, noise, rng):
    return {c: (r[c] + noise[c] * rng.standard_normal(r[c].shape) if c in noise else r[c]) for c in chans}


def truth_text(tr, kind):
    s = "sigma0 %.10g sigma1 %.10g sigma2 %.10g F_c %.10g F_s %.10g v_s %.10g" % tuple(tr[k] for k in LUGRE)
    if kind == "spring":
        s += "; mass %.10g spring %.10g pull_speed %.10g" % (tr["mass"], tr["spring"], tr["pull_speed"])
    if kind == "force":
        s += "; mass %.10g" % tr["mass"]
    return s


def write_csv(path, comments, chans, data):
    with open(path, "w") as f:
        for c in comments:
            f.write("# " + c + "\n")
        f.write(",".join(chans) + "\n")
        np.savetxt(f, np.column_stack([data[c] for c in chans]), fmt="%.12g", delimiter=",")


DESCRIBE = {
    "chirp": "imposed velocity chirp 0.2 -> 5 Hz, amplitude 2 -> 100 v_s over %(chirp_duration)g s",
    "spring": "mass pulled through a spring from rest, %(spring_duration)g s",
    "force": "mass driven by the force u = F_s A_k sin^2(pi (t - t_k) / %(pulse_width)g s), t_k = 0.5 s + 3 s k, "
             "A_k = " + ", ".join("%g" % x for x in PULSE_AMPS) + " in turn, u = 0 between the pulses, from rest, "
             "%(force_duration)g s",
    "steady": "steady-state friction g(v) + sigma2 v at 80 speeds log-spaced 0.1 v_s .. 100 v_s",
}


def force_stats(r, tr, width=PULSE_WIDTH):
    v = r["v"]
    creep = 3 * tr["fs"] * max(abs(a) for a in PULSE_AMPS) * math.pi / width / tr["sigma0"]
    sl = count_slips(v, max(0.1 * tr["vs"], creep), 10 * tr["vs"])
    return dict(vmax_over_vs=float(np.max(np.abs(v)) / tr["vs"]),
                share_below_vs=float(np.mean(np.abs(v) < tr["vs"])),
                slips_positive=sum(1 for _, d in sl if d > 0), slips_negative=sum(1 for _, d in sl if d < 0))


def make_file(path, kind, tr, opts, noise, chans, rng, seed_text, r=None, fine=None):
    """simulate (unless r and fine are given), check the convergence, add the noise, write;
    returns (r, conv, extra)"""
    if r is None:
        r = record(kind, tr, opts)
        fine = None if kind == "steady" else record(kind, tr, opts, FINE)
    checked = [c for c in chans if c in noise]
    conv = convergence(r, fine, checked)
    tol, level = FINE, 0

    def worst(cv):
        return max([cv[c] / noise[c] for c in checked] or [0.0])
    # not converged to 1 % of the noise: write the check run and check it against half its step, and so
    # on, as long as that helps (at the breakaways of a stiff, light rig the x of a long pull can be
    # sensitive at the 1e-9 m level to rounding, where a smaller step stops helping)
    while fine is not None and worst(conv) > 0.01 and level < REFINE_LEVELS:
        t2 = (tol[0], tol[1], tol[2] / 2)
        print("independent_rig.py: %s: %s changed by %s in the convergence run: refining, largest step %g s"
              % (path, ",".join(checked), ",".join("%.2g" % conv[c] for c in checked), tol[2]), file=sys.stderr)
        fine2 = record(kind, tr, opts, t2)
        conv2 = convergence(fine, fine2, checked)
        if worst(conv2) >= worst(conv):
            print("independent_rig.py: %s: no better at half the step (%s): kept" % (
                path, ",".join("%.2g" % conv2[c] for c in checked)), file=sys.stderr)
            break
        r, fine, conv, tol, level = fine, fine2, conv2, t2, level + 1
    extra = {}
    if kind == "spring":
        extra["slips"] = len(count_slips(r["v"], 0.01 * tr["pull_speed"], 0.1 * tr["pull_speed"]))
    if kind == "force":
        extra.update(force_stats(r, tr, opts.get("pulse_width", PULSE_WIDTH)))
    noisy = add_noise(r, chans, noise, rng)
    first = "independent LuGre rig (scripts/independent_rig.py %s, scipy odeint): %s; truth: %s; " \
            "Gaussian noise: %s (%s)" % (kind, DESCRIBE[kind] % opts, truth_text(tr, kind),
                                         ", ".join("%s %.3g" % (c, noise[c]) for c in chans if c in noise),
                                         seed_text)
    second = "convergence (tolerances 100x tighter, half the step): largest change %s" % ", ".join(
        "%s %.3g (%.2g %% of its noise)" % (c, d, 100 * d / noise[c]) for c, d in conv.items())
    if level:
        second = ("refined %d times: written with rtol %g, largest step %g s; against half that step: largest change %s"
                  % (level, tol[0], tol[2] * 2, ", ".join("%s %.3g (%.2g %% of its noise)" % (c, d, 100 * d / noise[c])
                                                          for c, d in conv.items())))
    if kind == "steady":
        second = "analytic, no integration"
    else:
        extra["refined"] = level
    if extra:
        second += "; " + ", ".join("%s %.4g" % kv for kv in extra.items())
    write_csv(path, [first, second], chans, noisy)
    for c, d in conv.items():
        if d > 0.01 * noise[c]:
            print("independent_rig.py: WARNING %s: %s not converged: %.3g against noise %.3g" % (path, c, d, noise[c]),
                  file=sys.stderr)
    return r, conv, extra


# ---------------------------------------------------------------- single records

def single_parser(kind):
    ap = argparse.ArgumentParser(prog="independent_rig.py %s" % kind, description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--seed", type=int, default=1)
    for k in LUGRE:
        ap.add_argument("--" + k, type=float, default=DEFAULTS[k])
    if kind in ("spring", "force"):
        ap.add_argument("--mass", type=float, default=DEFAULTS["mass"])
        ap.add_argument("--duration", type=float, default=40.0 if kind == "spring" else 20.0)
        ap.add_argument("--noise-x", type=float, default=1e-7)
        ap.add_argument("--noise-v", type=float, default=1e-5)
    if kind == "spring":
        ap.add_argument("--spring", type=float, default=DEFAULTS["spring"])
        ap.add_argument("--pull-speed", type=float, default=DEFAULTS["pull_speed"])
        ap.add_argument("--noise-u", type=float, default=None, help="N (default 1 %% of F_c)")
        ap.add_argument("--columns", default="t,x")
    if kind == "force":
        ap.add_argument("--pulse-width", type=float, default=PULSE_WIDTH, help="s, each force pulse")
        ap.add_argument("--columns", default="t,u,x,v")
    if kind == "steady":
        ap.add_argument("--noise-F", type=float, default=None, help="N (default 1 %% of F_c)")
    ap.add_argument("--fisher", action="store_true", help="also print each LuGre parameter's relative standard error")
    return ap


def main_single(kind, argv):
    a = single_parser(kind).parse_args(argv)
    need_scipy(kind)
    t0 = time.time()
    tr = dict(DEFAULTS)
    for k in LUGRE + RIG:
        if hasattr(a, k):
            tr[k] = getattr(a, k)
    opts = dict(chirp_duration=20.0, spring_duration=getattr(a, "duration", 40.0),
                force_duration=getattr(a, "duration", 20.0), pulse_width=getattr(a, "pulse_width", PULSE_WIDTH),
                input_vs=tr["vs"], input_fs=tr["fs"])
    if kind == "spring":
        noise = dict(x=a.noise_x, v=a.noise_v, u=a.noise_u if a.noise_u is not None else 0.01 * tr["fc"])
    elif kind == "force":
        noise = dict(x=a.noise_x, v=a.noise_v)
    else:
        noise = dict(F=a.noise_F if a.noise_F is not None else 0.01 * tr["fc"])
    chans = a.columns.split(",") if kind != "steady" else ["v", "F"]
    allowed = dict(spring=("t", "x", "v", "u"), force=("t", "u", "x", "v")).get(kind, ("v", "F"))
    bad = [c for c in chans if c not in allowed]
    if bad:
        sys.exit("independent_rig.py %s: unknown column(s) %s (choose from %s)" % (kind, ",".join(bad), ",".join(allowed)))
    rng = np.random.default_rng(a.seed)
    r, conv, extra = make_file(a.out, kind, tr, opts, noise, chans, rng, "numpy default_rng(%d)" % a.seed)
    n = len(r["t"]) if "t" in r else len(r["v"])
    print("%s written: %d rows in %.1f s (with the convergence run); convergence %s%s" % (
        a.out, n, time.time() - t0, ", ".join("%s %.2g" % kv for kv in conv.items()) or "-",
        "".join("; %s %.4g" % kv for kv in extra.items())), file=sys.stderr)
    if a.fisher:
        fnoise = dict(noise)
        J = jacobian(kind, tr, opts, fnoise, FD_STEP, map)
        se = rel_se(J)
        print("relative standard errors (%s): %s" % ("F" if kind in ("steady", "chirp") else "x" if kind == "spring"
                                                     else "x,v", ", ".join("%s %.3g" % (k, s) for k, s in zip(LUGRE, se))),
              file=sys.stderr)


# ---------------------------------------------------------------- the suite

RANGES = dict(sigma0=(1e4, 1e6), sigma1=(10.0, 1e3), sigma2=(0.05, 2.0), fc=(0.2, 5.0), fs_ratio=(1.1, 2.0),
              vs=(3e-4, 1e-2), mass=(0.2, 5.0), spring=(2.0, 50.0), pull_speed=(0.01, 0.1))


def _logu(rnd, name):
    lo, hi = RANGES[name]
    return math.exp(rnd.uniform(math.log(lo), math.log(hi)))


def draw_lugre(rnd):
    tr = {k: _logu(rnd, k) for k in ("sigma0", "sigma1", "sigma2", "fc")}
    tr["fs"] = tr["fc"] * _logu(rnd, "fs_ratio")
    tr["vs"] = _logu(rnd, "vs")
    return tr


def draw_rig(rnd, tr):
    for k in RIG:
        tr[k] = _logu(rnd, k)


SETS = (("chirp", ("chirp",)), ("spring", ("spring",)), ("chirp+spring", ("chirp", "spring")),
        ("force", ("force",)), ("steady", ("steady",)))


def main_suite(argv):
    ap = argparse.ArgumentParser(prog="independent_rig.py suite", description=__doc__.split("\n")[0])
    ap.add_argument("outdir")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--count", type=int, default=20)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="processes for the Fisher runs")
    ap.add_argument("--chirp-duration", type=float, default=20.0)
    ap.add_argument("--spring-duration", type=float, default=40.0)
    ap.add_argument("--force-duration", type=float, default=20.0)
    ap.add_argument("--fd-step", type=float, default=FD_STEP, help="relative step of the central differences")
    ap.add_argument("--fd-check", type=float, default=FD_CHECK,
                    help="the step of the check column rel_se_check (0: no check, half the Fisher runs)")
    a = ap.parse_args(argv)
    steps = (a.fd_step, a.fd_check) if a.fd_check > 0 else (a.fd_step,)
    need_scipy("suite")
    opts = dict(chirp_duration=a.chirp_duration, spring_duration=a.spring_duration,
                force_duration=a.force_duration, pulse_width=PULSE_WIDTH)
    os.makedirs(a.outdir, exist_ok=True)
    rnd = random.Random(a.seed)
    pool = None
    if a.jobs > 1:
        import concurrent.futures
        pool = concurrent.futures.ProcessPoolExecutor(max_workers=a.jobs)
    pmap = pool.map if pool else map
    width = max(2, len(str(a.count - 1)))
    t_all = time.time()
    try:
        for i in range(a.count):
            t0 = time.time()
            tr = draw_lugre(rnd)
            redraws = lugre_redraws = 0
            while True:
                draw_rig(rnd, tr)
                rs = sim_spring(tr, opts["spring_duration"])
                slips = len(count_slips(rs["v"], 0.01 * tr["pull_speed"], 0.1 * tr["pull_speed"]))
                if slips >= 2:
                    break
                redraws += 1
                if redraws % 50 == 0:
                    lugre_redraws += 1
                    tr = draw_lugre(rnd)
            opts = dict(opts, input_vs=tr["vs"], input_fs=tr["fs"])   # the inputs, held in the Fisher runs
            d = os.path.join(a.outdir, "truth_%0*d" % (width, i))
            os.makedirs(d, exist_ok=True)
            noise = dict(chirp=dict(F=0.01 * tr["fc"]), spring=dict(x=1e-7), force=dict(x=1e-7, v=1e-5),
                         steady=dict(F=0.01 * tr["fc"]))
            chans = dict(chirp=["t", "v", "F"], spring=["t", "x"], force=["t", "u", "x", "v"], steady=["v", "F"])
            # every run of this truth at once: the records, their convergence runs, the Fisher runs
            jobs = [(("fine", "spring"), _record_task, ("spring", tr, opts, FINE))]
            for kind in KINDS:
                for h in steps:
                    for j, task in enumerate(jacobian_tasks(kind, tr, opts, noise[kind], h)):
                        jobs.append((("fd", kind, h, j), _task, task))
            for kind in ("chirp", "force"):
                jobs.append((("base", kind), _record_task, (kind, tr, opts, BASE)))
                jobs.append((("fine", kind), _record_task, (kind, tr, opts, FINE)))
            jobs.append((("base", "steady"), _record_task, ("steady", tr, opts, BASE)))
            res = dict(zip([k for k, _, _ in jobs], pmap(_call, [(fn, args) for _, fn, args in jobs])))
            res[("base", "spring")] = rs
            info = {}
            for fi, kind in enumerate(KINDS):
                ss = np.random.SeedSequence([a.seed, i, fi])
                r, conv, extra = make_file(os.path.join(d, kind + ".csv"), kind, tr, opts, noise[kind], chans[kind],
                                           np.random.default_rng(ss), "noise seed numpy SeedSequence([%d, %d, %d])"
                                           % (a.seed, i, fi), res[("base", kind)], res.get(("fine", kind)))
                info[kind] = (conv, extra)
            # the Fisher information
            Js = {}
            for kind in KINDS:
                Js[kind] = tuple(jacobian_from([res[("fd", kind, h, j)] for j in range(2 * len(LUGRE))], h)
                                 for h in steps)
            det = {}
            with open(os.path.join(d, "determinability.csv"), "w") as f:
                f.write("# independent_rig.py suite --seed %d, truth %d: relative standard errors from the Fisher "
                        "information at the truth (central differences in log p, step %g; rel_se_check: step %g); "
                        "noise: chirp F %.3g N, spring x %.3g m, force x %.3g m and v %.3g m/s, steady F %.3g N\n"
                        % (a.seed, i, a.fd_step, a.fd_check, noise["chirp"]["F"], noise["spring"]["x"],
                           noise["force"]["x"], noise["force"]["v"], noise["steady"]["F"]))
                f.write("set,parameter,truth,rel_se,determined,rel_se_check\n")
                for name, kinds in SETS:
                    se = rel_se(np.vstack([Js[k][0] for k in kinds]))
                    se2 = rel_se(np.vstack([Js[k][1] for k in kinds])) if len(steps) > 1 else [""] * len(LUGRE)
                    det[name] = se
                    for p, s, s2 in zip(LUGRE, se, se2):
                        f.write("%s,rig.%s,%.10g,%.4g,%s,%s\n" % (name, p, tr[p], s, "yes" if s < 0.5 else "no",
                                                                   s2 if s2 == "" else "%.4g" % s2))
            with open(os.path.join(d, "truth.ini"), "w") as f:
                f.write("# independent_rig.py suite %s --seed %d --count %d: truth %d, drawn log-uniformly "
                        "(random.Random(%d)); data and determinability beside this file\n"
                        % (a.outdir, a.seed, a.count, i, a.seed))
                for k in LUGRE + RIG:
                    f.write("rig.%s = %.10g\n" % (k, tr[k]))
                f.write("slips = %d\nredraws = %d\nlugre_redraws = %d\n" % (info["spring"][1]["slips"], redraws,
                                                                          lugre_redraws))
                f.write("# noise (standard deviations, Gaussian)\n")
                for kind in KINDS:
                    for c, s in noise[kind].items():
                        f.write("noise.%s.%s = %.6g\n" % (kind, c, s))
                f.write("# the records: durations (s), samples every %g s; the force input\n" % DT)
                f.write("duration.chirp = %g\nduration.spring = %g\nduration.force = %g\n"
                        % (opts["chirp_duration"], opts["spring_duration"], opts["force_duration"]))
                f.write("force.pulse_width = %g\nforce.pulse_period = %g\nforce.pulse_start = %g\n"
                        "force.pulse_peaks_over_fs = %s\n" % (opts["pulse_width"], PULSE_PERIOD, PULSE_START,
                                                             " ".join("%g" % x for x in PULSE_AMPS)))
                for k, v in info["force"][1].items():
                    if k != "refined":
                        f.write("force.%s = %.6g\n" % (k, v))
                f.write("# convergence: largest change of each written channel with tolerances 100x tighter "
                        "and half the step\n")
                for kind in KINDS[:3]:
                    for c, dd in info[kind][0].items():
                        f.write("convergence.%s.%s = %.3g\n" % (kind, c, dd))
                f.write("# halvings of the step beyond the default that convergence to 1 %% of the noise took\n")
                for kind in KINDS[:3]:
                    f.write("refined.%s = %d\n" % (kind, info[kind][1]["refined"]))
            summary = " ".join("%s:%s" % (name, "".join("+" if s < 0.5 else "-" for s in det[name])) for name, _ in SETS)
            print("truth %d: %.1f s; slips %d, redraws %d; determined (%s) %s" % (
                i, time.time() - t0, info["spring"][1]["slips"], redraws, " ".join(LUGRE), summary), file=sys.stderr)
    finally:
        if pool:
            pool.shutdown()
    print("suite: %d truths in %.1f s, written to %s" % (a.count, time.time() - t_all, a.outdir), file=sys.stderr)


COMMANDS = dict(suite=main_suite, chirp=main_chirp,
                spring=lambda argv: main_single("spring", argv),
                force=lambda argv: main_single("force", argv),
                steady=lambda argv: main_single("steady", argv))


def main():
    argv = sys.argv[1:]
    if argv and argv[0] in COMMANDS:
        COMMANDS[argv[0]](argv[1:])
    else:
        main_chirp(argv)


if __name__ == "__main__":
    main()
