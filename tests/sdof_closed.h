/* sdof_closed.h - the closed form of the linear single-degree-of-freedom body
 * (hd_vehicle_sdof with k2 = k3 = c2 = 0) over the rectangular humps, written out from
 * docs/physics.md §3.8 for the tests (test_sdof.c, test_floquet.c): between two edges
 * u = x_s - x_r obeys u'' + a u' + b u = 0 (a = c1/Ms, b = k1/Ms), solved in closed form;
 * at an edge v_s jumps by c1 dx_r / Ms. */
#ifndef HUMPDYN_TESTS_SDOF_CLOSED_H
#define HUMPDYN_TESTS_SDOF_CLOSED_H

#include "humpdyn/sim.h"

typedef struct sdof_lin {
  double a, b, H, c_over_m, T, phi;
} sdof_lin;

/* The model's constants (a linear sdof model over rectangular humps). */
sdof_lin sdof_lin_of(const hd_model *m);

/* (x, v) over tau at road height r: the damped oscillator's propagator (underdamped). */
void sdof_propagate(const sdof_lin *L, double r, double tau, double *x, double *v);

/* One period from the left limit at t = kT: up-edge, hump, down-edge, gap. */
void sdof_period_map(const sdof_lin *L, const double in[2], double out[2]);

/* The fixed point of that affine map. */
void sdof_fixed_point(const sdof_lin *L, double xs[2]);

#endif
