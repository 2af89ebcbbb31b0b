/**
 * @file regions.h
 * @brief Regions of a one-parameter sweep: maximal intervals of one motion class, with
 *        every boundary located by bisection (docs/physics.md §4.8).
 *
 * The one region finder of the library, used by `humpdyn regions` and `humpdyn paper`.
 * The caller classifies a grid of parameter values (each from its settled state: the
 * final state of its sweep run, hd_classify_hook_init) and hands the classes in, with a
 * callback that classifies further values the same way. The finder then:
 *  1. sorts the grid by value (ties keep their order);
 *  2. bisects: in rounds, every two neighbours of different class more than @c resolution
 *     apart get their midpoint classified (all of a round in one callback call, in
 *     increasing value, so that the caller may compute them in parallel) and inserted;
 *     a third class met at a midpoint opens a bracket on each side. Rounds end when every
 *     change of class lies in a bracket at most @c resolution wide (or one whose midpoint
 *     is not representable between its ends);
 *  3. merges the classified values (grid and midpoints) into maximal runs of one class.
 * An interval runs from the first to the last classified value of its run: both ends are
 *  values that were classified with the interval's class. Between two intervals lies the
 *  boundary's bracket [lo, hi] (lo = the previous interval's @c to, hi = the next one's
 *  @c from), hi - lo <= resolution; where one number is wanted, the bracket's middle, at
 *  most resolution/2 from the change. A class that lies wholly between two grid values is
 *  found only if a midpoint lands in it.
 * Deterministic: the values classified and their order depend only on the grid, its
 * classes, the resolution and the callback's answers. No I/O.
 */
#ifndef HUMPDYN_REGIONS_H
#define HUMPDYN_REGIONS_H

#include <stddef.h>

#include "humpdyn/motion.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A motion class: the motion (humpdyn/motion.h), its period (0 unless periodic) and
 *  whether the motion left the model's physical range (docs/physics.md §8): a boundary
 *  where it leaves the range is located like any other. */
typedef struct hd_region_class {
  hd_motion motion;
  int period;
  int outside; /**< 1: outside the physical range (validity.valid = 0) */
} hd_region_class;

/** One classified value. */
typedef struct hd_region_sample {
  double value;
  hd_region_class cls;
  long id; /**< grid index i for a grid value; n + k for the k-th value bisection
                classified (k from 0, in the order the callback was asked) */
} hd_region_sample;

/** A maximal interval of one class. */
typedef struct hd_region_interval {
  double from, to; /**< first and last classified value of the class (from <= to) */
  hd_region_class cls;
} hd_region_interval;

/** The bracket of the boundary between intervals i and i + 1: lo = interval i's @c to
 *  (the last value of its class), hi = interval i + 1's @c from (the first value of the
 *  next class). */
typedef struct hd_region_boundary {
  double lo, hi;
} hd_region_boundary;

/**
 * Classify @p n parameter values @p values (increasing) into @p out (motion must be a
 * string that outlives the finder's result, e.g. a static one). @return 0 to go on, any
 * other value stops the finder, which returns it.
 */
typedef int (*hd_region_classify_fn)(void *ctx, size_t n, const double *values,
                                     hd_region_class *out);

/** What hd_regions_find returns (free with hd_regions_free). */
typedef struct hd_regions {
  hd_region_interval *iv; /**< niv intervals in increasing value */
  size_t niv;
  hd_region_boundary *bd; /**< niv - 1 brackets (NULL when niv < 2) */
  size_t nbd;
  hd_region_sample *s; /**< every classified value (grid and bisection), increasing */
  size_t ns;
  long steps;  /**< values classified by bisection (ns - grid points) */
  long rounds; /**< callback calls */
} hd_regions;

/**
 * Find the regions of the grid @p values / @p cls (@p n >= 1 values, any order, finite;
 * cls[i].motion not NULL) to @p resolution (> 0, finite, the unit of @p values), calling
 * @p classify (may be NULL: no bisection) for the midpoints.
 * @return HD_OK; HD_EINVAL (bad arguments: *out left empty); HD_ENOMEM; or what the
 *         callback returned to stop (*out left empty).
 */
int hd_regions_find(const double *values, const hd_region_class *cls, size_t n, double resolution,
                    hd_region_classify_fn classify, void *ctx, hd_regions *out);

/** Release what hd_regions_find made; safe on a zeroed or freed result. */
void hd_regions_free(hd_regions *r);

/** 1 when @p a and @p b are the same class (motion text and period), else 0. */
int hd_region_class_same(const hd_region_class *a, const hd_region_class *b);

#ifdef __cplusplus
}
#endif
#endif
