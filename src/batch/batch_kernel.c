/*
 * batch_kernel.c - the SIMD kernels of the batched engine (batch.h): Runge-Kutta steps
 * over chunks of 8 lanes in structure-of-arrays form, the tire power |z|^n, and the
 * run-time choice of the instruction-set variant.
 *
 * The kernel body is the template batch_kern.h, compiled three times: for the x86-64
 * baseline (generic), for AVX2 + FMA and for AVX-512 F/DQ (#pragma GCC target), chosen at
 * run time with __builtin_cpu_supports. Because the code never relies on contraction
 * (fma() is explicit, -std=c11 turns -ffp-contract off, and CMakeLists.txt pins
 * -ffp-contract=off on this file) and has no reductions across lanes, the variants compute
 * bitwise the same results: only their speed differs.
 *
 * Tableaux (a[s][j], b):
 *  - dp8: the 8th-order propagator of Dormand-Prince 8(5,3) (Hairer, Norsett, Wanner,
 *    Solving ODEs I, II.10, code DOP853), 12 stages: the coefficients of src/solver/dop853.c;
 *  - rk4: the classical method;
 *  - rk6: Butcher's 7-stage method of order 6 (J. C. Butcher, J. Austral. Math. Soc. 4
 *    (1964), 179-194; Butcher, Numerical Methods for ODEs, 2nd ed., Sect. 325);
 *  - cv8: Cooper & Verner's 11-stage method of order 8 (SIAM J. Numer. Anal. 9 (1972)
 *    389-405), coefficients in Q(sqrt 21) rounded to double.
 * dp8 and rk4 have batched kernels; rk6 and cv8 run as scalar twins only (batch_twin.c),
 * for the work-precision study of docs/performance.md (kernels for them would double
 * this file's compile time for methods that lose to dp8).
 * The orders are checked in tests/test_batch.c (error ratios under step halving).
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "batch_internal.h"
#include "solver/dop853_tableau.h"
#include "humpdyn/batch.h"
#include "humpdyn/status.h"

/* ---- tableaux ------------------------------------------------------------------------- */

static const double DP8_A[HD_BK_MAXST][HD_BK_MAXST] = {HD_DOP853_A_ROWS};
static const double DP8_B[HD_BK_MAXST] = HD_DOP853_B;
static const double RK4_A[HD_BK_MAXST][HD_BK_MAXST] = {
    [1] = {0.5}, [2] = {0, 0.5}, [3] = {0, 0, 1.0}};
static const double RK4_B[HD_BK_MAXST] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};

static const double RK6_A[HD_BK_MAXST][HD_BK_MAXST] = {
    [1] = {1.0 / 3.0},
    [2] = {0, 2.0 / 3.0},
    [3] = {1.0 / 12.0, 1.0 / 3.0, -1.0 / 12.0},
    [4] = {-1.0 / 16.0, 9.0 / 8.0, -3.0 / 16.0, -3.0 / 8.0},
    [5] = {0, 9.0 / 8.0, -3.0 / 8.0, -3.0 / 4.0, 1.0 / 2.0},
    [6] = {9.0 / 44.0, -9.0 / 11.0, 63.0 / 44.0, 18.0 / 11.0, 0, -16.0 / 11.0},
};
static const double RK6_B[HD_BK_MAXST] = {11.0 / 120.0, 0,           27.0 / 40.0, 27.0 / 40.0,
                                          -4.0 / 15.0,  -4.0 / 15.0, 11.0 / 120.0};

static const double CV8_A[HD_BK_MAXST][HD_BK_MAXST] = {
    [1] = {5.00000000000000000e-01},
    [2] = {2.50000000000000000e-01, 2.50000000000000000e-01},
    [3] = {1.42857142857142849e-01, -2.11711500865995106e-01, 8.96181193362840856e-01},
    [4] = {1.85506853511379050e-01, 0, 5.76671472695608922e-01, 6.51485091470006411e-02},
    [5] = {1.99636993644913330e-01, 0, 3.77293769304328896e-01, -4.63455389640606230e-01,
           3.86524626691364004e-01},
    [6] = {1.28986292977241901e-01, 0, -3.30255113144848206e-02, -3.49705286317742225e-01,
           3.28517213141737152e-01, 9.79004561592594219e-02},
    [7] = {7.14285714285714246e-02, 0, 0, 0, 2.00216599311492036e-03, -1.18686838867860314e-02,
           1.11111111111111105e-01},
    [8] = {3.12500000000000000e-02, 0, 0, 0, -9.08696110082055607e-03, 1.52777777777777790e-01,
           -6.32546160695909743e-01, 9.57605344018952476e-01},
    [9] = {7.14285714285714246e-02, 0, 0, 0, 1.11111111111111105e-01, -6.37931350185264590e-01,
           2.03108313916686178e+00, -1.81086308293775433e+00, 1.06249844677046346e+00},
    [10] = {0, 0, 0, 0, -5.51220563072728931e-01, 2.45138043241696701e+00, -7.16495155323138189e+00,
            7.55384044212027117e+00, -2.22915821019474469e+00, 9.40109451961617770e-01},
};
static const double CV8_B[HD_BK_MAXST] = {5.00000000000000028e-02,
                                          0,
                                          0,
                                          0,
                                          0,
                                          0,
                                          0,
                                          2.72222222222222199e-01,
                                          3.55555555555555569e-01,
                                          2.72222222222222199e-01,
                                          5.00000000000000028e-02};

static const hd_bk_tableau tableaux[HD_BATCH_NMETHODS] = {
    {"dp8", 12, DP8_A, DP8_B},
    {"rk4", 4, RK4_A, RK4_B},
    {"rk6", 7, RK6_A, RK6_B},
    {"cv8", 11, CV8_A, CV8_B},
};

const hd_bk_tableau *hd_bk_tableau_get(int method) {
  if (method < 0 || method >= HD_BATCH_NMETHODS)
    return NULL;
  return &tableaux[method];
}

/* ---- the three variants ----------------------------------------------------------------- */

#define BK_SFX generic
#define BK_NAME "generic"
#include "batch_kern.h"
#undef BK_SFX
#undef BK_NAME

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define HD_BK_X86 1
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#define BK_SFX avx2
#define BK_NAME "avx2"
#include "batch_kern.h"
#undef BK_SFX
#undef BK_NAME
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx512vl,avx2,fma")
#define BK_SFX avx512
#define BK_NAME "avx512"
#include "batch_kern.h"
#undef BK_SFX
#undef BK_NAME
#pragma GCC pop_options
#endif

const hd_bk_ops *hd_bk_ops_get(int isa) {
#ifdef HD_BK_X86
  __builtin_cpu_init();
  int has2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  int has5 = has2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512vl");
  switch (isa) {
  case HD_BATCH_ISA_AUTO:
    return has5 ? &ops_avx512 : has2 ? &ops_avx2 : &ops_generic;
  case HD_BATCH_ISA_GENERIC:
    return &ops_generic;
  case HD_BATCH_ISA_AVX2:
    return has2 ? &ops_avx2 : NULL;
  case HD_BATCH_ISA_AVX512:
    return has5 ? &ops_avx512 : NULL;
  default:
    return NULL;
  }
#else
  return (isa == HD_BATCH_ISA_AUTO || isa == HD_BATCH_ISA_GENERIC) ? &ops_generic : NULL;
#endif
}

int hd_batch_isa_supported(int isa) { return hd_bk_ops_get(isa) != NULL; }

double hd_batch_pow(double a, double n) {
  double e2 = n >= 2.0 ? 1.0 : 0.0, e3 = n >= 3.0 ? 1.0 : 0.0, pn;
  pow_n_generic(a, n - (1.0 + e2 + e3), e2, e3, &pn, NULL);
  return pn;
}

int hd_batch_pow_array(int isa, const double *a, const double *n, double *out, size_t len) {
  const hd_bk_ops *ops = hd_bk_ops_get(isa);
  if (!ops || (len && (!a || !n || !out)))
    return HD_EINVAL;
  ops->pow(a, n, out, len);
  return HD_OK;
}
