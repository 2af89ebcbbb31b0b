/**
 * @file road.h
 * @brief Road profiles: rows of speed-control humps, driven at constant speed (eq. 1).
 *
 * A road is a profile type (a const table of functions) plus its geometry and the
 * vehicle speed V, so that it is expressed in time: x_r(t), its rate between
 * breakpoints, and the exact breakpoint times (edges) with the jump of x_r there.
 * Breakpoints are numbered 0, 1, 2, ... in increasing time; their times are computed
 * in closed form from the index (never accumulated), so a solver can stop exactly on
 * them. The road knows nothing of the vehicle.
 *
 * Rectangular train (the paper): period in space L = S + S0, T = L / V, f = 1/T,
 * duty phi = S / L; x_r(t) = H while frac(t/T) < phi, else 0. Breakpoint 2k is the
 * up-edge at t = k T (jump +H), breakpoint 2k+1 the down-edge at t = (k + phi) T
 * (jump -H). This equals H/2 (square(2 pi f t, 100 phi) + 1) with MATLAB's square().
 */
#ifndef HUMPDYN_ROAD_H
#define HUMPDYN_ROAD_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Treatment of the road rate xdot_r in the tire damper at a jump of x_r. */
typedef enum hd_xr_rate {
  HD_XR_IMPULSE = 0, /**< integrate the Dirac impulse: Mu dv_u = c_u dx_r (default) */
  HD_XR_IGNORE = 1   /**< xdot_r = 0 everywhere: the jump acts through the tire spring only */
} hd_xr_rate;

typedef struct hd_road hd_road;

/** A road profile type: the functions that make a profile. */
typedef struct hd_road_type {
  const char *name; /**< e.g. "rectangular" */
  /** x_r (m) and its rate (m/s) at time t (s), right-continuous at breakpoints. */
  void (*eval)(const hd_road *r, double t, double *xr, double *xr_rate);
  /** Time (s) of breakpoint @p i >= 0 and the jump of x_r there (m; 0 for a kink). */
  void (*breakpoint)(const hd_road *r, long i, double *t, double *jump);
  /** Largest x_r over the profile (m). */
  double (*max_height)(const hd_road *r);
} hd_road_type;

/** The rectangular consecutive-hump train of eq. (1). */
extern const hd_road_type *const hd_road_rectangular;

/** Road geometry in SI units. */
typedef struct hd_road_params {
  double height; /**< H, m (paper: 0.005) */
  double width;  /**< S, m (paper: 0.5) */
  double gap;    /**< S0, m (paper: 0.5) */
  double speed;  /**< V, m/s */
  hd_xr_rate xr_rate; /**< road-rate treatment (impulse by default) */
} hd_road_params;

/** A road: type, geometry and derived quantities. Fill with hd_road_init(). */
struct hd_road {
  const hd_road_type *type;
  hd_road_params p;
  double period_len; /**< L = S + S0, m */
  double period;     /**< T = L / V, s */
  double freq;       /**< f = V / L, Hz */
  double duty;       /**< phi = S / L, in (0, 1) */
};

/** Paper defaults: H = 5 mm, S = S0 = 500 mm, V = 50 km/h, impulse. */
void hd_road_params_default(hd_road_params *p);

/**
 * Validate and derive. @p err receives a one-line message naming the bad field and its
 * range (may be NULL). @return HD_OK or HD_EINVAL.
 */
int hd_road_init(hd_road *r, const hd_road_type *type, const hd_road_params *p, char *err,
                 size_t errlen);

/** x_r (m) and its rate (m/s) at time t (right-continuous). */
void hd_road_eval(const hd_road *r, double t, double *xr, double *xr_rate);

/** x_r just before time t (left limit), m. */
double hd_road_height_left(const hd_road *r, double t);

/** Breakpoint @p i: time (s) and jump (m). */
void hd_road_breakpoint(const hd_road *r, long i, double *t, double *jump);

/** Index of the first breakpoint with time >= t. */
long hd_road_first_breakpoint_at_or_after(const hd_road *r, double t);

/** km/h to m/s and back; mm to m. */
static inline double hd_kmh_to_ms(double kmh) { return kmh / 3.6; }
static inline double hd_ms_to_kmh(double ms) { return ms * 3.6; }

#ifdef __cplusplus
}
#endif
#endif
