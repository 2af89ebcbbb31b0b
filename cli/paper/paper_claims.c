/*
 * paper_claims.c - the rules by which `humpdyn paper` judges the source paper's claims.
 *
 * One pure judge per claim; each states its rule in a comment and, where the rule is
 * not evident from the numbers, in the "humpdyn computes" text of the report. The rules
 * are fixed beforehand from the paper's wording; none is tuned to agree with the paper.
 */
#include "paper_claims.h"

#include <stdio.h>
#include <string.h>

const char *paper_verdict_text(paper_verdict v) {
  switch (v) {
  case PAPER_CONFIRMED: return "confirmed";
  case PAPER_NOT_CONFIRMED: return "not confirmed";
  case PAPER_DEPENDS: return "depends on a choice the paper does not state";
  }
  return "not confirmed";
}

/* both road-rate treatments (or both duty readings) agree: yes; they differ: it depends */
static paper_verdict both(int ya, int yb) {
  return ya && yb ? PAPER_CONFIRMED : (ya != yb ? PAPER_DEPENDS : PAPER_NOT_CONFIRMED);
}

static void set(paper_claim *out, const char *id, const char *paper) {
  out->id = id;
  out->paper = paper;
  out->computed[0] = 0;
}

/* ---- text helpers ----------------------------------------------------------------------- */

void paper_counts_text(const paper_counts *c, char *buf, size_t len) {
  snprintf(buf, len,
           "%d points: %d periodic (%d period-1, longest period %d), %d chaotic, %d "
           "quasi-periodic, %d unsettled, %d diverged, %d outside the model",
           c->total, c->periodic, c->p1, c->maxper, c->chaotic, c->quasi, c->unsettled,
           c->diverged, c->outside);
}

void paper_region_text(const paper_region *r, int n, char *buf, size_t len) {
  size_t used = 0;
  buf[0] = 0;
  for (int i = 0; i < n && used + 80 < len; ++i) {
    char cls[48];
    if (strcmp(r[i].motion, "periodic") == 0) snprintf(cls, sizeof cls, "period-%d", r[i].period);
    else snprintf(cls, sizeof cls, "%s", r[i].motion);
    used += (size_t)snprintf(buf + used, len - used, "%s%.2f-%.2f km/h %s", i ? "; " : "",
                             r[i].from, r[i].to, cls);
  }
}

const char *paper_motion_text(const paper_motion *m, char *buf, size_t len) {
  const char *out = m->valid ? "" : " (outside the model's physical range)";
  if (m->motion == HD_MOTION_PERIODIC) snprintf(buf, len, "period-%d%s", m->period, out);
  else snprintf(buf, len, "%s%s", hd_motion_name(m->motion), out);
  return buf;
}

/* every point of the window periodic (and the window not empty) */
static int all_periodic(const paper_counts *c) {
  return c->total > 0 && c->periodic == c->total;
}

/* ---- C1: the three regions of Fig. 3 ------------------------------------------------------ */

/* Rule: B mostly chaotic (at least half its points) and A, C mostly periodic (at least
 * 80 % of their points); every region must hold points. */
void paper_judge_c1(const paper_c1_in *in, paper_claim *out) {
  set(out, "C1 (Fig. 3)",
      "40-70 km/h splits into region A 40-54.6 (period-N, mainly period-1), B "
      "54.6-63.8 (chaotic), C 63.8-70 (period-N, mainly period-1)");
  char ta[256], tb[256], tc[256], rt[1024];
  paper_counts_text(&in->a, ta, sizeof ta);
  paper_counts_text(&in->b, tb, sizeof tb);
  paper_counts_text(&in->c, tc, sizeof tc);
  paper_region_text(in->regions, in->nregions, rt, sizeof rt);
  snprintf(out->computed, sizeof out->computed, "A: %s. B: %s. C: %s. Regions found: %s.", ta,
           tb, tc, rt);
  const paper_counts *A = &in->a, *B = &in->b, *C = &in->c;
  int ok = B->total && 2 * B->chaotic >= B->total && A->total &&
           5 * A->periodic >= 4 * A->total && C->total && 5 * C->periodic >= 4 * C->total;
  out->verdict = ok ? PAPER_CONFIRMED : PAPER_NOT_CONFIRMED;
}

/* ---- C2-C4: the motion at the speeds of Figs. 4-6 ---------------------------------------- */

static const char *const speed_statement[3] = {"period-1 motion", "chaotic motion",
                                               "period-N motion with N = 8"};

const char *paper_speed_statement(int i) {
  return i >= 0 && i < 3 ? speed_statement[i] : "";
}

static void speed_text(const paper_speed_in *in, paper_claim *out) {
  char ma[64], mb[64];
  const paper_motion *a = &in->impulse, *b = &in->ignore;
  snprintf(out->computed, sizeof out->computed,
           "%.2f km/h, impulse: %s, lambda1 = %.4g 1/s (Benettin %.4g), K = %.3g, converged = "
           "%s; ignore: %s, lambda1 = %.4g 1/s, converged = %s",
           in->kmh, paper_motion_text(a, ma, sizeof ma), a->lambda1, a->lambda1_benettin, a->k01,
           a->converged == 1 ? "true" : "false", paper_motion_text(b, mb, sizeof mb), b->lambda1,
           b->converged == 1 ? "true" : "false");
}

static int is_period(const paper_motion *m, int n) {
  return m->valid && m->motion == HD_MOTION_PERIODIC && m->period == n;
}

static int is_chaotic(const paper_motion *m) { return m->valid && m->motion == HD_MOTION_CHAOTIC; }

/* Rule (C2-C4): the classifier's verdict is the paper's for the impulse and the ignore
 * road rate: confirmed; for one of them only: it depends on the road-rate reading. */
void paper_judge_c2(const paper_speed_in *in, paper_claim *out) {
  set(out, "C2 (Fig. 4)", speed_statement[0]);
  speed_text(in, out);
  out->verdict = both(is_period(&in->impulse, 1), is_period(&in->ignore, 1));
}

void paper_judge_c3(const paper_speed_in *in, paper_claim *out) {
  set(out, "C3 (Fig. 5)", speed_statement[1]);
  speed_text(in, out);
  out->verdict = both(is_chaotic(&in->impulse), is_chaotic(&in->ignore));
}

void paper_judge_c4(const paper_speed_in *in, paper_claim *out) {
  set(out, "C4 (Fig. 6)", speed_statement[2]);
  speed_text(in, out);
  out->verdict = both(is_period(&in->impulse, 8), is_period(&in->ignore, 8));
}

/* ---- C5-C7: chaos in and out of the 50-70 km/h window ------------------------------------ */

/* Rule: at least one chaotic point in 50-70 km/h, for each road-rate treatment. */
void paper_judge_c5(const paper_c5_in *in, paper_claim *out) {
  set(out, "C5 (Fig. 3)",
      "with the original humps chaotic vibration occurs inside the 50-70 km/h window");
  char tw[256], twi[256];
  paper_counts_text(&in->impulse, tw, sizeof tw);
  paper_counts_text(&in->ignore, twi, sizeof twi);
  snprintf(out->computed, sizeof out->computed, "impulse: %s; ignore: %s", tw, twi);
  out->verdict = both(in->impulse.chaotic > 0, in->ignore.chaotic > 0);
}

/* Rule: every point in 50-70 km/h periodic (any period). */
void paper_judge_c6a(const paper_c6a_in *in, paper_claim *out) {
  set(out, "C6a (Fig. 7)", "S = 650 mm: period-N (mainly period-1) motion throughout 50-70 km/h");
  char tw[256], rt[1024];
  paper_counts_text(&in->window, tw, sizeof tw);
  paper_region_text(in->regions, in->nregions, rt, sizeof rt);
  snprintf(out->computed, sizeof out->computed, "50-70 km/h: %s. Regions: %s.", tw, rt);
  out->verdict = all_periodic(&in->window) ? PAPER_CONFIRMED : PAPER_NOT_CONFIRMED;
}

/* Rule: at least one chaotic point in 70-80 km/h. */
void paper_judge_c6b(const paper_c6b_in *in, paper_claim *out) {
  set(out, "C6b (Fig. 7)", "S = 650 mm: chaotic vibration exists in region B, above the 70 km/h limit");
  char tu[256];
  paper_counts_text(&in->above, tu, sizeof tu);
  snprintf(out->computed, sizeof out->computed, "70-80 km/h: %s.", tu);
  out->verdict = in->above.chaotic > 0 ? PAPER_CONFIRMED : PAPER_NOT_CONFIRMED;
}

/* Rule: every point in 50-70 km/h periodic, for each reading of the duty cycle; one
 * reading only: it depends on the reading. */
void paper_judge_c7(const paper_c7_in *in, paper_claim *out) {
  set(out, "C7 (Fig. 8)", "phi = 42.4 %: period-N (mainly period-1) motion in 50-70 km/h, no chaos");
  char tw[256], tp[256];
  paper_counts_text(&in->keep_width, tw, sizeof tw);
  paper_counts_text(&in->keep_period, tp, sizeof tp);
  snprintf(out->computed, sizeof out->computed,
           "S kept (S0 = 679.2 mm): %s. L kept (S = 424 mm): %s.", tw, tp);
  out->verdict = both(all_periodic(&in->keep_width), all_periodic(&in->keep_period));
}

/* ---- C8-C10: PSP and vibration strength ---------------------------------------------------- */

/* "More stable": the spread of PSP_k over the recorded periods (0 for a periodic orbit
 * whose period divides the record), averaged over 50-70 km/h. Rule: every adjustment's
 * below the original's, and the original's above 1e-9 m (above round-off). */
void paper_judge_c8(const paper_four *s, paper_claim *out) {
  set(out, "C8 (Fig. 9)", "after adjusting S or phi the PSP is slightly more stable than before");
  snprintf(out->computed, sizeof out->computed,
           "mean spread of PSP_k over the record, 50-70 km/h (rule: adjusted < original and "
           "original above 1e-9 m): original %.3g m, S = 650 mm %.3g m, phi S kept %.3g m, phi L "
           "kept %.3g m",
           s->original, s->wide, s->keep_width, s->keep_period);
  int ok = s->original > 1e-9 && s->wide < s->original && s->keep_width < s->original &&
           s->keep_period < s->original;
  out->verdict = ok ? PAPER_CONFIRMED : PAPER_NOT_CONFIRMED;
}

/* "Much lower": at least 3 dB, i.e. mean a_rms in 50-70 km/h at most 0.708 of the
 * original's. Rule: S = 650 mm and both duty readings: confirmed; S = 650 mm and one
 * duty reading only: it depends on the reading; otherwise not confirmed. */
void paper_judge_c9(const paper_four *v, paper_claim *out) {
  set(out, "C9 (Fig. 10)",
      "after adjustment the vibration strength inside 50-70 km/h is much lower than before");
  double v0 = v->original;
  snprintf(out->computed, sizeof out->computed,
           "mean a_rms in 50-70 km/h (rule: 'much lower' = at least 3 dB, a ratio <= 0.708, for "
           "both adjustments): original %.4g, S = 650 mm %.4g (ratio %.3f), phi S kept %.4g "
           "(%.3f), phi L kept %.4g (%.3f) m/s^2",
           v0, v->wide, v->wide / v0, v->keep_width, v->keep_width / v0, v->keep_period,
           v->keep_period / v0);
  int y1 = v->wide / v0 <= 0.708, y2 = v->keep_width / v0 <= 0.708,
      y3 = v->keep_period / v0 <= 0.708;
  out->verdict = y1 && y2 && y3 ? PAPER_CONFIRMED
                                : (y1 && (y2 != y3) ? PAPER_DEPENDS : PAPER_NOT_CONFIRMED);
}

/* "Increases rapidly above 70 km/h": for every configuration, the mean slope of a_rms
 * over 70-80 km/h is positive and at least twice its mean slope over 50-70 km/h. */
void paper_judge_c10(const paper_c10_in *in, paper_claim *out) {
  static const char *const nm[4] = {"original", "S = 650 mm", "phi S kept", "phi L kept"};
  set(out, "C10 (Fig. 10)", "above the 70 km/h limit the vibration increases rapidly");
  size_t used = 0;
  int all = 1;
  used += (size_t)snprintf(out->computed + used, sizeof out->computed - used,
                           "slope of a_rms (m/s^2 per km/h), rule: slope above >= 2 x slope "
                           "inside and > 0: ");
  for (int i = 0; i < 4; ++i) {
    const paper_arms3 *a = &in->cfg[i];
    double inside = (a->a70 - a->a50) / 20.0, up = (a->a80 - a->a70) / 10.0;
    int ok = up > 0 && up >= 2.0 * inside;
    all &= ok;
    used += (size_t)snprintf(out->computed + used, sizeof out->computed - used,
                             "%s%s: inside %.3g, above %.3g", i ? "; " : "", nm[i], inside, up);
  }
  out->verdict = all ? PAPER_CONFIRMED : PAPER_NOT_CONFIRMED;
}

/* ---- C11: the conclusion ------------------------------------------------------------------- */

/* Rule: the original humps have chaotic points in 50-70 km/h and none of the three
 * adjustments has any. */
void paper_judge_c11(const paper_c11_in *in, paper_claim *out) {
  set(out, "C11 (conclusion)",
      "chaotic vibration in the speed-limit window is suppressed by adjusting S or phi");
  snprintf(out->computed, sizeof out->computed,
           "chaotic points in 50-70 km/h: original %d of %d, S = 650 mm %d, phi S kept %d, phi L "
           "kept %d (rule: original > 0 and every adjustment 0)",
           in->original.chaotic, in->original.total, in->wide.chaotic, in->keep_width.chaotic,
           in->keep_period.chaotic);
  int ok = in->original.chaotic > 0 && in->wide.chaotic == 0 && in->keep_width.chaotic == 0 &&
           in->keep_period.chaotic == 0;
  out->verdict = ok ? PAPER_CONFIRMED : PAPER_NOT_CONFIRMED;
}

/* ---- the table ------------------------------------------------------------------------------ */

static void j1(const paper_evidence *e, paper_claim *o) { paper_judge_c1(&e->c1, o); }
static void j2(const paper_evidence *e, paper_claim *o) { paper_judge_c2(&e->speed[0], o); }
static void j3(const paper_evidence *e, paper_claim *o) { paper_judge_c3(&e->speed[1], o); }
static void j4(const paper_evidence *e, paper_claim *o) { paper_judge_c4(&e->speed[2], o); }
static void j5(const paper_evidence *e, paper_claim *o) { paper_judge_c5(&e->c5, o); }
static void j6a(const paper_evidence *e, paper_claim *o) { paper_judge_c6a(&e->c6a, o); }
static void j6b(const paper_evidence *e, paper_claim *o) { paper_judge_c6b(&e->c6b, o); }
static void j7(const paper_evidence *e, paper_claim *o) { paper_judge_c7(&e->c7, o); }
static void j8(const paper_evidence *e, paper_claim *o) { paper_judge_c8(&e->c8, o); }
static void j9(const paper_evidence *e, paper_claim *o) { paper_judge_c9(&e->c9, o); }
static void j10(const paper_evidence *e, paper_claim *o) { paper_judge_c10(&e->c10, o); }
static void j11(const paper_evidence *e, paper_claim *o) { paper_judge_c11(&e->c11, o); }

const paper_judge paper_judges[] = {
    {"C1", j1},   {"C2", j2},   {"C3", j3}, {"C4", j4},   {"C5", j5},   {"C6a", j6a},
    {"C6b", j6b}, {"C7", j7},   {"C8", j8}, {"C9", j9},   {"C10", j10}, {"C11", j11},
};
const int paper_njudges = (int)(sizeof paper_judges / sizeof paper_judges[0]);

int paper_judge_all(const paper_evidence *ev, paper_claim *out, int max) {
  int n = 0;
  for (int i = 0; i < paper_njudges && n < max; ++i) {
    memset(&out[n], 0, sizeof out[n]);
    paper_judges[i].judge(ev, &out[n]);
    ++n;
  }
  return n;
}
