/**
 * @file motion.h
 * @brief The motion types of a result, as numbers: a classification's verdict (chaos.h) and
 *        what a sweep point holds before or without one (sweep.h). They become text only
 *        at output (hd_motion_name: the spellings of docs/cli.md §9).
 */
#ifndef HUMPDYN_MOTION_H
#define HUMPDYN_MOTION_H

#ifdef __cplusplus
extern "C" {
#endif

/** Motion type. */
typedef enum hd_motion {
  HD_MOTION_PERIODIC = 0,      /**< "periodic": Poincare samples repeat with period N */
  HD_MOTION_QUASIPERIODIC = 1, /**< "quasiperiodic": no period, lambda1 ~ 0, K small */
  HD_MOTION_CHAOTIC = 2,       /**< "chaotic": no period, lambda1 > 0, K large */
  HD_MOTION_UNSETTLED = 3,     /**< "unsettled": still in the transient, or undecided */
  HD_MOTION_DIVERGED = 4,      /**< "diverged": the state blew up (docs/physics.md §8) */
  HD_MOTION_OUTSIDE = 5,       /**< "outside": stopped where the state left the physical
                                    range (only with stop_outside, docs/physics.md §8) */
  HD_MOTION_UNKNOWN = 6,       /**< "unknown": a sweep point that nothing classified */
  HD_MOTION_INVALID = 7        /**< "invalid": a sweep point whose parameters are invalid */
} hd_motion;

/** Number of hd_motion values. */
#define HD_MOTION_COUNT 8

/** "periodic", "quasiperiodic", "chaotic", "unsettled", "diverged", "outside", "unknown",
 *  "invalid" ("?" for another value). A static string. */
const char *hd_motion_name(hd_motion m);
/** Parse one of those names. @return HD_OK or HD_EINVAL. */
int hd_motion_from_name(const char *name, hd_motion *m);

#ifdef __cplusplus
}
#endif
#endif
