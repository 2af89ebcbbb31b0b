/*
 * paper_claims.h - the source paper's claims C1-C11 as a table of judge functions.
 *
 * Each judge is a pure function: it reads a small struct holding the evidence its rule
 * needs (counts of motion classes in a speed window, the regions of a sweep, the verdict
 * at one speed, means or samples of a column) and fills one paper_claim with the claim's
 * id, what the paper says, what humpdyn computes (the numbers, and the rule where it is
 * not obvious) and the verdict. No I/O, no globals, no allocation. `humpdyn paper`
 * (cli/paper/paper.c) fills a paper_evidence from its sweeps and walks the table with
 * paper_judge_all; tests/test_paper_claims.c feeds the judges synthetic evidence.
 */
#ifndef HUMPDYN_CLI_PAPER_CLAIMS_H
#define HUMPDYN_CLI_PAPER_CLAIMS_H

#include <stddef.h>

#include "humpdyn/chaos.h"

/* ---- evidence -------------------------------------------------------------------------- */

/** A maximal speed interval of one motion class (motion name as in the summary CSV). */
typedef struct paper_region {
  double from, to; /* km/h */
  const char *motion;
  int period;
} paper_region;

/** Motion classes among the sweep points in a speed window. */
typedef struct paper_counts {
  int total, periodic, chaotic, quasi, unsettled, diverged, other;
  int outside; /* points whose motion left the physical range: in total, in no class */
  int p1;     /* periodic points of period 1 */
  int maxper; /* longest period among the periodic points (0: none) */
} paper_counts;

/** The classification at one speed (hd_classify_result, reduced to what the text uses). */
typedef struct paper_motion {
  hd_motion motion;
  int period; /* N for periodic */
  double lambda1, lambda1_benettin, k01;
  int converged; /* 1: the convergence check agreed; else 0 or -1 */
  int valid;     /* 1: the motion stayed inside the model's physical range; a motion
                    outside it confirms nothing */
} paper_motion;

/** C1 (Fig. 3): counts in the paper's regions A 40-54.6, B 54.6-63.8, C 63.8-70 km/h. */
typedef struct paper_c1_in {
  paper_counts a, b, c;
  const paper_region *regions; /* the regions found in 40-70 km/h (text only) */
  int nregions;
} paper_c1_in;

/** C2-C4 (Figs. 4-6): the verdict at one speed for both road-rate treatments. */
typedef struct paper_speed_in {
  double kmh;
  paper_motion impulse, ignore;
} paper_speed_in;

/** C5 (Fig. 3): the original humps in 50-70 km/h, impulse and ignore road rate. */
typedef struct paper_c5_in {
  paper_counts impulse, ignore;
} paper_c5_in;

/** C6a (Fig. 7): S = 650 mm in 50-70 km/h, and its regions in 50-80 km/h (text only). */
typedef struct paper_c6a_in {
  paper_counts window;
  const paper_region *regions;
  int nregions;
} paper_c6a_in;

/** C6b (Fig. 7): S = 650 mm in 70-80 km/h. */
typedef struct paper_c6b_in {
  paper_counts above;
} paper_c6b_in;

/** C7 (Fig. 8): duty 42.4 % in 50-70 km/h, both readings (S kept; L kept). */
typedef struct paper_c7_in {
  paper_counts keep_width, keep_period;
} paper_c7_in;

/** One number per configuration: the original humps and the three adjustments. */
typedef struct paper_four {
  double original, wide, keep_width, keep_period;
} paper_four;

/** C10 (Fig. 10): a_rms (m/s^2) at 50, 70 and 80 km/h of one configuration. */
typedef struct paper_arms3 {
  double a50, a70, a80;
} paper_arms3;

/** C10: [0] original, [1] S = 650 mm, [2] phi S kept, [3] phi L kept. */
typedef struct paper_c10_in {
  paper_arms3 cfg[4];
} paper_c10_in;

/** C11 (conclusion): chaotic points in 50-70 km/h of the four configurations. */
typedef struct paper_c11_in {
  paper_counts original, wide, keep_width, keep_period;
} paper_c11_in;

/** Everything the claims rest on. */
typedef struct paper_evidence {
  paper_c1_in c1;
  paper_speed_in speed[3]; /* C2 50.60, C3 58.60, C4 66.98 km/h */
  paper_c5_in c5;
  paper_c6a_in c6a;
  paper_c6b_in c6b;
  paper_c7_in c7;
  paper_four c8; /* mean spread of PSP_k over the record in 50-70 km/h, m */
  paper_four c9; /* mean a_rms in 50-70 km/h, m/s^2 */
  paper_c10_in c10;
  paper_c11_in c11;
} paper_evidence;

/* ---- verdicts ------------------------------------------------------------------------- */

typedef enum paper_verdict {
  PAPER_CONFIRMED = 0,     /* "confirmed" */
  PAPER_NOT_CONFIRMED = 1, /* "not confirmed" */
  PAPER_DEPENDS = 2        /* "depends on a choice the paper does not state" */
} paper_verdict;

/** The verdict's text in the report. */
const char *paper_verdict_text(paper_verdict v);

/** One row of the report's table of verdicts. */
typedef struct paper_claim {
  const char *id;    /* "C1 (Fig. 3)" */
  const char *paper; /* what the paper says */
  char computed[4096];
  paper_verdict verdict;
} paper_claim;

/* ---- the judges ------------------------------------------------------------------------ */

void paper_judge_c1(const paper_c1_in *in, paper_claim *out);
void paper_judge_c2(const paper_speed_in *in, paper_claim *out); /* period-1 */
void paper_judge_c3(const paper_speed_in *in, paper_claim *out); /* chaotic */
void paper_judge_c4(const paper_speed_in *in, paper_claim *out); /* period-8 */
void paper_judge_c5(const paper_c5_in *in, paper_claim *out);
void paper_judge_c6a(const paper_c6a_in *in, paper_claim *out);
void paper_judge_c6b(const paper_c6b_in *in, paper_claim *out);
void paper_judge_c7(const paper_c7_in *in, paper_claim *out);
void paper_judge_c8(const paper_four *psp_spread, paper_claim *out);
void paper_judge_c9(const paper_four *arms_mean, paper_claim *out);
void paper_judge_c10(const paper_c10_in *in, paper_claim *out);
void paper_judge_c11(const paper_c11_in *in, paper_claim *out);

/** The table: one entry per claim, in the report's order (C1 ... C11, C6 as a and b). */
typedef struct paper_judge {
  const char *name; /* "C1", ..., "C6a", "C6b", ..., "C11" */
  void (*judge)(const paper_evidence *ev, paper_claim *out);
} paper_judge;

extern const paper_judge paper_judges[];
extern const int paper_njudges;

/** Judge every claim of the table into out[0 .. min(max, paper_njudges)); @return count. */
int paper_judge_all(const paper_evidence *ev, paper_claim *out, int max);

/** What the paper says about the motion at speed i (0: 50.60, 1: 58.60, 2: 66.98 km/h). */
const char *paper_speed_statement(int i);

/* ---- text helpers (also used by the report) -------------------------------------------- */

/** "N points: P periodic (Q period-1, longest period M), ..., D diverged". */
void paper_counts_text(const paper_counts *c, char *buf, size_t len);
/** "40.00-54.10 km/h period-1; 54.10-... km/h chaotic" (empty for no regions). */
void paper_region_text(const paper_region *r, int n, char *buf, size_t len);
/** "period-N" for periodic, else the motion's name. */
const char *paper_motion_text(const paper_motion *m, char *buf, size_t len);

#endif
