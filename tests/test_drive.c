/* test_drive.c - driving functions: quintic and trapezoidal moves,
 * sequences, spline moves, tables with monotone cubic interpolation. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "cs_config.h"
#include "cs_drive.h"
#include "cs_math.h"

/* the rate must be the derivative of the reference */
static double rate_error(const csProfile *p, double t0, double t1) {
  double worst = 0, h = 1e-6;
  for (double t = t0; t <= t1; t += 0.0137) {
    double qa, qb, q, qd, dummy;
    cs_drive_eval(p, t - h, &qa, &dummy);
    cs_drive_eval(p, t + h, &qb, &dummy);
    cs_drive_eval(p, t, &q, &qd);
    worst = fmax(worst, fabs((qb - qa) / (2 * h) - qd));
  }
  return worst;
}

int main(void) {
  csProfile p;
  memset(&p, 0, sizeof p);
  double q, qd;

  /* quintic rest to rest */
  p.q0 = 0.5;
  p.move[0] = (csMove){CS_MOVE_QUINTIC, 1.0, 8.0, 2.0, 0.25};
  cs_drive_eval(&p, 0.5, &q, &qd);
  CHECK(q == 0.5 && qd == 0, "hold before the move");
  cs_drive_eval(&p, 5.0, &q, &qd);
  CHECK(fabs(q - 1.5) < 1e-15 && fabs(qd - 2.0 / 8 * 30 / 16) < 1e-15, "midpoint %g %g", q, qd);
  cs_drive_eval(&p, 9.5, &q, &qd);
  CHECK(q == 2.5 && qd == 0, "held at the end");
  CHECK(rate_error(&p, 0, 10) < 1e-7, "quintic rate");
  CHECK(cs_drive_end(&p) == 9.0, "end time");

  /* trapezoid: peak speed delta / (T (1 - r)), reaches delta */
  p.move[0] = (csMove){CS_MOVE_TRAPEZOID, 1.0, 4.0, 3.0, 0.25};
  cs_drive_eval(&p, 3.0, &q, &qd);
  CHECK(fabs(qd - 1.0) < 1e-12 && fabs(q - 0.5 - 1.5) < 1e-12, "cruise: %g %g", q, qd);
  cs_drive_eval(&p, 5.0, &q, &qd);
  CHECK(fabs(q - 3.5) < 1e-12 && qd == 0, "end %g", q);
  CHECK(rate_error(&p, 0, 6) < 1e-7, "trapezoid rate");

  /* a sequence of moves: out and back */
  p.move[0] = (csMove){CS_MOVE_QUINTIC, 0.0, 2.0, 1.0, 0.25};
  p.move[1] = (csMove){CS_MOVE_TRAPEZOID, 3.0, 2.0, -1.0, 0.5};
  cs_drive_eval(&p, 2.5, &q, &qd);
  CHECK(fabs(q - 1.5) < 1e-15, "after move 1: %g", q);
  cs_drive_eval(&p, 6.0, &q, &qd);
  CHECK(fabs(q - 0.5) < 1e-15 && qd == 0, "after move 2: %g", q);
  CHECK(cs_drive_end(&p) == 5.0, "sequence end %g", cs_drive_end(&p));
  CHECK(rate_error(&p, 0, 6) < 1e-7, "sequence rate");

  /* a table: through its points, monotone between monotone data, at rest
   * at both ends, held outside */
  FILE *f = fopen("/tmp/cs_test_table.csv", "w");
  fprintf(f, "t,psi2\n# a comment\n0, 0\n1, 10\n2, 60\n3, 90\n4, 90\n");
  fclose(f);
  csModel tm;
  cs_model_default(&tm);
  csError err;
  CHECK(cs_config_load_table(&tm, 0, "/tmp/cs_test_table.csv", "deg", &err) == CS_OK, "table: %s", err.msg);
  p = tm.drive[0].ref;
  CHECK(p.ntable == 5, "points %d", p.ntable);
  double rad = CS_PI / 180;
  int through = 1, mono = 1;
  double prev = -1;
  for (int k = 0; k < 5; k++) {
    cs_drive_eval(&p, (double)k, &q, &qd);
    through &= fabs(q - p.table[3 * k + 1]) < 1e-14;
  }
  for (double t = 0; t <= 4; t += 0.001) {
    cs_drive_eval(&p, t, &q, &qd);
    mono &= q >= prev - 1e-15 && q <= 90 * rad + 1e-12;
    prev = q;
  }
  CHECK(through, "the table's points are kept");
  CHECK(mono, "no overshoot between monotone points");
  cs_drive_eval(&p, 0.0, &q, &qd);
  CHECK(qd == 0, "table starts at rest");
  cs_drive_eval(&p, 7.0, &q, &qd);
  CHECK(fabs(q - 90 * rad) < 1e-14 && qd == 0, "held after the table");
  CHECK(rate_error(&p, 0.01, 3.99) < 1e-6, "table rate");
  CHECK(cs_drive_end(&p) == 4.0, "table end");

  /* bad tables name file and line */
  f = fopen("/tmp/cs_test_table.csv", "w");
  fprintf(f, "t,q\n0,0\n1,1\n1,2\n");
  fclose(f);
  CHECK(cs_config_load_table(&tm, 0, "/tmp/cs_test_table.csv", "rad", &err) == CS_ERR_PARSE &&
        err.line == 4 && strstr(err.msg, "increase"), "non-increasing times: line %d %s", err.line, err.msg);
  f = fopen("/tmp/cs_test_table.csv", "w");
  fprintf(f, "0,0\n1,abc\n");
  fclose(f);
  CHECK(cs_config_load_table(&tm, 0, "/tmp/cs_test_table.csv", "rad", &err) == CS_ERR_PARSE && err.line == 2,
        "malformed value: line %d", err.line);
  CHECK(cs_config_load_table(&tm, 3, "/tmp/cs_test_table.csv", "deg", &err) == CS_ERR_PARSE,
        "degrees for the telescope refused");
  CHECK(cs_config_load_table(&tm, 0, "/tmp/no_such_table.csv", "rad", &err) == CS_ERR_IO, "missing table");
  remove("/tmp/cs_test_table.csv");
  cs_model_release(&tm);

  /* a spline move: rest to rest over [t0, t0 + duration], travels delta,
   * monotone for weights >= 0, its rate the derivative, added to a move */
  csProfile sp;
  memset(&sp, 0, sizeof sp);
  sp.q0 = 0.25;
  sp.spline = (csSpline){.n = 5, .t0 = 2.0, .duration = 8.0, .delta = 1.5, .c = {0.2, 1.0, 0.0, 3.0, 0.7}};
  cs_drive_eval(&sp, 1.9, &q, &qd);
  CHECK(q == 0.25 && qd == 0, "spline: held before its start");
  cs_drive_eval(&sp, 10.0, &q, &qd);
  CHECK(fabs(q - 1.75) < 1e-15 && qd == 0, "spline: travels delta (%.17g)", q);
  double before = 0.25, worst_back = 0, edge = 0;
  for (double t = 2.0; t <= 10.0; t += 0.001) {
    cs_drive_eval(&sp, t, &q, &qd);
    worst_back = fmax(worst_back, before - q);
    before = q;
  }
  cs_drive_eval(&sp, 2.0 + 1e-3, &q, &qd);
  edge = fmax(edge, qd);
  cs_drive_eval(&sp, 10.0 - 1e-3, &q, &qd);
  edge = fmax(edge, qd);
  CHECK(worst_back <= 0 && edge < 1e-8, "spline: monotone (%g back) and at rest at its ends (rate %g)", worst_back, edge);
  CHECK(rate_error(&sp, 1.5, 10.5) < 1e-7, "spline: rate %g", rate_error(&sp, 1.5, 10.5));
  /* one weight: the rate is the B-spline itself, its peak 2/3 at the knot,
   * delta / h there (h = duration / 4) */
  sp.spline = (csSpline){.n = 1, .t0 = 0.0, .duration = 4.0, .delta = 1.0, .c = {2.0}};
  sp.q0 = 0.0;
  cs_drive_eval(&sp, 2.0, &q, &qd);
  CHECK(fabs(q - 0.5) < 1e-15 && fabs(qd - 2.0 / 3.0) < 1e-15, "spline: one B-spline %g %g", q, qd);
  sp.move[0] = (csMove){CS_MOVE_QUINTIC, 5.0, 2.0, 0.5, 0.25};
  cs_drive_eval(&sp, 8.0, &q, &qd);
  CHECK(fabs(q - 1.5) < 1e-15 && cs_drive_end(&sp) == 7.0, "spline plus a move: %g, ends %g", q, cs_drive_end(&sp));
  sp.move[0].kind = CS_MOVE_NONE;
  CHECK(cs_drive_end(&sp) == 4.0, "spline: its end %g", cs_drive_end(&sp));
  sp.spline.n = 0;
  CHECK(cs_drive_end(&sp) == 0.0, "no spline: n = 0");
  return check_done("test_drive");
}
