/*
 * dop853.c - Dormand-Prince 8(5,3) with the 7th-order dense output.
 *
 * Coefficients: E. Hairer, S. P. Norsett, G. Wanner, Solving ODEs I, 2nd ed.,
 * Sect. II.10 (code DOP853, dated 2004), after P. J. Prince and J. R. Dormand, "High
 * order embedded Runge-Kutta formulae", J. Comp. Appl. Math. 7 (1981).
 * Twelve stages per step plus the FSAL stage f(t+h, x1); the error norm combines the
 * 5th- and 3rd-order estimates as in DOP853:
 *     err = |h| e5^2 / sqrt(n (e5^2 + 0.01 e3^2))
 * (weighted 2-norms squared), with step exponent 1/8. Dense output needs three further
 * stages (c = 0.1, 0.2, 7/9); they are computed only when the output is asked for.
 */
#include <math.h>

#include "dop853_tableau.h"
#include "solver_internal.h"

#define NS 12  /* stages of the step */
#define NSX 16 /* with FSAL and dense-output stages */

static const double C[NSX] = {0.0,
                              0.526001519587677318785587544488e-01,
                              0.789002279381515978178381316732e-01,
                              0.118350341907227396726757197510,
                              0.281649658092772603273242802490,
                              0.333333333333333333333333333333,
                              0.25,
                              0.307692307692307692307692307692,
                              0.651282051282051282051282051282,
                              0.6,
                              0.857142857142857142857142857142,
                              1.0,
                              1.0,
                              0.1,
                              0.2,
                              0.777777777777777777777777777778};

/* A[s][j], j < s; row 12 holds the weights b of the 8th-order solution. */
static const double A[NSX][NSX] = {
    HD_DOP853_A_ROWS,
    [12] = HD_DOP853_B,
    [13] = {5.61675022830479523392909219681e-2, 0, 0, 0, 0, 0,
            2.53500210216624811088794765333e-1, -2.46239037470802489917441475441e-1,
            -1.24191423263816360469010140626e-1, 1.5329179827876569731206322685e-1,
            8.20105229563468988491666602057e-3, 7.56789766054569976138603589584e-3,
            -8.298e-3},
    [14] = {3.18346481635021405060768473261e-2, 0, 0, 0, 0,
            2.83009096723667755288322961402e-2, 5.35419883074385676223797384372e-2,
            -5.49237485713909884646569340306e-2, 0, 0, -1.08347328697249322858509316994e-4,
            3.82571090835658412954920192323e-4, -3.40465008687404560802977114492e-4,
            1.41312443674632500278074618366e-1},
    [15] = {-4.28896301583791923408573538692e-1, 0, 0, 0, 0,
            -4.69762141536116384314449447206, 7.68342119606259904184240953878,
            4.06898981839711007970213554331, 3.56727187455281109270669543021e-1, 0, 0, 0,
            -1.39902416515901462129418009734e-3, 2.9475147891527723389556272149,
            -9.15095847217987001081870187138},
};

/* 3rd-order error weights: b minus bhh at stages 0, 8, 11. */
static const double BHH1 = 0.244094488188976377952755905512, BHH2 = 0.733846688281611857341361741547,
                    BHH3 = 0.220588235294117647058823529412e-1;

/* 5th-order error weights over stages 0..11 (stage 12 has weight 0). */
static const double E5[NS] = {0.1312004499419488073250102996e-1,
                              0,
                              0,
                              0,
                              0,
                              -0.1225156446376204440720569753e1,
                              -0.4957589496572501915214079952,
                              0.1664377182454986536961530415e1,
                              -0.3503288487499736816886487290,
                              0.3341791187130174790297318841,
                              0.8192320648511571246570742613e-1,
                              -0.2235530786388629525884427845e-1};

/* Dense-output weights: rows 4..7 of the interpolant, over all 16 stages. */
static const double D[4][NSX] = {
    {-0.84289382761090128651353491142e1, 0, 0, 0, 0, 0.56671495351937776962531783590,
     -0.30689499459498916912797304727e1, 0.23846676565120698287728149680e1,
     0.21170345824450282767155149946e1, -0.87139158377797299206789907490,
     0.22404374302607882758541771650e1, 0.63157877876946881815570249290,
     -0.88990336451333310820698117400e-1, 0.18148505520854727256656404962e2,
     -0.91946323924783554000451984436e1, -0.44360363875948939664310572000e1},
    {0.10427508642579134603413151009e2, 0, 0, 0, 0, 0.24228349177525818288430175319e3,
     0.16520045171727028198505394887e3, -0.37454675472269020279518312152e3,
     -0.22113666853125306036270938578e2, 0.77334326684722638389603898808e1,
     -0.30674084731089398182061213626e2, -0.93321305264302278729567221706e1,
     0.15697238121770843886131091075e2, -0.31139403219565177677282850411e2,
     -0.93529243588444783865713862664e1, 0.35816841486394083752465898540e2},
    {0.19985053242002433820987653617e2, 0, 0, 0, 0, -0.38703730874935176555105901742e3,
     -0.18917813819516756882830838328e3, 0.52780815920542364900561016686e3,
     -0.11573902539959630126141871134e2, 0.68812326946963000169666922661e1,
     -0.10006050966910838403183860980e1, 0.77771377980534432092869265740,
     -0.27782057523535084065932004339e1, -0.60196695231264120758267380846e2,
     0.84320405506677161018159903784e2, 0.11992291136182789328035130030e2},
    {-0.25693933462703749003312586129e2, 0, 0, 0, 0, -0.15418974869023643374053993627e3,
     -0.23152937917604549567536039109e3, 0.35763911791061412378285349910e3,
     0.93405324183624310003907691704e2, -0.37458323136451633156875139351e2,
     0.10409964950896230045147246184e3, 0.29840293426660503123344363579e2,
     -0.43533456590011143754432175058e2, 0.96324553959188282948394950600e2,
     -0.39177261675615439165231486172e2, -0.14972683625798562581422125276e3}};

/* y = x + h sum_{j<s} A[s][j] k[j] */
static void stage_arg(hd_solver *s, int st, double h, const double *x, double *y) {
  const size_t n = s->dim;
  for (size_t i = 0; i < n; ++i) y[i] = x[i];
  for (int j = 0; j < st; ++j) {
    const double a = A[st][j];
    if (a == 0.0) continue;
    const double *kj = s->k[j];
    for (size_t i = 0; i < n; ++i) y[i] += h * a * kj[i];
  }
}

static double dop853_step(hd_solver *s, double t, double h, const double *x, const double *f0,
                          double *x1, double *f1) {
  const size_t n = s->dim;
  double *y = s->ytmp;
  for (size_t i = 0; i < n; ++i) s->k[0][i] = f0[i];
  for (int st = 1; st < NS; ++st) {
    stage_arg(s, st, h, x, y);
    hd_solver_rhs(s, t + C[st] * h, y, s->k[st]);
  }
  stage_arg(s, NS, h, x, x1); /* row 12 = weights b */
  hd_solver_rhs(s, t + h, x1, f1);
  for (size_t i = 0; i < n; ++i) s->k[NS][i] = f1[i];

  double e5n = 0.0, e3n = 0.0;
  for (size_t i = 0; i < n; ++i) {
    double e5 = 0.0;
    for (int j = 0; j < NS; ++j) e5 += E5[j] * s->k[j][i];
    double e3 = -BHH1 * s->k[0][i] - BHH2 * s->k[8][i] - BHH3 * s->k[11][i];
    for (int j = 0; j < NS; ++j) e3 += A[NS][j] * s->k[j][i];
    double sc = s->cfg.atol + s->cfg.rtol * fmax(fabs(x[i]), fabs(x1[i]));
    e5 /= sc;
    e3 /= sc;
    e5n += e5 * e5;
    e3n += e3 * e3;
  }
  if (e5n == 0.0 && e3n == 0.0) return 0.0;
  return fabs(h) * e5n / sqrt((e5n + 0.01 * e3n) * (double)n);
}

static void dop853_dense(hd_solver *s, double th, double *out) {
  const size_t n = s->dim;
  const double h = s->st_h;
  const double *x0 = s->st_x0, *x1 = s->st_x1, *f0 = s->st_f0, *f1 = s->st_f1;
  if (!s->dense_ready) {
    double *y = s->ytmp;
    for (int st = NS + 1; st < NSX; ++st) {
      stage_arg(s, st, h, x0, y);
      hd_solver_rhs(s, s->st_t0 + C[st] * h, y, s->k[st]);
    }
    for (size_t i = 0; i < n; ++i) {
      double dy = x1[i] - x0[i];
      s->rc[0][i] = dy;
      s->rc[1][i] = h * f0[i] - dy;
      s->rc[2][i] = 2.0 * dy - h * (f1[i] + f0[i]);
      for (int r = 0; r < 4; ++r) {
        double acc = 0.0;
        for (int j = 0; j < NSX; ++j) acc += D[r][j] * s->k[j][i];
        s->rc[3 + r][i] = h * acc;
      }
    }
    s->dense_ready = 1;
  }
  const double u = 1.0 - th;
  for (size_t i = 0; i < n; ++i) {
    double v = s->rc[6][i] * th;
    v = (v + s->rc[5][i]) * u;
    v = (v + s->rc[4][i]) * th;
    v = (v + s->rc[3][i]) * u;
    v = (v + s->rc[2][i]) * th;
    v = (v + s->rc[1][i]) * u;
    v = (v + s->rc[0][i]) * th;
    out[i] = x0[i] + v;
  }
}

const hd_step_type hd_dop853_type = {"dop853", 8, 7, 1, dop853_step, dop853_dense};
const hd_step_type *const hd_step_dop853 = &hd_dop853_type;
