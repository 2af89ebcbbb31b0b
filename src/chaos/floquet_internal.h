/* floquet_internal.h - what floquet.c shares with continuation.c (not installed). */
#ifndef HUMPDYN_FLOQUET_INTERNAL_H
#define HUMPDYN_FLOQUET_INTERNAL_H

#include <stddef.h>

#include "humpdyn/floquet.h"

/* Solve A y = b (n x n, row-major, A destroyed, y into b) by Gaussian elimination with
 * partial pivoting. Returns 0 when A is singular to working precision. */
int hd_linsolve(size_t n, double *A, double *b);

/* The multipliers of res->M (res->n) by decreasing modulus, conjugate pairs made exact,
 * lambda1 = ln|mu1| / tau and stability, into res. @return HD_OK or HD_ENOCONV. */
int hd_floquet_multipliers(hd_floquet_result *res, double tau);

#endif
