/*
 * test_paper_claims.c - the rules by which `humpdyn paper` judges the source paper's
 * claims (cli/paper/paper_claims.c).
 *
 * Every input here is SYNTHETIC: counts, verdicts and means made up to sit on either
 * side of a rule (often exactly on its threshold), not results of the model. Each claim
 * gets one input that confirms it, one that refutes it and, where the rule has a third
 * state, one that makes it depend on the reading the paper leaves open. The expected
 * verdicts follow from the rules as the paper's wording is read (below); the expected
 * texts from the printf formats of the report (the "humpdyn computes" column).
 *
 *   C1  Fig. 3 regions: B (54.6-63.8 km/h) at least half chaotic, A (40-54.6) and
 *       C (63.8-70) at least 80 % periodic, none empty.
 *   C2  50.60 km/h period-1; C3 58.60 km/h chaotic; C4 66.98 km/h period-8: confirmed
 *       when the verdict holds for both road-rate treatments (impulse, ignore), "depends"
 *       when for one only, else not confirmed.
 *   C5  at least one chaotic point in 50-70 km/h, both road-rate treatments (one only:
 *       depends).
 *   C6a S = 650 mm: every point in 50-70 km/h periodic (window not empty).
 *   C6b S = 650 mm: at least one chaotic point in 70-80 km/h.
 *   C7  duty 42.4 %: every point in 50-70 km/h periodic, both readings (one: depends).
 *   C8  mean PSP spread of each adjustment strictly below the original's, and the
 *       original's above 1e-9 m.
 *   C9  mean a_rms ratio to the original <= 0.708 (3 dB): S = 650 mm and both duty
 *       readings: confirmed; S = 650 mm and one reading: depends; else not confirmed.
 *   C10 every configuration: slope of a_rms over 70-80 km/h > 0 and >= 2 x the slope
 *       over 50-70 km/h.
 *   C11 original has chaotic points in 50-70 km/h; no adjustment has any.
 *
 * Also: the table holds the twelve rows in the report's order and routes each claim's
 * own evidence to its judge (breaking one claim's evidence changes that verdict only).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

/* The judges are CLI code (cli/), not part of the libraries the tests link: compile
 * them into this test directly. */
#include "../cli/paper/paper_claims.c"

static paper_counts cnt(int total, int periodic, int p1, int maxper, int chaotic, int quasi,
                        int unsettled, int diverged) {
  paper_counts c;
  memset(&c, 0, sizeof c);
  c.total = total;
  c.periodic = periodic;
  c.p1 = p1;
  c.maxper = maxper;
  c.chaotic = chaotic;
  c.quasi = quasi;
  c.unsettled = unsettled;
  c.diverged = diverged;
  return c;
}

/* n points, all periodic of period 1 */
static paper_counts periodic_only(int n) { return cnt(n, n, n, 1, 0, 0, 0, 0); }

static paper_motion mot(hd_motion m, int period) {
  paper_motion x = {m, period, -0.5, -0.25, 0.125, 1, 1};
  return x;
}

static void assert_contains(const char *s, const char *part) {
  if (!strstr(s, part)) fail_msg("\"%s\" does not contain \"%s\"", s, part);
}

/* ---- texts and verdict names ------------------------------------------------------------ */

static void test_texts(void **state) {
  (void)state;
  assert_string_equal(paper_verdict_text(PAPER_CONFIRMED), "confirmed");
  assert_string_equal(paper_verdict_text(PAPER_NOT_CONFIRMED), "not confirmed");
  assert_string_equal(paper_verdict_text(PAPER_DEPENDS),
                      "depends on a choice the paper does not state");
  char buf[256];
  paper_counts c = cnt(9, 5, 3, 4, 2, 1, 1, 0);
  paper_counts_text(&c, buf, sizeof buf);
  assert_string_equal(buf, "9 points: 5 periodic (3 period-1, longest period 4), 2 chaotic, 1 "
                           "quasi-periodic, 1 unsettled, 0 diverged, 0 outside the model");
  paper_region rg[2] = {{40, 54.125, "periodic", 1}, {54.125, 70, "chaotic", 0}};
  paper_region_text(rg, 2, buf, sizeof buf);
  assert_string_equal(buf, "40.00-54.12 km/h period-1; 54.12-70.00 km/h chaotic");
  paper_region_text(rg, 0, buf, sizeof buf);
  assert_string_equal(buf, "");
  paper_motion m = mot(HD_MOTION_PERIODIC, 8);
  assert_string_equal(paper_motion_text(&m, buf, sizeof buf), "period-8");
  m = mot(HD_MOTION_QUASIPERIODIC, 0);
  assert_string_equal(paper_motion_text(&m, buf, sizeof buf), "quasiperiodic");
  assert_string_equal(paper_speed_statement(2), "period-N motion with N = 8");
  assert_string_equal(paper_speed_statement(3), "");
}

/* ---- C1 ----------------------------------------------------------------------------------- */

static paper_c1_in c1_confirming(void) {
  static const paper_region rg[3] = {
      {40, 54.5, "periodic", 1}, {54.5, 63.75, "chaotic", 0}, {63.75, 70, "periodic", 1}};
  paper_c1_in in;
  memset(&in, 0, sizeof in);
  in.a = cnt(10, 8, 8, 1, 2, 0, 0, 0); /* 80 % periodic: on the threshold */
  in.b = cnt(10, 5, 5, 1, 5, 0, 0, 0); /* half chaotic: on the threshold */
  in.c = cnt(5, 4, 3, 2, 0, 1, 0, 0);  /* 80 % periodic */
  in.regions = rg;
  in.nregions = 3;
  return in;
}

static void test_c1(void **state) {
  (void)state;
  paper_claim c;
  paper_c1_in in = c1_confirming();
  paper_judge_c1(&in, &c);
  assert_string_equal(c.id, "C1 (Fig. 3)");
  assert_contains(c.paper, "B 54.6-63.8 (chaotic)");
  assert_int_equal(c.verdict, PAPER_CONFIRMED);
  assert_contains(c.computed, "A: 10 points: 8 periodic (8 period-1, longest period 1), 2 "
                              "chaotic");
  assert_contains(c.computed, ". B: 10 points: 5 periodic");
  assert_contains(c.computed, ". C: 5 points: 4 periodic (3 period-1, longest period 2)");
  assert_contains(c.computed, "Regions found: 40.00-54.50 km/h period-1; 54.50-63.75 km/h "
                              "chaotic; 63.75-70.00 km/h period-1.");

  in.b = cnt(10, 6, 6, 1, 4, 0, 0, 0); /* B: 4 of 10 chaotic, under half */
  paper_judge_c1(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);

  in = c1_confirming();
  in.a = cnt(10, 7, 7, 1, 3, 0, 0, 0); /* A: 70 % periodic */
  paper_judge_c1(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);

  in = c1_confirming();
  in.c = cnt(5, 3, 3, 1, 2, 0, 0, 0); /* C: 60 % periodic */
  paper_judge_c1(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);

  in = c1_confirming();
  in.b = cnt(0, 0, 0, 0, 0, 0, 0, 0); /* an empty region proves nothing */
  paper_judge_c1(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
}

/* ---- C2-C4 ---------------------------------------------------------------------------------- */

static paper_speed_in speed(double kmh, paper_motion a, paper_motion b) {
  paper_speed_in in = {kmh, a, b};
  return in;
}

static void test_c2(void **state) {
  (void)state;
  paper_claim c;
  paper_motion ign = mot(HD_MOTION_PERIODIC, 1);
  ign.lambda1 = -1.5;
  ign.converged = -1; /* not checked: reported as false */
  paper_speed_in in = speed(50.6, mot(HD_MOTION_PERIODIC, 1), ign);
  paper_judge_c2(&in, &c);
  assert_string_equal(c.id, "C2 (Fig. 4)");
  assert_string_equal(c.paper, "period-1 motion");
  assert_int_equal(c.verdict, PAPER_CONFIRMED);
  assert_string_equal(c.computed,
                      "50.60 km/h, impulse: period-1, lambda1 = -0.5 1/s (Benettin -0.25), K = "
                      "0.125, converged = true; ignore: period-1, lambda1 = -1.5 1/s, converged "
                      "= false");

  in = speed(50.6, mot(HD_MOTION_PERIODIC, 1), mot(HD_MOTION_PERIODIC, 2));
  paper_judge_c2(&in, &c);
  assert_int_equal(c.verdict, PAPER_DEPENDS);
  assert_contains(c.computed, "ignore: period-2");

  in = speed(50.6, mot(HD_MOTION_PERIODIC, 3), mot(HD_MOTION_CHAOTIC, 0));
  paper_judge_c2(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);

  /* period-1 on both readings, but outside the model's physical range on both: nothing
   * confirmed, and the text says why */
  paper_motion o1 = mot(HD_MOTION_PERIODIC, 1);
  o1.valid = 0;
  in = speed(50.6, o1, o1);
  paper_judge_c2(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
  assert_contains(c.computed, "period-1 (outside the model's physical range)");

  /* the period field alone does not make a motion period-1 */
  in = speed(50.6, mot(HD_MOTION_UNSETTLED, 1), mot(HD_MOTION_UNSETTLED, 1));
  paper_judge_c2(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
  assert_contains(c.computed, "impulse: unsettled");
}

static void test_c3(void **state) {
  (void)state;
  paper_claim c;
  paper_speed_in in = speed(58.6, mot(HD_MOTION_CHAOTIC, 0), mot(HD_MOTION_CHAOTIC, 0));
  paper_judge_c3(&in, &c);
  assert_string_equal(c.id, "C3 (Fig. 5)");
  assert_string_equal(c.paper, "chaotic motion");
  assert_int_equal(c.verdict, PAPER_CONFIRMED);
  assert_contains(c.computed, "58.60 km/h, impulse: chaotic,");
  assert_contains(c.computed, "; ignore: chaotic,");

  in = speed(58.6, mot(HD_MOTION_CHAOTIC, 0), mot(HD_MOTION_UNSETTLED, 0));
  paper_judge_c3(&in, &c);
  assert_int_equal(c.verdict, PAPER_DEPENDS);

  in = speed(58.6, mot(HD_MOTION_PERIODIC, 1), mot(HD_MOTION_QUASIPERIODIC, 0));
  paper_judge_c3(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
  assert_contains(c.computed, "impulse: period-1,");
  assert_contains(c.computed, "ignore: quasiperiodic,");
}

static void test_c4(void **state) {
  (void)state;
  paper_claim c;
  paper_speed_in in = speed(66.98, mot(HD_MOTION_PERIODIC, 8), mot(HD_MOTION_PERIODIC, 8));
  paper_judge_c4(&in, &c);
  assert_string_equal(c.id, "C4 (Fig. 6)");
  assert_string_equal(c.paper, "period-N motion with N = 8");
  assert_int_equal(c.verdict, PAPER_CONFIRMED);
  assert_contains(c.computed, "66.98 km/h, impulse: period-8,");

  in = speed(66.98, mot(HD_MOTION_PERIODIC, 4), mot(HD_MOTION_PERIODIC, 8));
  paper_judge_c4(&in, &c);
  assert_int_equal(c.verdict, PAPER_DEPENDS);

  in = speed(66.98, mot(HD_MOTION_PERIODIC, 1), mot(HD_MOTION_PERIODIC, 4));
  paper_judge_c4(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
}

/* ---- C5-C7 --------------------------------------------------------------------------------- */

static void test_c5(void **state) {
  (void)state;
  paper_claim c;
  paper_c5_in in = {cnt(21, 18, 18, 1, 3, 0, 0, 0), cnt(21, 20, 20, 1, 1, 0, 0, 0)};
  paper_judge_c5(&in, &c);
  assert_string_equal(c.id, "C5 (Fig. 3)");
  assert_int_equal(c.verdict, PAPER_CONFIRMED);
  assert_contains(c.computed, "impulse: 21 points: 18 periodic");
  assert_contains(c.computed, "; ignore: 21 points: 20 periodic (20 period-1, longest period "
                              "1), 1 chaotic");

  in.ignore = periodic_only(21);
  paper_judge_c5(&in, &c);
  assert_int_equal(c.verdict, PAPER_DEPENDS);

  in.impulse = cnt(21, 19, 19, 1, 0, 2, 0, 0); /* quasi-periodic is not chaos */
  paper_judge_c5(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
}

static void test_c6a(void **state) {
  (void)state;
  static const paper_region rg[2] = {{50, 62.5, "periodic", 1}, {62.5, 80, "periodic", 2}};
  paper_claim c;
  paper_c6a_in in = {cnt(21, 21, 15, 2, 0, 0, 0, 0), rg, 2};
  paper_judge_c6a(&in, &c);
  assert_string_equal(c.id, "C6a (Fig. 7)");
  assert_int_equal(c.verdict, PAPER_CONFIRMED);
  assert_string_equal(c.computed, "50-70 km/h: 21 points: 21 periodic (15 period-1, longest "
                                  "period 2), 0 chaotic, 0 quasi-periodic, 0 unsettled, 0 "
                                  "diverged, 0 outside the model. Regions: 50.00-62.50 km/h period-1; 62.50-80.00 "
                                  "km/h period-2.");

  in.window = cnt(21, 20, 15, 2, 0, 0, 1, 0); /* one unsettled point */
  paper_judge_c6a(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);

  in.window = cnt(0, 0, 0, 0, 0, 0, 0, 0); /* nothing in the window */
  paper_judge_c6a(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);

  /* one periodic point whose motion left the physical range is in no class: the rest
   * periodic does not confirm the claim */
  in.window = cnt(21, 20, 15, 2, 0, 0, 0, 0);
  in.window.outside = 1;
  paper_judge_c6a(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
  assert_contains(c.computed, "1 outside the model");
}

static void test_c6b(void **state) {
  (void)state;
  paper_claim c;
  paper_c6b_in in = {cnt(11, 10, 10, 1, 1, 0, 0, 0)};
  paper_judge_c6b(&in, &c);
  assert_string_equal(c.id, "C6b (Fig. 7)");
  assert_int_equal(c.verdict, PAPER_CONFIRMED);
  assert_string_equal(c.computed, "70-80 km/h: 11 points: 10 periodic (10 period-1, longest "
                                  "period 1), 1 chaotic, 0 quasi-periodic, 0 unsettled, 0 "
                                  "diverged, 0 outside the model.");
  in.above = periodic_only(11);
  paper_judge_c6b(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
}

static void test_c7(void **state) {
  (void)state;
  paper_claim c;
  paper_c7_in in = {periodic_only(21), cnt(21, 21, 19, 3, 0, 0, 0, 0)};
  paper_judge_c7(&in, &c);
  assert_string_equal(c.id, "C7 (Fig. 8)");
  assert_int_equal(c.verdict, PAPER_CONFIRMED);
  assert_contains(c.computed, "S kept (S0 = 679.2 mm): 21 points: 21 periodic (21 period-1");
  assert_contains(c.computed, ". L kept (S = 424 mm): 21 points: 21 periodic (19 period-1, "
                              "longest period 3)");

  in.keep_period = cnt(21, 20, 19, 3, 1, 0, 0, 0);
  paper_judge_c7(&in, &c);
  assert_int_equal(c.verdict, PAPER_DEPENDS);

  in.keep_width = cnt(21, 20, 20, 1, 0, 0, 0, 1); /* one diverged point */
  paper_judge_c7(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
}

/* ---- C8-C10 -------------------------------------------------------------------------------- */

static void test_c8(void **state) {
  (void)state;
  paper_claim c;
  paper_four s = {1e-3, 5e-4, 0.0, 9.99e-4};
  paper_judge_c8(&s, &c);
  assert_string_equal(c.id, "C8 (Fig. 9)");
  assert_int_equal(c.verdict, PAPER_CONFIRMED);
  assert_contains(c.computed, "original 0.001 m, S = 650 mm 0.0005 m, phi S kept 0 m, phi L "
                              "kept 0.000999 m");

  s.keep_period = 1e-3; /* equal is not "more stable" */
  paper_judge_c8(&s, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);

  paper_four flat = {1e-10, 0.0, 0.0, 0.0}; /* the original is already round-off flat */
  paper_judge_c8(&flat, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
}

static void test_c9(void **state) {
  (void)state;
  paper_claim c;
  paper_four v = {1.0, 0.5, 0.25, 0.708}; /* 0.708: on the 3 dB threshold */
  paper_judge_c9(&v, &c);
  assert_string_equal(c.id, "C9 (Fig. 10)");
  assert_int_equal(c.verdict, PAPER_CONFIRMED);
  assert_contains(c.computed, "original 1, S = 650 mm 0.5 (ratio 0.500), phi S kept 0.25 "
                              "(0.250), phi L kept 0.708 (0.708) m/s^2");

  v.keep_period = 0.75; /* S = 650 mm and the S-kept reading only */
  paper_judge_c9(&v, &c);
  assert_int_equal(c.verdict, PAPER_DEPENDS);

  paper_four w = {2.0, 1.8, 1.0, 1.0}; /* S = 650 mm not lower by 3 dB */
  paper_judge_c9(&w, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);

  paper_four x = {2.0, 1.0, 1.9, 1.9}; /* neither duty reading lower */
  paper_judge_c9(&x, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
}

static paper_c10_in c10_confirming(void) {
  /* inside: (1.25 - 1) / 20 = 0.0125; above: (1.5 - 1.25) / 10 = 0.025 = 2 x inside,
   * exactly (the divisions differ by a power of two) */
  paper_c10_in in;
  for (int i = 0; i < 4; ++i) in.cfg[i] = (paper_arms3){1.0, 1.25, 1.5};
  in.cfg[2] = (paper_arms3){1.0, 1.0, 2.0}; /* flat inside, rising above */
  return in;
}

static void test_c10(void **state) {
  (void)state;
  paper_claim c;
  paper_c10_in in = c10_confirming();
  paper_judge_c10(&in, &c);
  assert_string_equal(c.id, "C10 (Fig. 10)");
  assert_int_equal(c.verdict, PAPER_CONFIRMED);
  assert_string_equal(c.computed,
                      "slope of a_rms (m/s^2 per km/h), rule: slope above >= 2 x slope inside "
                      "and > 0: original: inside 0.0125, above 0.025; S = 650 mm: inside 0.0125, "
                      "above 0.025; phi S kept: inside 0, above 0.1; phi L kept: inside 0.0125, "
                      "above 0.025");

  in.cfg[3] = (paper_arms3){1.0, 1.25, 1.4}; /* above 0.015 < 2 x 0.0125 */
  paper_judge_c10(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);

  in = c10_confirming();
  in.cfg[0] = (paper_arms3){2.0, 1.2, 1.1}; /* falling less steeply above: not an increase */
  paper_judge_c10(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
}

/* ---- C11 ----------------------------------------------------------------------------------- */

static void test_c11(void **state) {
  (void)state;
  paper_claim c;
  paper_c11_in in = {cnt(21, 17, 17, 1, 4, 0, 0, 0), periodic_only(21), periodic_only(21),
                     cnt(21, 20, 20, 1, 0, 1, 0, 0)};
  paper_judge_c11(&in, &c);
  assert_string_equal(c.id, "C11 (conclusion)");
  assert_int_equal(c.verdict, PAPER_CONFIRMED);
  assert_string_equal(c.computed,
                      "chaotic points in 50-70 km/h: original 4 of 21, S = 650 mm 0, phi S kept "
                      "0, phi L kept 0 (rule: original > 0 and every adjustment 0)");

  in.keep_width = cnt(21, 20, 20, 1, 1, 0, 0, 0);
  paper_judge_c11(&in, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);

  paper_c11_in none = {periodic_only(21), periodic_only(21), periodic_only(21),
                       periodic_only(21)}; /* nothing to suppress */
  paper_judge_c11(&none, &c);
  assert_int_equal(c.verdict, PAPER_NOT_CONFIRMED);
}

/* ---- the table ------------------------------------------------------------------------------ */

static paper_evidence all_confirming(void) {
  paper_evidence ev;
  memset(&ev, 0, sizeof ev);
  ev.c1 = c1_confirming();
  ev.speed[0] = speed(50.6, mot(HD_MOTION_PERIODIC, 1), mot(HD_MOTION_PERIODIC, 1));
  ev.speed[1] = speed(58.6, mot(HD_MOTION_CHAOTIC, 0), mot(HD_MOTION_CHAOTIC, 0));
  ev.speed[2] = speed(66.98, mot(HD_MOTION_PERIODIC, 8), mot(HD_MOTION_PERIODIC, 8));
  ev.c5.impulse = ev.c5.ignore = cnt(21, 20, 20, 1, 1, 0, 0, 0);
  ev.c6a.window = periodic_only(21);
  ev.c6b.above = cnt(11, 10, 10, 1, 1, 0, 0, 0);
  ev.c7.keep_width = ev.c7.keep_period = periodic_only(21);
  ev.c8 = (paper_four){1e-3, 1e-4, 1e-4, 1e-4};
  ev.c9 = (paper_four){1.0, 0.5, 0.5, 0.5};
  ev.c10 = c10_confirming();
  ev.c11.original = cnt(21, 20, 20, 1, 1, 0, 0, 0);
  ev.c11.wide = ev.c11.keep_width = ev.c11.keep_period = periodic_only(21);
  return ev;
}

/* break the evidence of table row i only */
static void refute(paper_evidence *ev, int i) {
  switch (i) {
  case 0: ev->c1.b.chaotic = 0; break;
  case 1: ev->speed[0].impulse.period = ev->speed[0].ignore.period = 2; break;
  case 2: ev->speed[1].impulse.motion = ev->speed[1].ignore.motion = HD_MOTION_PERIODIC; break;
  case 3: ev->speed[2].impulse.period = ev->speed[2].ignore.period = 1; break;
  case 4: ev->c5.impulse.chaotic = ev->c5.ignore.chaotic = 0; break;
  case 5: ev->c6a.window.periodic = 20; break;
  case 6: ev->c6b.above.chaotic = 0; break;
  case 7: ev->c7.keep_width.periodic = ev->c7.keep_period.periodic = 20; break;
  case 8: ev->c8.wide = 2e-3; break;
  case 9: ev->c9.wide = 0.9; break;
  case 10: ev->c10.cfg[1].a80 = 1.25; break;
  case 11: ev->c11.original.chaotic = 0; break;
  default: fail();
  }
}

static void test_table(void **state) {
  (void)state;
  static const char *const ids[] = {"C1 (Fig. 3)",  "C2 (Fig. 4)",   "C3 (Fig. 5)",
                                    "C4 (Fig. 6)",  "C5 (Fig. 3)",   "C6a (Fig. 7)",
                                    "C6b (Fig. 7)", "C7 (Fig. 8)",   "C8 (Fig. 9)",
                                    "C9 (Fig. 10)", "C10 (Fig. 10)", "C11 (conclusion)"};
  paper_claim cl[20];
  assert_int_equal(paper_njudges, 12);
  paper_evidence ev = all_confirming();
  assert_int_equal(paper_judge_all(&ev, cl, 20), 12);
  for (int i = 0; i < 12; ++i) {
    assert_string_equal(cl[i].id, ids[i]);
    assert_int_equal(cl[i].verdict, PAPER_CONFIRMED);
  }
  for (int i = 0; i < 12; ++i) {
    paper_evidence e = all_confirming();
    refute(&e, i);
    assert_int_equal(paper_judge_all(&e, cl, 20), 12);
    for (int j = 0; j < 12; ++j)
      if (cl[j].verdict != (j == i ? PAPER_NOT_CONFIRMED : PAPER_CONFIRMED))
        fail_msg("refuting row %d: row %d (%s) says %s", i, j, cl[j].id,
                 paper_verdict_text(cl[j].verdict));
  }
  /* a short output array: the first rows only */
  assert_int_equal(paper_judge_all(&ev, cl, 3), 3);
  assert_string_equal(cl[2].id, "C3 (Fig. 5)");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_texts), cmocka_unit_test(test_c1),  cmocka_unit_test(test_c2),
      cmocka_unit_test(test_c3),    cmocka_unit_test(test_c4),  cmocka_unit_test(test_c5),
      cmocka_unit_test(test_c6a),   cmocka_unit_test(test_c6b), cmocka_unit_test(test_c7),
      cmocka_unit_test(test_c8),    cmocka_unit_test(test_c9),  cmocka_unit_test(test_c10),
      cmocka_unit_test(test_c11),   cmocka_unit_test(test_table),
  };
  return cmocka_run_group_tests(tests, 0, 0);
}
