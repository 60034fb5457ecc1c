/* test_init.c - the start of a fit from its data (init.c) on signals whose
 * answers are known: derivatives of a parabola, the Stribeck curve of a
 * steady table, the breakaway and presliding stiffness of a stick phase
 * written in closed form. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "cs_math.h"
#include "cs_rig.h"
#include "init_impl.h"

static double g_of(double v, double fc, double fs, double vs) { return fc + (fs - fc) * exp(-(v / vs) * (v / vs)); }

int main(void) {
  /* a parabola 3 + 2 t - 5 t^2: the smoothing keeps it, its slope and its
   * curvature exact (the kernels' moments), evenly sampled and not, ends too */
  for (int uneven = 0; uneven < 2; uneven++) {
    enum { N = 2001 };
    static double t[N], y[N], y0[N], y1[N], y2[N];
    for (int i = 0; i < N; i++) {
      t[i] = 1e-3 * i + (uneven && i > 0 && i < N - 1 ? 3e-4 * sin(0.7 * i) : 0.0);
      y[i] = 3 + 2 * t[i] - 5 * t[i] * t[i];
    }
    CHECK(cs_smooth_derivatives(t, y, N, 0.01, y0, y1, y2) == 0, "smoothing a parabola failed");
    double e0 = 0, e1 = 0, e2 = 0;
    for (int i = 0; i < N; i++) {
      e0 = fmax(e0, fabs(y0[i] - y[i]));
      e1 = fmax(e1, fabs(y1[i] - (2 - 10 * t[i])));
      e2 = fmax(e2, fabs(y2[i] + 10));
    }
    /* uneven samples go through a linear interpolation: its error is h^2/8 y'' */
    double tol = uneven ? 1e-5 : 1e-9;
    CHECK(e0 < tol && e1 < (uneven ? 2e-2 : 1e-8) && e2 < (uneven ? 0.5 : 1e-5),
          "parabola (%s): errors %.3g (value), %.3g (slope), %.3g (curvature)", uneven ? "uneven" : "even", e0, e1,
          e2);
    NOTE("parabola (%s samples): errors %.2g, %.2g, %.2g", uneven ? "uneven" : "even", e0, e1, e2);
  }
  /* a sine with noise: the derivatives follow within a few per cent */
  {
    enum { N = 4001 };
    static double t[N], y[N], y1[N], y2[N];
    unsigned long long s = 7;
    for (int i = 0; i < N; i++) {
      t[i] = 1e-3 * i;
      s = s * 6364136223846793005ULL + 1442695040888963407ULL;
      y[i] = sin(2 * t[i]) + 1e-6 * ((double)(s >> 11) / 9007199254740992.0 - 0.5);
    }
    cs_smooth_derivatives(t, y, N, 0.01, NULL, y1, y2);
    double e1 = 0, e2 = 0;
    for (int i = 100; i < N - 100; i++) {
      e1 = fmax(e1, fabs(y1[i] - 2 * cos(2 * t[i])));
      e2 = fmax(e2, fabs(y2[i] + 4 * sin(2 * t[i])));
    }
    CHECK(e1 < 2e-3 && e2 < 2e-2, "sine: slope error %.3g, curvature error %.3g", e1, e2);
  }
  /* the Stribeck curve from a steady table (both directions) */
  {
    const double fc = 2.5, fs = 3.5, vs = 3e-3, s2 = 1.2;
    enum { N = 160 };
    double v[N], F[N];
    for (int i = 0; i < N / 2; i++) {
      double sp = 1e-4 * pow(1e4, (double)i / (N / 2 - 1));
      v[2 * i] = sp, v[2 * i + 1] = -sp;
      F[2 * i] = g_of(sp, fc, fs, vs) + s2 * sp;
      F[2 * i + 1] = -F[2 * i];
    }
    csInvSamples smp;
    memset(&smp, 0, sizeof smp);
    CHECK(cs_inv_add(&smp, v, F, NULL, N) == 0, "adding samples failed");
    double c[4] = {0};
    CHECK(cs_inv_stribeck(&smp, 1e-5, 1, NAN, 2, c) == 0, "no Stribeck curve from a steady table");
    CHECK(fabs(c[0] / fc - 1) < 1e-4 && fabs(c[1] / fs - 1) < 1e-4 && fabs(c[2] / vs - 1) < 1e-3 &&
              fabs(c[3] / s2 - 1) < 1e-4,
          "steady table: F_c %.6g F_s %.6g v_s %.6g sigma2 %.6g (truth 2.5 3.5 0.003 1.2)", c[0], c[1], c[2], c[3]);
    /* with F_s given, the rest */
    CHECK(cs_inv_stribeck(&smp, 1e-5, 1, fs, 1, c) == 0 && fabs(c[0] / fc - 1) < 1e-4 && fabs(c[2] / vs - 1) < 1e-3,
          "steady table with F_s given: F_c %.6g v_s %.6g", c[0], c[2]);
    cs_inv_samples_free(&smp);
  }
  /* a stick phase in closed form: loading at constant rate in +x from F_p,
   * F = F_s - (F_s - F_p) exp(-sigma0 (x - x_p) / F_s), ending at its
   * largest force; then a slide */
  {
    const double fs = 1.5, sigma0 = 2e5, Fp = 0.5;
    enum { N = 1300 };
    double v[N], F[N], x[N];
    for (int i = 0; i < N; i++) {
      if (i < 1000) { /* stuck: creeping at 1e-7 m per sample (v ~ 0) */
        x[i] = 1e-8 * i;
        v[i] = 0.0;
        F[i] = fs - (fs - Fp) * exp(-sigma0 * x[i] / fs);
      } else if (i < 1200) { /* sliding, then stuck again (a whole cycle) */
        x[i] = 1e-5 + 1e-3 * (i - 1000);
        v[i] = 1.0;
        F[i] = 1.0;
      } else {
        x[i] = x[1199];
        v[i] = 0.0;
        F[i] = 0.8;
      }
    }
    csInvSamples smp;
    memset(&smp, 0, sizeof smp);
    cs_inv_add(&smp, v, F, x, N);
    double s0 = 0, fb = 0;
    CHECK(smp.nruns == 2, "%d stick phases, not 2", smp.nruns);
    CHECK(cs_inv_breakaway(&smp, &fb) == 0 && fabs(fb - F[999]) < 1e-12, "breakaway %.6g, not %.6g", fb, F[999]);
    CHECK(cs_inv_stiffness(&smp, fs, &s0) == 0 && fabs(s0 / sigma0 - 1) < 1e-9, "presliding stiffness %.6g, not 2e5",
          s0);
    cs_inv_samples_free(&smp);
  }
  /* the law along an imposed velocity (a chirp through the Stribeck
   * region, both ways), made by the rig under CVODE at 1e-11: the
   * equation error gives back all six parameters from starts 20-60 % off,
   * to 5e-4 in substeps (the mean velocity held: 1.8e-3) */
  {
    enum { N = 20001 };
    static double t[N], v[N], F[N];
    csModel m;
    cs_model_default(&m);
    csRig r = m.rig;
    r.integrator = CS_RIG_CVODE, r.rtol = 1e-11, r.atol = 1e-13;
    for (int i = 0; i < N; i++) {
      t[i] = 1e-3 * i;
      double a = 2e-3 * pow(50.0, t[i] / 20.0), ph = 2 * CS_PI * (0.2 * t[i] + 0.5 * (4.8 / 20.0) * t[i] * t[i] / 2);
      v[i] = a * sin(ph);
    }
    csRigDrive d = {.experiment = CS_RIG_IMPOSED_V, .n = N, .t = t, .in = v};
    static double out[N][CS_RIG_NOUT];
    csError err;
    csRigSim *sim = cs_rig_sim_create();
    CHECK(sim && cs_rig_run(sim, &r, &d, out, &err) == CS_OK, "the chirp did not run");
    cs_rig_sim_free(sim);
    for (int i = 0; i < N; i++) F[i] = out[i][CS_RIG_F];
    csInvTracks tr;
    memset(&tr, 0, sizeof tr);
    CHECK(cs_inv_track_add(&tr, t, v, F, N) == 0 && tr.ntrack == 1 && tr.n == N, "the track was not added");
    const csLuGre *L = &r.lugre;
    double truth[6] = {L->sigma0, L->sigma1, L->sigma2, L->mu_k, L->mu_s, L->v_s};
    double th[6] = {1.6 * L->sigma0, 0.5 * L->sigma1, 1.3 * L->sigma2, 0.8 * L->mu_k, 1.2 * L->mu_s, 1.6 * L->v_s};
    double lo[6], hi[6], rms = NAN, worst = 0;
    int fit[6] = {1, 1, 1, 1, 1, 1};
    for (int q = 0; q < 6; q++) lo[q] = truth[q] * 1e-3, hi[q] = truth[q] * 1e3;
    CHECK(cs_inv_dynamic(&tr, fit, lo, hi, th, 0, 2, &rms) == 0, "the equation error failed");
    double coarse = 0;
    for (int q = 0; q < 6; q++) coarse = fmax(coarse, fabs(th[q] / truth[q] - 1));
    CHECK(cs_inv_dynamic(&tr, fit, lo, hi, th, 1, 2, &rms) == 0, "the equation error in substeps failed");
    for (int q = 0; q < 6; q++) worst = fmax(worst, fabs(th[q] / truth[q] - 1));
    CHECK(worst < 5e-4, "the law along the chirp (substeps): largest relative error %.3g (sigma0 %.6g sigma1 %.6g sigma2 %.6g "
          "F_c %.6g F_s %.6g v_s %.6g)", worst, th[0], th[1], th[2], th[3], th[4], th[5]);
    NOTE("the law along an imposed chirp: largest relative error %.2g (with the mean velocity held %.2g), RMS %.2g N",
         worst, coarse, rms);
    /* held parameters stay as given */
    double th2[6];
    memcpy(th2, truth, sizeof th2);
    th2[3] *= 1.1;
    int fit2[6] = {0, 0, 0, 1, 0, 0};
    CHECK(cs_inv_dynamic(&tr, fit2, lo, hi, th2, 1, 1, &rms) == 0 && fabs(th2[3] / truth[3] - 1) < 1e-3 &&
              th2[0] == truth[0] && th2[4] == truth[4],
          "F_c alone: %.6g (truth %.6g), the others held", th2[3], truth[3]);
    cs_inv_tracks_free(&tr);
  }
  return check_done("test_init");
}
