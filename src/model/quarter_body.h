/* quarter_body.h - the quarter car's equations, written once for both engines: the force
 * laws (eq. 3, the damper switch of eq. 4 as coefficients of a frozen mode), the
 * right-hand side of eq. (8) and the partial derivatives of the forces (the Jacobian's
 * entries). vehicle.c (the scalar engine and the reference API) and batch_kern.h (the
 * batched engine's lanes) both include it, so a change to an equation here changes both
 * engines. Not a header of its own: no include guard; the includer defines, before
 * including it,
 *
 *   QB_FN(name)        the name of a function (each includer its own prefix)
 *   QB_INLINE          its storage class (the batched kernels force inlining, so that
 *                      GCC vectorises the lanes' loops)
 *   QB_PARAMS          the leading parameters of every function (the scalar engine:
 *                      const hd_vehicle *v; a lane: const hd_bk_chunk *c, int j)
 *   QB_K1 .. QB_C2, QB_KT, QB_DS, QB_DU
 *                      the parameters k1, k2, k3, c1, c2, kt = 100^(n-1) ku and the static
 *                      deflections delta_s, delta_u, read from QB_PARAMS
 *   QB_MAD(a, b, c)    a b + c: `(a) * (b) + (c)` in the scalar engine, `fma(a, b, c)` in
 *                      the batched one (its kernels compute every multiply-add fused, the
 *                      same bits on every instruction set; the scalar engine keeps the
 *                      reference's separate roundings)
 *   QB_ACCEL_S(F), QB_ACCEL_U(F)
 *                      F / Ms - g and F / Mu - g: a division in the scalar engine,
 *                      fma(F, 1/M, -g) in the batched one
 *
 * The powers |z|^n and |z|^(n-1) are the engine's (libm's pow in the scalar engine, the
 * batched engine's vectorisable pow_n) and come in as arguments. A frozen mode enters as
 * three coefficients (hd_vehicle_mode's bits 0..2):
 *   cu   the tire damping: c4 (bit 0) or c3, and 0 when the tire has lifted off;
 *   sgn  the sign of F_ku = sgn kt |z|^n: +1 in tension (bit 1), -1 in compression, 0
 *        lifted off (tension with lift-off on);
 *   ws   the sign of the damper's c2 w^2 term: -1 with the symmetric damper and w < 0
 *        (bit 2), else +1.
 */

/* The tire deflection z = x_u - x_r - delta_u. */
QB_INLINE double QB_FN(tire_z)(QB_PARAMS, const double *x, double xr) { return x[2] - xr - QB_DU; }

/* The four forces of eq. (3) in a frozen mode, N; pn = |z|^n with z from tire_z. */
QB_INLINE void QB_FN(forces)(QB_PARAMS, const double *x, double xr_rate, double cu, double sgn,
                             double ws, double pn, double *fks, double *fcs, double *fku,
                             double *fcu) {
  const double y = x[0] - x[2] - QB_DS;
  const double w = x[1] - x[3];
  *fks = QB_MAD(QB_MAD(QB_K3, y, QB_K2), y, QB_K1) * y;
  *fcs = QB_MAD(QB_C1, w, ws * ((QB_C2 * w) * w));
  *fku = sgn * (QB_KT * pn);
  *fcu = cu * (x[3] - xr_rate);
}

/* Eq. (8): f = dx/dt from the forces. */
QB_INLINE void QB_FN(field)(QB_PARAMS, const double *x, double fks, double fcs, double fku,
                            double fcu, double *f) {
  const double fsum = fks + fcs;
  f[0] = x[1];
  f[1] = QB_ACCEL_S(-fsum);
  f[2] = x[3];
  f[3] = QB_ACCEL_U((fsum - fku) - fcu);
}

/* The partial derivatives of the forces in a frozen mode: K = dF_ks/dy, C = dF_cs/dw and
 * kz = dF_ku/dz = sgn kt n |z|^(n-1) sign(z); z from tire_z, pn1 = |z|^(n-1). */
QB_INLINE void QB_FN(partials)(QB_PARAMS, const double *x, double z, double sgn, double ws,
                               double n, double pn1, double *K, double *C, double *kz) {
  const double y = x[0] - x[2] - QB_DS;
  const double w = x[1] - x[3];
  const double sz = (z > 0.0 ? 1.0 : 0.0) - (z < 0.0 ? 1.0 : 0.0); /* sign(z), 0 at 0 */
  *K = QB_MAD(QB_MAD(3.0 * QB_K3, y, 2.0 * QB_K2), y, QB_K1);
  *C = QB_MAD(2.0 * ws * QB_C2, w, QB_C1);
  *kz = (sgn * ((QB_KT * n) * pn1)) * sz;
}
