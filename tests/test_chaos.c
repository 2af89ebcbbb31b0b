/*
 * test_chaos.c - chaos diagnostics on the vehicle model: Lyapunov exponents through the
 * hump edges' jump matrices and the guards' saltation matrices, and the classification.
 *
 * Compares with:
 *  - the two-trajectory (Benettin) lambda1, integrated as one 8-dim system through the
 *    same solver and hump edges: the variational lambda1 agrees within 5 % at six speeds
 *    from 30 to 140 km/h and for the `ignore` road-rate treatment (all lambda1 < 0:
 *    stable period-1 orbits; agreement of negative exponents is meaningful too);
 *  - Liouville: the sum of the four exponents equals the time average of tr J (plus the
 *    log det of the jump and saltation matrices, 0 here) to round-off;
 *  - the model's continuity at its switching surfaces (F_cu = c_u v_u vanishes where c_u
 *    switches, F_ku = 0 at z = 0) and the state-independence of the edge impulse: the
 *    saltation matrices computed at the located crossings equal I to round-off, the jump
 *    matrices (central differences of the jump map) to 1e-6;
 *  - the linearisation at the static equilibrium: the body mode's decay rate
 *    -zeta w_b is within 10 % of lambda1 (small excitation, H = 1 mm at 30 km/h);
 *  - the paper's three speeds with the default parameters: the classification is
 *    recorded as found (period-1, converged under rtol/100), not as the paper claims
 *    (chaos at 58.6 km/h), see docs/chaos.md;
 *  - beyond the paper (symmetric damper w|w| and tire lift-off, humps of 80-100 mm at
 *    10-16 km/h): a period-doubling cascade 2 -> 4 -> 8 as the speed falls (15, 14.5,
 *    14 km/h at 80 mm), then chaos: at 100 mm, 12.5 km/h the variational and
 *    two-trajectory lambda1 agree within 5 % (lambda1 ~ 1.45 1/s), K > 0.9, and the
 *    saltation matrices at lift-off / touch-down differ from I (the tire damper force
 *    c_u v_u drops to 0 when the tire leaves the road: the field jumps there);
 *  - known outcomes of the rules: diverged (H = 30 mm at 50 km/h leaves the damper's
 *    dissipative range), unsettled (140 km/h after 500 periods: the Poincare sequence
 *    still contracts) and settled by --transient auto; the motion names of docs/cli.md §9;
 *    every error code of the API.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "humpdyn/chaos.h"
#include "humpdyn/humpdyn.h"

static void model(hd_model *m, double kmh, double H_mm, hd_xr_rate rate) {
  hd_vehicle_params vp;
  hd_vehicle_params_default(&vp);
  hd_road_params rp;
  hd_road_params_default(&rp);
  rp.speed = kmh / 3.6;
  rp.height = H_mm * 1e-3;
  rp.xr_rate = rate;
  char err[200];
  assert_int_equal(hd_model_init(m, &vp, &rp, err, sizeof err), HD_OK);
}

static void test_variational_vs_benettin(void **state) {
  (void)state;
  const double speeds[] = {30.0, 50.6, 58.6, 66.98, 100.0, 140.0};
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_lyap_workspace *w = hd_lyap_alloc(&cfg, 4, 1, NULL, 0);
  assert_non_null(w);
  for (size_t i = 0; i < 7; ++i) {
    hd_model m;
    int ign = i == 6;
    model(&m, ign ? 58.6 : speeds[i], 5.0, ign ? HD_XR_IGNORE : HD_XR_IMPULSE);
    double x0[4];
    hd_model_initial_state(&m, x0);
    hd_lyap_opts o;
    hd_lyap_opts_default(&o);
    o.n_transient = 20;
    o.n_record = 500;
    hd_lyap_result a, b;
    assert_int_equal(hd_lyapunov_model(w, &m, x0, 500, 0.0, &o, &a), HD_OK);
    assert_int_equal(hd_benettin_model(w, &m, x0, 500, 0.0, &o, &b), HD_OK);
    double rel = fabs(a.lambda[0] - b.lambda[0]) / fabs(b.lambda[0]);
    print_message("%5.2f km/h%s: variational %.5f 1/s (spread %.2g), Benettin %.5f 1/s, "
                  "rel. diff %.4f, crossings %ld, max|S-I| %.2g, jumps %ld max|S-I| %.2g\n",
                  ign ? 58.6 : speeds[i], ign ? " (ignore)" : "", a.lambda[0], a.spread,
                  b.lambda[0], rel, a.ncross, a.salt_dev, a.njump, a.jump_dev);
    assert_true(a.lambda[0] < 0.0 && b.lambda[0] < 0.0);
    assert_true(rel < 0.05);
    /* the model's surfaces need no correction and the impulse is state-independent */
    assert_true(a.ncross > 0);
    assert_true(a.salt_dev < 1e-10);
    assert_int_equal(a.njump, 2 * (20 + 500));
    assert_true(a.jump_dev < 1e-6);
  }
  hd_lyap_free(w);
}

static void test_spectrum_liouville(void **state) {
  (void)state;
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_lyap_workspace *w = hd_lyap_alloc(&cfg, 4, 4, NULL, 0);
  assert_non_null(w);
  hd_model m;
  model(&m, 58.6, 5.0, HD_XR_IMPULSE);
  double x0[4];
  hd_model_initial_state(&m, x0);
  hd_lyap_opts o;
  hd_lyap_opts_default(&o);
  o.m = 4;
  o.n_transient = 20;
  o.n_record = 500;
  double *run = malloc(4 * 500 * sizeof *run);
  assert_non_null(run);
  o.running_out = run;
  hd_lyap_result r;
  assert_int_equal(hd_lyapunov_model(w, &m, x0, 500, 0.0, &o, &r), HD_OK);
  print_message("58.6 km/h spectrum %.4f %.4f %.4f %.4f 1/s, sum %.6f, <tr J> %.6f\n", r.lambda[0],
                r.lambda[1], r.lambda[2], r.lambda[3], r.sum, r.trace_avg);
  assert_true(fabs(r.sum - r.trace_avg) < 1e-9 * fabs(r.sum));
  /* two complex Floquet pairs: body (~ -1.1 1/s) and wheel hop (~ -24 1/s) */
  assert_true(fabs(r.lambda[0] - r.lambda[1]) < 0.02 * fabs(r.lambda[0]));
  assert_true(fabs(r.lambda[2] - r.lambda[3]) < 0.02 * fabs(r.lambda[2]));
  assert_true(r.lambda[2] < 10.0 * r.lambda[0]);
  /* the running estimate ends at the result */
  assert_true(fabs(run[4 * 499] - r.lambda[0]) < 1e-12 * fabs(r.lambda[0]));
  free(run);
  hd_lyap_free(w);
}

static void test_small_excitation_linear_limit(void **state) {
  (void)state;
  /* H = 1 mm: the body-mode decay rate of the linearisation at the static equilibrium,
   * zeta w_b = c_eff / (2 Ms) with the damper seen through the spring divider. */
  hd_model m;
  model(&m, 30.0, 1.0, HD_XR_IMPULSE);
  const hd_vehicle_params *p = &m.veh.p;
  double ds = m.veh.delta_s, du = m.veh.delta_u;
  double K0 = p->k1 - 2.0 * p->k2 * ds + 3.0 * p->k3 * ds * ds;
  double kz = p->n * m.veh.kt * pow(du, p->n - 1.0);
  double frac = kz / (K0 + kz); /* share of the body motion across the suspension */
  double decay = p->c1 * frac * frac / (2.0 * p->ms);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_lyap_workspace *w = hd_lyap_alloc(&cfg, 4, 1, NULL, 0);
  double x0[4];
  hd_model_initial_state(&m, x0);
  hd_lyap_opts o;
  hd_lyap_opts_default(&o);
  o.n_transient = 20;
  o.n_record = 300;
  hd_lyap_result r;
  assert_int_equal(hd_lyapunov_model(w, &m, x0, 300, 0.0, &o, &r), HD_OK);
  print_message("H = 1 mm: lambda1 %.4f 1/s, linear body-mode estimate %.4f 1/s\n", r.lambda[0],
                -decay);
  assert_true(fabs(r.lambda[0] + decay) < 0.1 * decay);
  hd_lyap_free(w);
}

static void test_paper_speeds(void **state) {
  (void)state;
  const double speeds[] = {50.6, 58.6, 66.98};
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_classify_opts o;
  hd_classify_opts_default(&o);
  hd_classify_workspace *w = hd_classify_alloc(&cfg, &o, NULL, 0);
  assert_non_null(w);
  for (size_t i = 0; i < 3; ++i) {
    hd_model m;
    model(&m, speeds[i], 5.0, HD_XR_IMPULSE);
    hd_classify_result r;
    assert_int_equal(hd_classify_check(w, &m, NULL, &r), HD_OK);
    print_message("%.2f km/h: %s period %d, lambda1 %.4f 1/s (%.4f per period, unc %.2g), "
                  "Benettin %.4f, K %.3f, converged %d (refined lambda1 %.4f)\n",
                  speeds[i], hd_motion_name(r.motion), r.period, r.ev.lambda1,
                  r.ev.lambda1_per_period, r.ev.lambda1_unc, r.ev.lambda1_benettin, r.ev.k01,
                  r.converged, r.refined_lambda1);
    assert_int_equal(r.motion, HD_MOTION_PERIODIC);
    assert_int_equal(r.period, 1);
    assert_int_equal(r.converged, 1);
    assert_true(r.ev.lambda1 < -0.5 && r.ev.lambda1 > -2.0);
    assert_int_equal(r.ev.lambda_agree, 1);
    assert_true(r.ev.settled);
    assert_true(fabs(r.T - 1.0 / (speeds[i] / 3.6)) < 1e-12);
    assert_true(r.ev.transient_used == 500 && r.ev.record == 500);
  }
  hd_classify_free(w);
}

static void liftoff_model(hd_model *m, double kmh, double H_mm) {
  hd_vehicle_params vp;
  hd_vehicle_params_default(&vp);
  vp.symmetric_damper = 1;
  vp.tire_liftoff = 1;
  hd_road_params rp;
  hd_road_params_default(&rp);
  rp.speed = kmh / 3.6;
  rp.height = H_mm * 1e-3;
  assert_int_equal(hd_model_init(m, &vp, &rp, NULL, 0), HD_OK);
}

static void test_liftoff_cascade_and_chaos(void **state) {
  (void)state;
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  /* the two estimates on a chaotic point with a discontinuous field */
  hd_lyap_workspace *lw = hd_lyap_alloc(&cfg, 4, 1, NULL, 0);
  assert_non_null(lw);
  hd_model m;
  liftoff_model(&m, 12.5, 100.0);
  double x0[4];
  hd_model_initial_state(&m, x0);
  hd_lyap_opts lo;
  hd_lyap_opts_default(&lo);
  lo.n_transient = 20;
  lo.n_record = 1500;
  hd_lyap_result a, b;
  assert_int_equal(hd_lyapunov_model(lw, &m, x0, 1000, 0.0, &lo, &a), HD_OK);
  assert_int_equal(hd_benettin_model(lw, &m, x0, 1000, 0.0, &lo, &b), HD_OK);
  print_message("lift-off 100 mm 12.5 km/h: variational %.4f (sem %.2g), Benettin %.4f 1/s; "
                "crossings %ld (near-side %ld) of %ld located, max|S-I| %.3g\n",
                a.lambda[0], a.sem, b.lambda[0], a.ncross, a.nnudge, a.stats.nevents, a.salt_dev);
  assert_true(a.lambda[0] > 0.5 && b.lambda[0] > 0.5);
  assert_true(fabs(a.lambda[0] - b.lambda[0]) < 0.05 * b.lambda[0]);
  assert_true(a.salt_dev > 0.1);
  assert_true((double)a.ncross >= 0.99 * (double)a.stats.nevents);
  hd_lyap_free(lw);

  /* the cascade and the chaotic verdict */
  hd_classify_opts o;
  hd_classify_opts_default(&o);
  hd_classify_workspace *w = hd_classify_alloc(&cfg, &o, NULL, 0);
  assert_non_null(w);
  const double v[] = {15.0, 14.5, 14.0};
  const int N[] = {2, 4, 8};
  hd_classify_result r;
  for (int i = 0; i < 3; ++i) {
    liftoff_model(&m, v[i], 80.0);
    assert_int_equal(hd_classify_run(w, &m, NULL, &r), HD_OK);
    print_message("lift-off 80 mm %.1f km/h: %s period %d lambda1 %.3f K %.3f\n", v[i],
                  hd_motion_name(r.motion), r.period, r.ev.lambda1, r.ev.k01);
    assert_int_equal(r.motion, HD_MOTION_PERIODIC);
    assert_int_equal(r.period, N[i]);
    assert_true(r.ev.lambda1 < 0.0);
  }
  liftoff_model(&m, 12.5, 100.0);
  assert_int_equal(hd_classify_run(w, &m, NULL, &r), HD_OK);
  print_message("lift-off 100 mm 12.5 km/h: %s lambda1 %.3f (Benettin %.3f) K %.3f: %s\n",
                hd_motion_name(r.motion), r.ev.lambda1, r.ev.lambda1_benettin, r.ev.k01,
                r.ev.reason);
  assert_int_equal(r.motion, HD_MOTION_CHAOTIC);
  assert_int_equal(r.period, 0);
  assert_true(r.ev.k01 > 0.9);
  assert_true(r.ev.lambda1 > 0.5 && r.ev.lambda1_benettin > 0.5);
  assert_int_equal(r.ev.lambda1_source, 0);
  hd_classify_free(w);
}

static void test_diverged_unsettled_auto(void **state) {
  (void)state;
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_classify_opts o;
  hd_classify_opts_default(&o);
  hd_classify_workspace *w = hd_classify_alloc(&cfg, &o, NULL, 0);
  assert_non_null(w);
  hd_model m;
  hd_classify_result r;
  /* 30 mm at 50 km/h: the suspension velocity leaves the damper's dissipative range,
   * where the printed law c1 w + c2 w^2 pumps energy in (w' ~ w^2: a blow-up in finite
   * time); the state passes its velocity bound in the transient: diverged, having left
   * the physical range first (the damper's reason, kept as the transient's) */
  model(&m, 50.0, 30.0, HD_XR_IMPULSE);
  assert_int_equal(hd_classify_run(w, &m, NULL, &r), HD_OK);
  assert_int_equal(r.motion, HD_MOTION_DIVERGED);
  assert_non_null(r.why);
  assert_non_null(strstr(r.why, "v_bound"));
  assert_true(r.t_final > 0.0 && r.t_final < 500.0 * r.T);
  assert_true(r.validity.transient_why & HD_OUTSIDE_DAMPER);
  for (int i = 0; i < 4; ++i)
    assert_true(isfinite(r.x_final[i]));
  /* 15 mm at 70 km/h: a bounded motion whose tire is in tension (z > 0, lift-off off)
   * for about a fifth of each period: by default a verdict, flagged outside the
   * physical range; asked to stop there, motion "outside" in the record window */
  model(&m, 70.0, 15.0, HD_XR_IMPULSE);
  assert_int_equal(hd_classify_run(w, &m, NULL, &r), HD_OK);
  print_message("15 mm, 70 km/h: %s, valid %d (%s, %.3f of the record, from %.3f s)\n",
                hd_motion_name(r.motion), r.validity.valid, hd_outside_name(r.validity.why),
                r.validity.fraction, r.validity.t_first);
  assert_true(r.motion != HD_MOTION_DIVERGED && r.motion != HD_MOTION_OUTSIDE);
  assert_int_equal(r.validity.valid, 0);
  assert_int_equal(r.validity.why, HD_OUTSIDE_TIRE);
  assert_true(r.validity.fraction > 0.05 && r.validity.fraction < 0.5);
  const double t_rec = (double)(o.transient - o.tangent_transient) * r.T;
  assert_true(r.validity.t_first >= t_rec && r.validity.t_first < t_rec + 2.0 * r.T);
  m.veh.p.stop_outside = 1;
  hd_classify_result ro;
  assert_int_equal(hd_classify_run(w, &m, NULL, &ro), HD_OK);
  assert_int_equal(ro.motion, HD_MOTION_OUTSIDE);
  assert_string_equal(hd_motion_name(ro.motion), "outside");
  assert_non_null(ro.why);
  assert_string_equal(ro.why, "tire_tension");
  assert_true(ro.t_final <= r.validity.t_first + 1e-9 && ro.t_final >= t_rec);
  assert_true(hd_vehicle_state_bounded(&m.veh, ro.x_final, 0.015, NULL));
  /* 140 km/h: 500 periods are only 12.9 s, the transient (lambda1 = -1.2 1/s) is not
   * below the 1e-9 m tolerance yet */
  model(&m, 140.0, 5.0, HD_XR_IMPULSE);
  assert_int_equal(hd_classify_run(w, &m, NULL, &r), HD_OK);
  print_message("140 km/h, transient 500: %s (%s)\n", hd_motion_name(r.motion), r.ev.reason);
  assert_int_equal(r.motion, HD_MOTION_UNSETTLED);
  hd_classify_free(w);
  /* --transient auto: extended until settled */
  o.transient_auto = 1;
  w = hd_classify_alloc(&cfg, &o, NULL, 0);
  assert_non_null(w);
  assert_int_equal(hd_classify_run(w, &m, NULL, &r), HD_OK);
  print_message("140 km/h, transient auto: %s period %d after %ld periods\n",
                hd_motion_name(r.motion), r.period, r.ev.transient_used);
  assert_int_equal(r.motion, HD_MOTION_PERIODIC);
  assert_int_equal(r.period, 1);
  assert_true(r.ev.transient_used > 500);
  /* the settling API alone */
  double x0[4], x1[4];
  hd_model_initial_state(&m, x0);
  long used = 0;
  int settled = 0;
  const char *why = "x";
  assert_int_equal(hd_classify_settle(w, &m, x0, x1, &used, &settled, &why), HD_OK);
  assert_int_equal(settled, 1);
  assert_true(used > 500);
  assert_null(why);
  hd_classify_free(w);
}

static void test_rk4_convergence_check(void **state) {
  (void)state;
  /* fixed-step rk4: the convergence check doubles the steps per period */
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  cfg.method = hd_step_rk4;
  cfg.steps_per_period = 400;
  hd_solver_config fine;
  hd_solver_config_refined(&cfg, &fine);
  assert_int_equal(fine.steps_per_period, 800);
  hd_classify_opts o;
  hd_classify_opts_default(&o);
  o.transient = 300;
  o.record = 200;
  o.benettin = 0;
  hd_model m;
  model(&m, 58.6, 5.0, HD_XR_IMPULSE);
  hd_classify_result r;
  assert_int_equal(hd_classify_model(&m, &cfg, &o, NULL, 1, &r), HD_OK);
  print_message("rk4 58.6 km/h: %s period %d lambda1 %.4f converged %d\n", hd_motion_name(r.motion),
                r.period, r.ev.lambda1, r.converged);
  assert_int_equal(r.motion, HD_MOTION_PERIODIC);
  assert_int_equal(r.converged, 1);
  assert_true(isnan(r.ev.lambda1_benettin));
  assert_int_equal(r.ev.lambda_agree, -1);
  /* adaptive: rtol and atol / 100 */
  hd_solver_config_default(&cfg);
  hd_solver_config_refined(&cfg, &fine);
  assert_true(fine.rtol == cfg.rtol / 100.0 && fine.atol == cfg.atol / 100.0);
}

/* hd_classify_batch (the batched engine's classification) against hd_classify_run (dop853,
 * rtol 1e-10) point by point: the same verdict at the paper's speeds (periodic 1, lambda1
 * to 1e-5 1/s: same rule, another integrator), at H = 12 mm (diverged) and from the initial
 * condition with no transient (unsettled: the window still contracts); the convergence
 * check (twice the steps) agrees; lanes with tire lift-off are handed back (HD_EINVAL,
 * no lambda_1 there); results bit-identical for 1 and 2 threads and alone or together. */
static void test_batched_classification(void **state) {
  (void)state;
  enum { N = 6 };
  hd_model ms[N];
  model(&ms[0], 50.6, 5.0, HD_XR_IMPULSE);
  model(&ms[1], 58.6, 5.0, HD_XR_IMPULSE);
  model(&ms[2], 66.98, 5.0, HD_XR_IMPULSE);
  model(&ms[3], 50.6, 12.0, HD_XR_IMPULSE);
  model(&ms[4], 40.0, 8.0, HD_XR_IGNORE);
  liftoff_model(&ms[5], 30.0, 90.0);
  hd_batch_config bc;
  hd_batch_config_default(&bc);
  bc.threads = 2;
  hd_classify_opts o;
  hd_classify_opts_default(&o);
  o.record = 300;
  hd_classify_result rb[N], r1[N];
  assert_int_equal(hd_classify_batch(&bc, &o, 1, N, ms, NULL, rb), HD_OK);
  bc.threads = 1;
  for (int i = 0; i < N; ++i)
    assert_int_equal(hd_classify_batch(&bc, &o, 1, 1, &ms[i], NULL, &r1[i]), HD_OK);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_classify_workspace *w = hd_classify_alloc(&cfg, &o, NULL, 0);
  assert_non_null(w);
  for (int i = 0; i < 5; ++i) {
    hd_classify_result rs;
    assert_int_equal(hd_classify_run(w, &ms[i], NULL, &rs), HD_OK);
    assert_int_equal(rb[i].status, HD_OK);
    print_message("lane %d: batched %s %d lambda1 %.7f (unc %.2g) converged %d; scalar %s %d "
                  "lambda1 %.7f\n",
                  i, hd_motion_name(rb[i].motion), rb[i].period, rb[i].ev.lambda1,
                  rb[i].ev.lambda1_unc, rb[i].converged, hd_motion_name(rs.motion), rs.period,
                  rs.ev.lambda1);
    assert_int_equal(rb[i].motion, rs.motion);
    assert_int_equal(rb[i].period, rs.period);
    if (rs.motion == HD_MOTION_PERIODIC) {
      assert_true(fabs(rb[i].ev.lambda1 - rs.ev.lambda1) <= 1e-5);
      assert_int_equal(rb[i].converged, 1);
      assert_true(isnan(rb[i].ev.k01)); /* not needed by the verdict */
      assert_true(isnan(rb[i].ev.lambda1_benettin));
    }
    /* alone or with others, 1 or 2 threads: the same bits */
    assert_memory_equal(&rb[i].ev.lambda1, &r1[i].ev.lambda1, sizeof(double));
    assert_memory_equal(rb[i].x_final, r1[i].x_final, sizeof rb[i].x_final);
    assert_int_equal(rb[i].motion, r1[i].motion);
  }
  /* the physical range on both engines: 15 mm at 70 km/h puts the tire in tension for
   * about a fifth of each period (the scalar engine checks five points per step, the
   * batched one each step's end and the tire's cubic inside it); the paper's points
   * above stay inside */
  {
    hd_model mt;
    model(&mt, 70.0, 15.0, HD_XR_IMPULSE);
    hd_classify_result rt, rst;
    assert_int_equal(hd_classify_batch(&bc, &o, 0, 1, &mt, NULL, &rt), HD_OK);
    assert_int_equal(hd_classify_run(w, &mt, NULL, &rst), HD_OK);
    print_message("15 mm, 70 km/h: valid %d/%d, fraction batched %.4f, scalar %.4f\n",
                  rt.validity.valid, rst.validity.valid, rt.validity.fraction,
                  rst.validity.fraction);
    assert_int_equal(rt.validity.valid, 0);
    assert_int_equal(rst.validity.valid, 0);
    assert_int_equal(rt.validity.why, HD_OUTSIDE_TIRE);
    assert_int_equal(rst.validity.why, HD_OUTSIDE_TIRE);
    assert_true(fabs(rt.validity.fraction - rst.validity.fraction) < 0.2 * rst.validity.fraction);
    for (int i = 0; i < 5; ++i)
      assert_int_equal(rb[i].validity.valid, 1);
  }
  assert_int_equal(rb[5].status, HD_EINVAL); /* lift-off: the scalar classification's */
  /* no transient: still contracting toward the orbit */
  o.transient = 0;
  o.tangent_transient = 0;
  o.record = 60;
  hd_classify_result ru, rus;
  assert_int_equal(hd_classify_batch(&bc, &o, 0, 1, &ms[1], NULL, &ru), HD_OK);
  hd_classify_free(w);
  w = hd_classify_alloc(&cfg, &o, NULL, 0);
  assert_non_null(w);
  assert_int_equal(hd_classify_run(w, &ms[1], NULL, &rus), HD_OK);
  print_message("no transient: batched %s, scalar %s\n", hd_motion_name(ru.motion),
                hd_motion_name(rus.motion));
  assert_int_equal(ru.motion, HD_MOTION_UNSETTLED);
  assert_int_equal(rus.motion, HD_MOTION_UNSETTLED);
  hd_classify_free(w);
  /* refused: --transient auto, bad options */
  o.transient_auto = 1;
  assert_int_equal(hd_classify_batch(&bc, &o, 0, 1, &ms[1], NULL, &ru), HD_EINVAL);
  o.transient_auto = 0;
  o.record = 5;
  assert_int_equal(hd_classify_batch(&bc, &o, 0, 1, &ms[1], NULL, &ru), HD_EINVAL);
}

static void test_names_and_errors(void **state) {
  (void)state;
  /* the spellings of docs/cli.md §9, in the enum's order, and back */
  const char *names[] = {"periodic", "quasiperiodic", "chaotic", "unsettled",
                         "diverged", "outside",       "unknown", "invalid"};
  assert_int_equal(HD_MOTION_COUNT, 8);
  for (int i = 0; i < HD_MOTION_COUNT; ++i) {
    assert_string_equal(hd_motion_name((hd_motion)i), names[i]);
    hd_motion mm;
    assert_int_equal(hd_motion_from_name(names[i], &mm), HD_OK);
    assert_int_equal((int)mm, i);
  }
  assert_string_equal(hd_motion_name((hd_motion)HD_MOTION_COUNT), "?");
  assert_string_equal(hd_motion_name((hd_motion)-1), "?");
  hd_motion mm;
  assert_int_equal(hd_motion_from_name("chaos", &mm), HD_EINVAL);
  assert_int_equal(hd_motion_from_name(NULL, &mm), HD_EINVAL);

  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_classify_opts o;
  char err[300];
  hd_classify_opts_default(&o);
  o.record = 10;
  assert_null(hd_classify_alloc(&cfg, &o, err, sizeof err));
  assert_non_null(strstr(err, "record"));
  hd_classify_opts_default(&o);
  o.theta = 1.0;
  assert_null(hd_classify_alloc(&cfg, &o, err, sizeof err));
  hd_classify_opts_default(&o);
  o.k_regular = 0.8; /* above k_chaos */
  assert_null(hd_classify_alloc(&cfg, &o, err, sizeof err));
  hd_classify_opts_default(&o);
  o.tol_floor = 0.0;
  assert_null(hd_classify_alloc(&cfg, &o, err, sizeof err));
  hd_classify_opts_default(&o);
  o.transient_cap = 10; /* below the transient */
  assert_null(hd_classify_alloc(&cfg, &o, err, sizeof err));
  assert_null(hd_classify_alloc(NULL, NULL, err, sizeof err));
  hd_solver_config bad = cfg;
  bad.rtol = -1.0;
  assert_null(hd_classify_alloc(&bad, NULL, err, sizeof err));
  hd_classify_free(NULL);

  hd_classify_workspace *w = hd_classify_alloc(&cfg, NULL, NULL, 0);
  assert_non_null(w);
  hd_classify_result r;
  assert_int_equal(hd_classify_run(w, NULL, NULL, &r), HD_EINVAL);
  assert_int_equal(r.status, HD_EINVAL);
  assert_int_equal(hd_classify_run(w, NULL, NULL, NULL), HD_EINVAL);
  hd_model m;
  model(&m, 50.0, 5.0, HD_XR_IMPULSE);
  double x0[4], x1[4];
  long used;
  int settled;
  assert_int_equal(hd_classify_settle(w, &m, NULL, x1, &used, &settled, NULL), HD_EINVAL);
  hd_model_initial_state(&m, x0);
  assert_int_equal(hd_classify_settle(w, &m, x0, x1, NULL, &settled, NULL), HD_EINVAL);
  hd_classify_free(w);
  assert_int_equal(hd_classify_model(&m, &bad, NULL, NULL, 0, &r), HD_EINVAL);

  /* the model Lyapunov functions */
  hd_lyap_workspace *lw = hd_lyap_alloc(&cfg, 4, 1, NULL, 0);
  hd_lyap_workspace *l3 = hd_lyap_alloc(&cfg, 3, 1, NULL, 0);
  hd_lyap_opts lo;
  hd_lyap_opts_default(&lo);
  hd_lyap_result lr;
  assert_int_equal(hd_lyapunov_model(l3, &m, x0, 10, 0.0, &lo, &lr), HD_EINVAL); /* n != 4 */
  assert_int_equal(hd_lyapunov_model(lw, &m, x0, -1, 0.0, &lo, &lr), HD_EINVAL);
  assert_int_equal(hd_benettin_model(lw, &m, x0, 10, 1.5, &lo, &lr), HD_EINVAL);
  assert_int_equal(hd_lyapunov_model(lw, NULL, x0, 10, 0.0, &lo, &lr), HD_EINVAL);
  /* divergence during the transient is reported with the model's reason */
  model(&m, 50.0, 30.0, HD_XR_IMPULSE);
  hd_model_initial_state(&m, x0);
  assert_int_equal(hd_lyapunov_model(lw, &m, x0, 500, 0.0, &lo, &lr), HD_EDIVERGED);
  assert_non_null(lr.why);
  hd_lyap_free(lw);
  hd_lyap_free(l3);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_variational_vs_benettin),
      cmocka_unit_test(test_spectrum_liouville),
      cmocka_unit_test(test_small_excitation_linear_limit),
      cmocka_unit_test(test_paper_speeds),
      cmocka_unit_test(test_liftoff_cascade_and_chaos),
      cmocka_unit_test(test_diverged_unsettled_auto),
      cmocka_unit_test(test_rk4_convergence_check),
      cmocka_unit_test(test_names_and_errors),
      cmocka_unit_test(test_batched_classification),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
