/* params.c - the registry table and setting values by name. */
#include "cs_params.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_math.h"

#define OFF(f) offsetof(csModel, f)
#define INF HUGE_VAL
#define REAL(n, u, f, lo, hi, fl, d) \
  {n, u, CS_PARAM_REAL, OFF(f), 1, 0, lo, hi, fl, NULL, d}
#define INT(n, f, lo, hi, d) {n, "-", CS_PARAM_INT, OFF(f), 1, 0, lo, hi, 0, NULL, d}
#define ENUM(n, f, ch, d) {n, "-", CS_PARAM_ENUM, OFF(f), 1, 0, 0, 0, 0, ch, d}
#define GROUP(n, u, f, cnt, st, lo, hi, fl, d) \
  {n, u, CS_PARAM_REAL, OFF(f), cnt, st, lo, hi, fl, NULL, d}

/* a rigid link: mass, centre, inertias */
#define LINK(s, i, what)                                                     \
  REAL(s ".mass", "kg", link[i].mass, 0, 1e6, CS_LO_OPEN, "mass of the " what), \
  REAL(s ".cx", "m", link[i].c[0], -100, 100, 0, "centre of mass x, " what " frame"), \
  REAL(s ".cy", "m", link[i].c[1], -100, 100, 0, "centre of mass y, " what " frame"), \
  REAL(s ".cz", "m", link[i].c[2], -100, 100, 0, "centre of mass z, " what " frame"), \
  REAL(s ".Ixx", "kg m^2", link[i].inertia[0], 0, 1e8, 0, "inertia about the centre, x axis"), \
  REAL(s ".Iyy", "kg m^2", link[i].inertia[1], 0, 1e8, 0, "inertia about the centre, y axis"), \
  REAL(s ".Izz", "kg m^2", link[i].inertia[2], 0, 1e8, 0, "inertia about the centre, z axis")

/* one support */
#define SUPPORT(s, i)                                                        \
  REAL(s ".x", "m", support[i].r[0], -50, 50, 0, "point E, x in the chassis frame"), \
  REAL(s ".y", "m", support[i].r[1], -50, 50, 0, "point E, y in the chassis frame"), \
  REAL(s ".z", "m", support[i].r[2], -50, 50, 0, "point E, z in the chassis frame"), \
  REAL(s ".sx", "N/m", support[i].stiff[0], 0, 1e12, 0, "stiffness along x"), \
  REAL(s ".sy", "N/m", support[i].stiff[1], 0, 1e12, 0, "stiffness along y"), \
  REAL(s ".sz", "N/m", support[i].stiff[2], 0, 1e12, 0, "stiffness along z"), \
  REAL(s ".dx", "N s/m", support[i].damp[0], 0, 1e10, 0, "damping along x"), \
  REAL(s ".dy", "N s/m", support[i].damp[1], 0, 1e10, 0, "damping along y"), \
  REAL(s ".dz", "N s/m", support[i].damp[2], 0, 1e10, 0, "damping along z")

/* move k (0-based, named num) of drive s; move 1 has the short names
 * driveN.t0, driveN.delta, ... */
#define MOVE(s, pre, i, k, num, u, span)                                      \
  ENUM(s pre "kind", drive[i].ref.move[k].kind, "none|quintic|trapezoid", "move " num ": shape"), \
  REAL(s pre "t0", "s", drive[i].ref.move[k].t0, 0, 1e5, 0, "move " num ": start"), \
  REAL(s pre "duration", "s", drive[i].ref.move[k].duration, 0, 1e5, 0, "move " num ": duration (0: a step at t0)"), \
  REAL(s pre "delta", u, drive[i].ref.move[k].delta, -(span), span, 0, "move " num ": amplitude"), \
  REAL(s pre "ramp", "-", drive[i].ref.move[k].ramp, 0, 0.5, CS_LO_OPEN, "move " num ": trapezoid acceleration fraction")

/* the spline move of drive s (driveN.spline.*): its weights c1 ... c32 */
#define SPLC(s, i, k, num) \
  {s ".spline.c" num, "-", CS_PARAM_REAL, OFF(drive[i].ref.spline.c[k]), 1, 0, 0, 1e3, CS_SPLINE_KEY, NULL, \
   "spline move: weight of B-spline " num " of the rate"}
#define SPLC8(s, i, k0, a, b, c, d, e, f, g, h) \
  SPLC(s, i, k0, a), SPLC(s, i, k0 + 1, b), SPLC(s, i, k0 + 2, c), SPLC(s, i, k0 + 3, d), \
  SPLC(s, i, k0 + 4, e), SPLC(s, i, k0 + 5, f), SPLC(s, i, k0 + 6, g), SPLC(s, i, k0 + 7, h)
#define SPLINE(s, i, u, span) \
  {s ".spline.n", "-", CS_PARAM_INT, OFF(drive[i].ref.spline.n), 1, 0, 0, CS_SPLINE_MAX, CS_SPLINE_KEY, NULL, \
   "spline move: B-splines in its rate, the weights spline.c1 ... (0: no spline move)"}, \
  {s ".spline.t0", "s", CS_PARAM_REAL, OFF(drive[i].ref.spline.t0), 1, 0, 0, 1e5, CS_SPLINE_KEY, NULL, \
   "spline move: start"}, \
  {s ".spline.duration", "s", CS_PARAM_REAL, OFF(drive[i].ref.spline.duration), 1, 0, 0, 1e5, CS_SPLINE_KEY | CS_LO_OPEN, NULL, \
   "spline move: duration"}, \
  {s ".spline.delta", u, CS_PARAM_REAL, OFF(drive[i].ref.spline.delta), 1, 0, -(span), span, CS_SPLINE_KEY, NULL, \
   "spline move: amplitude"}, \
  SPLC8(s, i, 0, "1", "2", "3", "4", "5", "6", "7", "8"), \
  SPLC8(s, i, 8, "9", "10", "11", "12", "13", "14", "15", "16"), \
  SPLC8(s, i, 16, "17", "18", "19", "20", "21", "22", "23", "24"), \
  SPLC8(s, i, 24, "25", "26", "27", "28", "29", "30", "31", "32")

/* one drive; u = unit of the joint coordinate */
#define DRIVE(s, i, u, us, ud, lo, hi)                                       \
  REAL(s ".stiffness", us, drive[i].stiff, 0, 1e12, 0, "drive stiffness s_dr"), \
  REAL(s ".damping", ud, drive[i].damp, 0, 1e10, 0, "drive damping d_dr"),  \
  REAL(s ".q0", u, drive[i].ref.q0, lo, hi, 0, "reference before the moves"), \
  MOVE(s, ".", i, 0, "1", u, hi - lo), MOVE(s, ".move2.", i, 1, "2", u, hi - lo), \
  MOVE(s, ".move3.", i, 2, "3", u, hi - lo), MOVE(s, ".move4.", i, 3, "4", u, hi - lo), \
  SPLINE(s, i, u, hi - lo), \
  {s ".table", "file", CS_PARAM_FILE, OFF(drive[i].ref), 1, 0, 0, 0, 0, NULL, \
   "'FILE.csv [rad|deg|m]': (t, q) points replacing q0 and the moves"}, \
  {s ".shaper.kind", "-", CS_PARAM_ENUM, OFF(drive[i].ref.shaper.kind), 1, 0, 0, 0, CS_SHAPER_KEY, "none|zv|zvd|ei", \
   "input shaper convolved with the moves (or the table): none, zero vibration, ZV and derivative, extra insensitive"}, \
  {s ".shaper.frequency", "Hz", CS_PARAM_REAL, OFF(drive[i].ref.shaper.frequency), 1, 0, 0, 100, CS_SHAPER_KEY, NULL, \
   "shaper: undamped natural frequency of the mode (0: the load's pendulum sqrt(g/L)/(2 pi), L the statically stretched rope)"}, \
  {s ".shaper.damping", "-", CS_PARAM_REAL, OFF(drive[i].ref.shaper.damping), 1, 0, 0, 0.9, CS_SHAPER_KEY, NULL, \
   "shaper: damping ratio zeta of the mode"}, \
  {s ".shaper.vtol", "-", CS_PARAM_REAL, OFF(drive[i].ref.shaper.vtol), 1, 0, 0, 0.5, CS_SHAPER_KEY, NULL, \
   "shaper ei: residual vibration allowed at the design frequency (fraction of the unshaped)"}

/* revolute joint geometry */
#define RJOINT(s, i)                                                         \
  REAL(s ".a", "m", ja[i], 0, 10, CS_LO_OPEN, "distance between bearings A and B"), \
  REAL(s ".dA", "m", jdA[i], 0, 10, CS_LO_OPEN, "diameter of bearing A"),   \
  REAL(s ".dB", "m", jdB[i], 0, 10, CS_LO_OPEN, "diameter of bearing B and inner diameter of face C"), \
  REAL(s ".dC", "m", jdC[i], 0, 10, CS_LO_OPEN, "outer diameter of thrust face C")

/* LuGre parameters of cnt faces from face f */
#define LUGRE(s, f, cnt, what)                                               \
  GROUP(s ".sigma0", "1/m", face[f].sigma0, cnt, sizeof(csLuGre), 0, 1e9, CS_LO_OPEN, "bristle stiffness, " what), \
  GROUP(s ".sigma1", "s/m", face[f].sigma1, cnt, sizeof(csLuGre), 0, 1e6, 0, "bristle damping, " what), \
  GROUP(s ".sigma2", "s/m", face[f].sigma2, cnt, sizeof(csLuGre), 0, 1e4, 0, "viscous coefficient, " what), \
  GROUP(s ".mu_s", "-", face[f].mu_s, cnt, sizeof(csLuGre), 0, 5, 0, "static friction coefficient, " what), \
  GROUP(s ".mu_k", "-", face[f].mu_k, cnt, sizeof(csLuGre), 0, 5, 0, "kinetic (Coulomb) coefficient, " what), \
  GROUP(s ".v_s", "m/s", face[f].v_s, cnt, sizeof(csLuGre), 0, 100, CS_LO_OPEN, "Stribeck velocity, " what)

static const csParamInfo REG[] = {
    /* simulation */
    REAL("sim.duration", "s", duration, 0, 1e5, CS_LO_OPEN, "simulated time"),
    REAL("sim.dt", "s", dt, 0, 0.1, CS_LO_OPEN, "rk4: the fixed step (with friction it needs about 1e-5 s); adaptive integrators: the first step"),
    REAL("sim.output_dt", "s", output_dt, 0, 1e3, CS_LO_OPEN, "sampling of the time series, a multiple of sim.dt"),
    ENUM("sim.integrator", integrator, "rk4|dopri5|cvode", "integrator: fixed-step classical Runge-Kutta (the paper's), adaptive Dormand-Prince 5(4), or SUNDIALS CVODE (BDF, for stiff friction)"),
    REAL("sim.rtol", "-", rtol, 0, 0.1, CS_LO_OPEN, "dopri5, cvode: relative error tolerance per step"),
    REAL("sim.atol", "m | rad", atol, 0, 1, CS_LO_OPEN, "dopri5, cvode: absolute tolerance of coordinates and rates (bristle states: rtol mu_s/sigma0)"),
    REAL("sim.hmax", "s", hmax, 0, 1, CS_LO_OPEN, "dopri5, cvode: largest step"),
    INT("sim.max_steps", max_steps, 1, 2000000000, "dopri5, cvode: steps allowed in one run before it is reported as failed"),
    INT("sim.max_order", max_order, 1, 5, "cvode: highest BDF order; 2 is cheaper with friction (stick-slip restarts the order), 5 best without"),
    REAL("sim.nls_coef", "-", nls_coef, 0, 1, CS_LO_OPEN, "cvode: Newton stops below this fraction of the error tolerance (CVODE's nlscoef, default there 0.1: cheaper with max_order 2, rtol >= 1e-4)"),
    ENUM("sim.initial", initial, "equilibrium|unloaded", "start: static equilibrium with preloaded drives, or unloaded"),
    REAL("gravity", "m/s^2", gravity, 0, 100, 0, "gravitational acceleration along -z"),

    /* friction switches and numerics */
    ENUM("friction", friction, "off|on", "LuGre friction in joints 2-5"),
    ENUM("friction.thrust_face", thrust_face, "uniform|printed", "thrust face torque: uniform pressure (1/3) or as printed (1/2)"),
    ENUM("friction.sigma1_law", sigma1_law, "constant|exponential", "bristle damping constant or sigma1 exp(-(v/v_d)^2)"),
    REAL("friction.v_d", "m/s", v_d, 0, 100, CS_LO_OPEN, "velocity scale of the exponential sigma1 law"),
    REAL("friction.fp_tol", "-", fp_tol, 0, 1e-2, CS_LO_OPEN, "relative tolerance of the qddot-friction loop"),
    INT("friction.fp_maxit", fp_maxit, 1, 1000, "iterations allowed in the qddot-friction loop"),

    /* chain */
    LINK("chassis", 0, "chassis"),
    LINK("column", 1, "column"),
    LINK("boom", 2, "boom"),
    LINK("jib", 3, "jib"),
    LINK("telescope", 4, "telescope"),
    REAL("column.length", "m", l2, 0, 50, CS_LO_OPEN, "column length l2"),
    REAL("column.alpha", "rad", alpha2, -3.2, 3.2, 0, "column angle alpha2 (80 deg default)"),
    REAL("boom.length", "m", l3, 0, 50, CS_LO_OPEN, "boom length l3"),
    REAL("jib.length", "m", l4, 0, 50, CS_LO_OPEN, "jib length l4, the telescope's guide"),
    REAL("telescope.px", "m", rp[0], -50, 50, 0, "rope point P, x in the telescope frame"),
    REAL("telescope.py", "m", rp[1], -50, 50, 0, "rope point P, y in the telescope frame"),
    REAL("telescope.pz", "m", rp[2], -50, 50, 0, "rope point P, z in the telescope frame"),

    /* load and rope */
    REAL("load.mass", "kg", load_mass, 0, 1e6, CS_LO_OPEN, "mass of the load"),
    REAL("rope.length", "m", rope_l0, 0, 100, CS_LO_OPEN, "unstretched rope length l_r0"),
    REAL("rope.stiffness", "N/m", rope_stiff, 0, 1e12, CS_LO_OPEN, "rope stiffness s_r"),
    REAL("rope.damping", "N s/m", rope_damp, 0, 1e10, 0, "rope damping d_r"),

    /* supports: 1-4 wheels (+y first, front then rear), 5-6 outriggers */
    SUPPORT("support1", 0), SUPPORT("support2", 1), SUPPORT("support3", 2),
    SUPPORT("support4", 3), SUPPORT("support5", 4), SUPPORT("support6", 5),
    GROUP("outriggers.sz", "N/m", support[4].stiff[2], 2, sizeof(csSupport), 0, 1e12, CS_ALIAS,
          "vertical stiffness of both outriggers (support5.sz and support6.sz together)"),
    ENUM("supports.unilateral", unilateral, "off|on", "supports can lift off (no pull), or linear as in the paper"),

    /* drives and their driving functions */
    DRIVE("drive2", 0, "rad", "N m/rad", "N m s/rad", -7, 7),
    DRIVE("drive3", 1, "rad", "N m/rad", "N m s/rad", -3.2, 3.2),
    DRIVE("drive4", 2, "rad", "N m/rad", "N m s/rad", -3.2, 3.2),
    DRIVE("drive5", 3, "m", "N/m", "N s/m", 0, 50),

    /* joint geometry */
    RJOINT("joint2", 0), RJOINT("joint3", 1), RJOINT("joint4", 2),
    REAL("joint5.xz", "m", pad_x, 0, 10, CS_LO_OPEN, "pad offset x_z of the prismatic joint"),
    REAL("joint5.yz", "m", pad_y, 0, 10, CS_LO_OPEN, "pad offset y_z of the prismatic joint"),

    /* LuGre: all faces, per joint, per face */
    LUGRE("lugre", 0, CS_NF, "all faces"),
    LUGRE("lugre.j2", CS_F2A, 3, "faces A, B, C of joint 2"),
    LUGRE("lugre.j3", CS_F3A, 3, "faces A, B, C of joint 3"),
    LUGRE("lugre.j4", CS_F4A, 3, "faces A, B, C of joint 4"),
    LUGRE("lugre.j5", CS_F5, 1, "pads of joint 5"),
    LUGRE("lugre.j2A", CS_F2A, 1, "bearing A of joint 2"),
    LUGRE("lugre.j2B", CS_F2B, 1, "bearing B of joint 2"),
    LUGRE("lugre.j2C", CS_F2C, 1, "thrust face C of joint 2"),
    LUGRE("lugre.j3A", CS_F3A, 1, "bearing A of joint 3"),
    LUGRE("lugre.j3B", CS_F3B, 1, "bearing B of joint 3"),
    LUGRE("lugre.j3C", CS_F3C, 1, "thrust face C of joint 3"),
    LUGRE("lugre.j4A", CS_F4A, 1, "bearing A of joint 4"),
    LUGRE("lugre.j4B", CS_F4B, 1, "bearing B of joint 4"),
    LUGRE("lugre.j4C", CS_F4C, 1, "thrust face C of joint 4"),

    /* metrics */
    REAL("metrics.residual_window", "s", residual_window, 0, 1e5, CS_LO_OPEN, "residual sway: window after the last drive stops"),
    REAL("metrics.settle_threshold", "rad", settle_threshold, 0, 1.6, CS_LO_OPEN, "settling: sway below this stays settled"),
    REAL("metrics.sway_limit", "rad", sway_limit, 0, 1.6, CS_LO_OPEN, "validity: a sway beyond this marks a case beyond_model (30 deg default)"),
    ENUM("metrics.target", use_target, "off|on", "report the load's distance to metrics.target_x/y/z at the end"),
    REAL("metrics.target_x", "m", target[0], -100, 100, 0, "target load position x"),
    REAL("metrics.target_y", "m", target[1], -100, 100, 0, "target load position y"),
    REAL("metrics.target_z", "m", target[2], -100, 100, 0, "target load position z"),

    /* the single-mass LuGre rig (cranesim friction) */
    REAL("rig.mass", "kg", rig.mass, 0, 1e6, CS_LO_OPEN, "rig: sliding mass"),
    REAL("rig.sigma0", "N/m", rig.lugre.sigma0, 0, 1e12, CS_LO_OPEN, "rig: bristle stiffness"),
    REAL("rig.sigma1", "N s/m", rig.lugre.sigma1, 0, 1e8, 0, "rig: bristle damping"),
    REAL("rig.sigma2", "N s/m", rig.lugre.sigma2, 0, 1e6, 0, "rig: viscous coefficient"),
    REAL("rig.fc", "N", rig.lugre.mu_k, 0, 1e6, 0, "rig: Coulomb force F_c"),
    REAL("rig.fs", "N", rig.lugre.mu_s, 0, 1e6, 0, "rig: static force F_s"),
    REAL("rig.vs", "m/s", rig.lugre.v_s, 0, 100, CS_LO_OPEN, "rig: Stribeck velocity"),
    REAL("rig.spring", "N/m", rig.spring, 0, 1e9, CS_LO_OPEN, "rig: pulling spring of the stick-slip test"),
    REAL("rig.pull_speed", "m/s", rig.pull_speed, 0, 100, CS_LO_OPEN, "rig: speed of the spring's far end"),
    REAL("rig.dt", "s", rig.dt, 0, 1e-2, CS_LO_OPEN, "rig: RK4 step (cranesim friction, and fits with rig.integrator = rk4)"),
    ENUM("rig.integrator", rig.integrator, "cvode|rk4|rk8pd", "rig: integrator of the fits' rig records: rk8pd (explicit Prince-Dormand 8(9); CVODE where a run turns stiff), cvode (BDF) or rk4 at rig.dt"),
    REAL("rig.rtol", "-", rig.rtol, 0, 1e-2, CS_LO_OPEN, "rig: relative tolerance of rk8pd and CVODE"),
    REAL("rig.atol", "m | m/s", rig.atol, 0, 1, CS_LO_OPEN, "rig: absolute tolerance of rk8pd and CVODE, of x and v (z: rig.rtol F_s/sigma0)"),
};

enum { NREG = (int)(sizeof REG / sizeof REG[0]) };

int cs_param_count(void) { return NREG; }

const csParamInfo *cs_param_at(int i) {
  return i >= 0 && i < NREG ? &REG[i] : NULL;
}

const csParamInfo *cs_param_find(const char *name) {
  for (int i = 0; i < NREG; i++)
    if (strcmp(REG[i].name, name) == 0) return &REG[i];
  return NULL;
}

/* Levenshtein distance, case-insensitive, for names up to 127 characters */
static int edit_distance(const char *a, const char *b) {
  int la = (int)strlen(a), lb = (int)strlen(b);
  if (la > 127 || lb > 127) return 1000;
  int prev[128], cur[128];
  for (int j = 0; j <= lb; j++) prev[j] = j;
  for (int i = 1; i <= la; i++) {
    cur[0] = i;
    for (int j = 1; j <= lb; j++) {
      int cost = tolower((unsigned char)a[i - 1]) != tolower((unsigned char)b[j - 1]);
      int v = prev[j - 1] + cost;
      if (prev[j] + 1 < v) v = prev[j] + 1;
      if (cur[j - 1] + 1 < v) v = cur[j - 1] + 1;
      cur[j] = v;
    }
    memcpy(prev, cur, sizeof(int) * (size_t)(lb + 1));
  }
  return prev[lb];
}

const char *cs_nearest_name(const char *name, int n, const char *(*name_at)(int)) {
  const char *best = NULL;
  int bd = 1000;
  for (int i = 0; i < n; i++) {
    int dd = edit_distance(name, name_at(i));
    if (dd < bd) {
      bd = dd;
      best = name_at(i);
    }
  }
  int limit = (int)strlen(name) / 3;
  if (limit < 2) limit = 2;
  return bd <= limit ? best : NULL;
}

static const char *reg_name(int i) { return REG[i].name; }

const char *cs_param_suggest(const char *name) { return cs_nearest_name(name, NREG, reg_name); }

static void *field(csModel *m, const csParamInfo *p, int k) {
  return (char *)m + p->offset + (size_t)k * p->stride;
}

double cs_param_get(const csModel *m, const csParamInfo *p) {
  const char *f = (const char *)m + p->offset;
  if (p->type == CS_PARAM_FILE) return ((const csProfile *)f)->ntable;
  if (p->type == CS_PARAM_REAL) return *(const double *)f;
  return (double)*(const int *)f;
}

int cs_param_choice(const csParamInfo *p, int k, char *buf, int size) {
  const char *s = p->choices;
  for (int i = 0; s && i < k; i++) {
    s = strchr(s, '|');
    if (s) s++;
  }
  if (!s) return 0;
  const char *e = strchr(s, '|');
  int n = e ? (int)(e - s) : (int)strlen(s);
  snprintf(buf, (size_t)size, "%.*s", n, s);
  return 1;
}

void cs_param_format(const csModel *m, const csParamInfo *p, char *buf,
                     int size) {
  double v = cs_param_get(m, p);
  if (p->type == CS_PARAM_FILE) {
    if (v > 0) snprintf(buf, (size_t)size, "(%d points)", (int)v);
    else snprintf(buf, (size_t)size, "(none)");
  } else if (p->type == CS_PARAM_ENUM) {
    if (!cs_param_choice(p, (int)v, buf, size)) snprintf(buf, (size_t)size, "?");
  } else if (p->type == CS_PARAM_INT) {
    snprintf(buf, (size_t)size, "%d", (int)v);
  } else {
    snprintf(buf, (size_t)size, "%.10g", v);
  }
}

void cs_param_format_unit(const csModel *m, const csParamInfo *p, char *buf, int size) {
  cs_param_format(m, p, buf, size);
  if (p->type == CS_PARAM_REAL && strcmp(p->unit, "rad") == 0) {
    size_t n = strlen(buf);
    snprintf(buf + n, (size_t)size > n ? (size_t)size - n : 0, " rad");
  }
}

int cs_param_bare_angles(const csParamInfo *p, const char *text) {
  if (!p || p->type != CS_PARAM_REAL || strcmp(p->unit, "rad") != 0) return 0;
  int n = 0;
  for (const char *s = text; *s;) {
    char *end;
    if (!(isdigit((unsigned char)*s) || ((*s == '-' || *s == '+' || *s == '.') && s[1]))) {
      /* skip a word (linspace, deg) whole */
      if (isalpha((unsigned char)*s)) while (isalnum((unsigned char)*s) || *s == '_') s++;
      else s++;
      continue;
    }
    double v = strtod(s, &end);
    if (end == s) {
      s++;
      continue;
    }
    s = end;
    while (*s == ' ' || *s == '\t') s++;
    if (!isalpha((unsigned char)*s) && v != 0) n++; /* a number followed by no unit (0 is 0 in any) */
  }
  return n;
}

void cs_param_text_si(const csParamInfo *p, double v, char *buf, int size) {
  if (p->type == CS_PARAM_ENUM) {
    if (!cs_param_choice(p, (int)v, buf, size)) snprintf(buf, (size_t)size, "?");
  } else if (p->type == CS_PARAM_INT) {
    snprintf(buf, (size_t)size, "%d", (int)v);
  } else {
    snprintf(buf, (size_t)size, "%.10g", v);
  }
}

void cs_param_text(const csParamInfo *p, double v, char *buf, int size) {
  if (p->type == CS_PARAM_ENUM || p->type == CS_PARAM_INT) cs_param_text_si(p, v, buf, size);
  else if (strcmp(p->unit, "rad") == 0) snprintf(buf, (size_t)size, "%.4g deg", v * 180.0 / CS_PI);
  else if (strcmp(p->unit, "-") == 0) snprintf(buf, (size_t)size, "%.4g", v);
  else snprintf(buf, (size_t)size, "%.4g %s", v, p->unit);
}

static csStatus check_bounds(const csParamInfo *p, double v, csError *err) {
  int below = (p->flags & CS_LO_OPEN) ? !(v > p->lo) : !(v >= p->lo);
  if (!isfinite(v) || below || !(v <= p->hi))
    return cs_error_set(err, CS_ERR_BOUNDS, p->name,
                        "value %g %s is out of bounds %s%g, %g]", v, p->unit,
                        (p->flags & CS_LO_OPEN) ? "(" : "[", p->lo, p->hi);
  return CS_OK;
}

csStatus cs_param_set_value(csModel *m, const csParamInfo *p, double v,
                            csError *err) {
  if (p->type == CS_PARAM_FILE)
    return cs_error_set(err, CS_ERR_INVALID, p->name,
                        "a table is read from a file: set it in a model or "
                        "study file");
  if (p->type == CS_PARAM_ENUM) {
    char tmp[64];
    if (v != floor(v) || !cs_param_choice(p, (int)v, tmp, sizeof tmp) || v < 0)
      return cs_error_set(err, CS_ERR_BOUNDS, p->name,
                          "%g is not a choice of %s", v, p->choices);
    *(int *)field(m, p, 0) = (int)v;
    return CS_OK;
  }
  csStatus st = check_bounds(p, v, err);
  if (st != CS_OK) return st;
  if (p->type == CS_PARAM_INT) {
    if (v != floor(v))
      return cs_error_set(err, CS_ERR_PARSE, p->name, "%g is not a whole number", v);
    *(int *)field(m, p, 0) = (int)v;
    return CS_OK;
  }
  for (int k = 0; k < p->count; k++) *(double *)field(m, p, k) = v;
  return CS_OK;
}

/* a number and an optional unit: the parameter's unit, or deg for rad */
static csStatus parse_number(const csParamInfo *p, const char *text, double *out,
                             csError *err) {
  char *end;
  while (isspace((unsigned char)*text)) text++;
  double v = strtod(text, &end);
  if (end == text)
    return cs_error_set(err, CS_ERR_PARSE, p->name,
                        "'%s' is not a number", text);
  while (isspace((unsigned char)*end)) end++;
  char unit[32] = "";
  snprintf(unit, sizeof unit, "%s", end);
  for (int n = (int)strlen(unit); n > 0 && isspace((unsigned char)unit[n - 1]); n--)
    unit[n - 1] = '\0';
  if (unit[0]) {
    if (strcmp(p->unit, "rad") == 0 && strcmp(unit, "deg") == 0)
      v *= CS_PI / 180.0;
    else if (strcmp(unit, p->unit) != 0)
      return cs_error_set(err, CS_ERR_PARSE, p->name,
                          "'%s': unit '%s' is not accepted (the unit is %s%s)",
                          text, unit, p->unit,
                          strcmp(p->unit, "rad") == 0 ? ", or deg" : "");
  }
  if (!isfinite(v))
    return cs_error_set(err, CS_ERR_PARSE, p->name, "'%s' is not finite", text);
  /* a bare angle beyond a full turn is almost surely meant in degrees */
  if (!unit[0] && strcmp(p->unit, "rad") == 0 && fabs(v) > 2 * CS_PI)
    return cs_error_set(err, CS_ERR_PARSE, p->name,
                        "'%s' has no unit and would be %g rad, more than a full turn: did you mean %g deg? "
                        "(write the unit: '%g deg' or '%g rad')", text, v, v, v, v);
  *out = v;
  return CS_OK;
}

csStatus cs_param_set(csModel *m, const char *name, const char *value,
                      csError *err) {
  const csParamInfo *p = cs_param_find(name);
  if (!p) {
    const char *s = cs_param_suggest(name);
    if (s)
      return cs_error_set(err, CS_ERR_UNKNOWN_KEY, name,
                          "unknown parameter (did you mean '%s'?)", s);
    return cs_error_set(err, CS_ERR_UNKNOWN_KEY, name,
                        "unknown parameter (`cranesim params` lists them)");
  }
  if (p->type == CS_PARAM_FILE) return cs_param_set_value(m, p, 0, err);
  if (p->type == CS_PARAM_ENUM) {
    char choice[64], v[64];
    snprintf(v, sizeof v, "%s", value);
    char *s = v;
    while (isspace((unsigned char)*s)) s++;
    for (int n = (int)strlen(s); n > 0 && isspace((unsigned char)s[n - 1]); n--)
      s[n - 1] = '\0';
    for (int k = 0; cs_param_choice(p, k, choice, sizeof choice); k++)
      if (strcmp(choice, s) == 0) return cs_param_set_value(m, p, k, err);
    return cs_error_set(err, CS_ERR_PARSE, name,
                        "'%s' is not one of %s", s, p->choices);
  }
  double v = 0.0;
  csStatus st = parse_number(p, value, &v, err);
  if (st != CS_OK) return st;
  return cs_param_set_value(m, p, v, err);
}

unsigned long long cs_fnv1a(unsigned long long h, const void *p, size_t n) {
  const unsigned char *b = p;
  for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * CS_FNV_PRIME;
  return h;
}

unsigned long long cs_fnv1a_word(unsigned long long h, unsigned long long w) { return (h ^ w) * CS_FNV_PRIME; }

unsigned long long cs_param_hash(const csModel *m, unsigned long long h) {
  /* the shapers' keys count only when a drive has one: a model without
   * shapers keeps the fingerprint it had before they existed (the spline
   * moves' keys likewise) */
  int shaped = 0, splined = 0;
  for (int j = 0; j < CS_ND; j++) shaped |= m->drive[j].ref.shaper.kind != CS_SHAPER_NONE;
  for (int j = 0; j < CS_ND; j++) splined |= m->drive[j].ref.spline.n > 0;
  for (int i = 0; i < NREG; i++) {
    const csParamInfo *p = &REG[i];
    if (p->flags & CS_ALIAS) continue;
    if ((p->flags & CS_SHAPER_KEY) && !shaped) continue;
    if ((p->flags & CS_SPLINE_KEY) && !splined) continue;
    if (p->type == CS_PARAM_FILE) {
      const csProfile *pr = (const csProfile *)((const char *)m + p->offset);
      h = cs_fnv1a(h, &pr->ntable, sizeof pr->ntable);
      if (pr->ntable > 0) h = cs_fnv1a(h, pr->table, sizeof(double) * 3 * (size_t)pr->ntable);
      continue;
    }
    size_t size = p->type == CS_PARAM_REAL ? sizeof(double) : sizeof(int);
    for (int k = 0; k < p->count; k++) h = cs_fnv1a(h, (const char *)m + p->offset + (size_t)k * p->stride, size);
  }
  return h;
}
