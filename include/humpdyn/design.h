/**
 * @file design.h
 * @brief Hump design (the paper's "parameter adjustment", done properly) and the
 *        motion-classification hook that sweeps use.
 *
 * A candidate design is a hump width S, duty cycle phi (the gap follows, S0 = S/phi - S)
 * and height H. For each candidate the motion is classified (chaos.h) at `v_points`
 * speeds spread over the speed-limit window [v_lo, v_hi], and the vibration strength is
 * measured inside the window and just above it (v_above):
 *   - feasible: every window speed is periodic (no chaotic, quasi-periodic, unsettled or
 *     diverged motion) -- docs/physics.md §4.9, "no chaotic motion inside the window", made strict
 *     because an undecided verdict is no guarantee;
 *   - aw_worst: the worst (largest) ISO 2631-1 Wk-weighted RMS a_w inside the window;
 *   - control: a_rms at v_above divided by the mean a_rms inside the window -- the
 *     paper's "rationality analysis": humps must still punish speeding;
 *   - objective = control / aw_worst (m^-1 s^2): speed-control effect per unit of
 *     discomfort at legal speeds.
 *   - verdict (hd_design_judge): good only when feasible, control > 1 (the humps shake a
 *     speeding car more than a compliant one) and aw_worst within the a_w limit; the
 *     ranking puts every good candidate first (by objective), then the feasible ones that
 *     do not control speed or are too harsh, then the rest, so that a design with
 *     control <= 1 never ranks as good however small its a_w.
 * Every candidate is reported, feasible or not.
 */
#ifndef HUMPDYN_DESIGN_H
#define HUMPDYN_DESIGN_H

#include <stddef.h>

#include "humpdyn/chaos.h"
#include "humpdyn/sweep.h"
#include "humpdyn/sweep_classify.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The classification hook its sweeps run with: humpdyn/sweep_classify.h */

/** Design search settings (user units: km/h, mm, percent). */
typedef struct hd_design_config {
  double v_lo, v_hi;          /**< speed-limit window, km/h (50, 70) */
  long v_points;              /**< speeds classified inside the window (11) */
  double v_above;             /**< speed just above the window, km/h (v_hi + 10) */
  double s_from, s_to;        /**< hump width S range, mm (300, 900) */
  long s_points;              /**< (5) */
  double duty_from, duty_to;  /**< duty cycle range, percent (30, 70) */
  long duty_points;           /**< (5) */
  double h_from, h_to;        /**< hump height range, mm (3, 15) */
  long h_points;              /**< (3) */
  long first;                 /**< first candidate evaluated (0): those before it are
                                   skipped, neither computed nor passed to the sink (to
                                   resume a run whose first candidates are known) */
  long count;                 /**< candidates evaluated from first on (0: all the rest; a
                                   range, as an MPI worker computes its chunk) */
  double aw_limit;            /**< largest acceptable aw_worst, m/s^2 (INFINITY: none) */
  int threads;                /**< 0: all */
  int engine;                 /**< hd_sweep_engine of the window sweeps (scalar) */
  hd_batch_config batch;      /**< the batched engine's settings (hd_batch_config_default) */
} hd_design_config;

void hd_design_config_default(hd_design_config *c);

/** What a candidate is worth, best first (the order of the ranking). */
typedef enum hd_design_verdict {
  HD_DESIGN_GOOD = 0,       /**< feasible, control > 1, aw_worst <= aw_limit */
  HD_DESIGN_NO_CONTROL = 1, /**< feasible, but control <= 1 or not known: the humps do not
                                 shake a speeding car more than a compliant one */
  HD_DESIGN_TOO_HARSH = 2,  /**< feasible, control > 1, but aw_worst above aw_limit */
  HD_DESIGN_NOT_PERIODIC = 3, /**< not feasible: some window speed is not periodic */
  HD_DESIGN_OUTSIDE_MODEL = 4 /**< not feasible: a speed's motion (in the window or above
                                   it) left the model's physical range (docs/physics.md §8),
                                   so the figures describe the equations, not the car */
} hd_design_verdict;

/** Total number of candidates (s_points * duty_points * h_points). */
long hd_design_count(const hd_design_config *c);

/** One evaluated candidate. */
typedef struct hd_design_candidate {
  long index;                 /**< candidate number, S fastest, then duty, then H */
  double width_mm, duty_pct, gap_mm, height_mm;
  int n_periodic, n_quasi, n_chaotic, n_unsettled, n_diverged, n_invalid;
  int n_outside;              /**< speeds (the window's and v_above) whose motion left the
                                   physical range (hd_point_result.validity) */
  int max_period;             /**< largest period seen inside the window */
  int feasible;               /**< all window speeds periodic, and no speed outside the
                                   physical range */
  double aw_worst;            /**< m/s^2 */
  double arms_inside;         /**< mean a_rms inside the window, m/s^2 */
  double arms_above;          /**< a_rms at v_above, m/s^2 */
  double control;             /**< arms_above / arms_inside */
  double objective;           /**< control / aw_worst */
  double lambda_max;          /**< largest lambda1 inside the window, 1/s */
  int verdict;                /**< hd_design_verdict (hd_design_judge with the run's
                                   aw_limit; not journalled: derived again on reading) */
} hd_design_candidate;

/** The verdict of @p c under the a_w limit @p aw_limit (m/s^2; INFINITY: none), from its
 *  feasible, control and aw_worst; a limit with an unknown aw_worst counts as too harsh. */
hd_design_verdict hd_design_judge(const hd_design_candidate *c, double aw_limit);

/** "good", "no_speed_control", "too_harsh", "not_periodic", "outside_model" (NULL for
 *  another value). */
const char *hd_design_verdict_name(int v);

/** Called once per candidate, in index order (from hd_design_config.first on). Return 0
 *  to go on; anything else stops the run (HD_STOPPED) after this candidate. */
typedef int (*hd_design_sink)(void *ctx, const hd_design_candidate *c,
                              const hd_point_result *window /* v_points results */);

/**
 * Evaluate every candidate. @p vp, @p rp: the base vehicle and road (rp's width, gap and
 * height are replaced per candidate); @p sc, @p spec: solver and run settings of the
 * comfort runs; @p copts: classification settings. Candidates are independent: a run
 * with first = k (and any count) gives candidates k, k+1, ... bit-identical to those of a
 * run from 0.
 * @return HD_OK, HD_EINVAL (bad ranges, first outside [0, hd_design_count], count < 0:
 *         message in @p err), HD_ENOMEM, HD_STOPPED.
 */
int hd_design_run(const hd_design_config *dc, const hd_vehicle_params *vp,
                  const hd_road_params *rp, const hd_solver_config *sc, const hd_run_spec *spec,
                  const hd_classify_opts *copts, hd_design_sink sink, void *ctx, char *err,
                  size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
