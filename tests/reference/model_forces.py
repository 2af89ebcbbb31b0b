#!/usr/bin/python3
"""model_forces.py - expected forces, accelerations, static deflections and edge jumps of
the quarter-car model, computed from the model's equations and not from the library.

Writes tests/data/model_forces.csv (or the path given as the only argument), which
tests/test_model_reference.c compares with hd_vehicle_rhs, hd_vehicle_forces,
hd_vehicle_mode, hd_vehicle_impulse_dv, hd_model_apply_breakpoint and hd_vehicle_init.
tests/cli/model_reference_data.sh re-runs this script and checks that it reproduces the
committed CSV byte for byte.

The equations (eqs. 2-6 of the paper; include/humpdyn/vehicle.h), with the state
x = [x_s, v_s, x_u, v_u] measured from the static equilibrium on flat road:
  y = x_s - x_u - delta_s,  w = v_s - v_u,  z = x_u - x_r - delta_u
  F_ks = k1 y + k2 y^2 + k3 y^3
  F_cs = c1 w + c2 w^2              (paper, as printed)
       = c1 w + c2 w |w|            (option symmetric_damper)
  F_ku = 100^(n-1) ku sign(z) |z|^n
  F_cu = c_u (v_u - xdot_r),  c_u = c3 if v_u - xdot_r >= 0 else c4
  with the option tire_liftoff, F_ku = F_cu = 0 while z > 0 (tire off the road)
  Ms xdd_s = -F_ks - F_cs - Ms g
  Mu xdd_u =  F_ks + F_cs - F_ku - F_cu - Mu g
  delta_s: the positive root of Ms g = k1 d - k2 d^2 + k3 d^3 (found by bisection here)
  delta_u = ((Ms + Mu) g / (100^(n-1) ku))^(1/n)
  hump edge of height H (road-rate treatment `impulse`): the Dirac part of F_cu
  integrates to Mu dv_u = c_u dx_r with v_u - xdot_r -> -inf on an up-edge (c4) and
  +inf on a down-edge (c3): v_u+ = v_u + c4 H / Mu (up), v_u+ = v_u - c3 H / Mu (down).

Arithmetic: every input is written to the CSV as a short decimal string; the C test
reads it with strtod, which gives the nearest binary64 number, and this script converts
it with float() (also correctly rounded) and then Decimal(float), which is exact. So both
sides start from the same binary64 inputs. Everything after that is decimal arithmetic
with 60 significant digits (ln and exp of the decimal module for |z|^n and 100^(n-1)),
and each result is written rounded to 20 significant digits, far below the binary64
rounding the test tolerates. Standard library only; the output depends on nothing but
this file.
"""
import sys
from decimal import Decimal, getcontext

getcontext().prec = 60

PARAM_NAMES = ["ms", "mu", "k1", "k2", "k3", "ku", "c1", "c2", "c3", "c4", "n", "g"]

# Parameter sets. "paper" is the paper's (hd_vehicle_params_default); the test checks
# that the library's defaults equal these strings.
PAPER = dict(ms="315", mu="30", k1="12394", k2="-73696", k3="3170400", ku="187000",
             c1="1385.4", c2="524.28", c3="8", c4="5", n="1.2", g="9.81")
# Non-default sets: every coefficient changed; alt2 has a linear tire (n = 1), k2 > 0,
# a damper with c2 < 0 and c3 = 0.
ALT = dict(ms="400", mu="45", k1="20000", k2="-50000", k3="2000000", ku="200000",
           c1="1500", c2="300", c3="12", c4="3", n="1.5", g="9.80665")
ALT2 = dict(ms="250", mu="35", k1="15000", k2="25000", k3="1000000", ku="150000",
            c1="1000", c2="-200", c3="0", c4="10", n="1", g="9.81")
SETS = {"paper": PAPER, "alt": ALT, "alt2": ALT2}

# Cases: (name, set, symmetric_damper, tire_liftoff, x_s, v_s, x_u, v_u, x_r, xdot_r, H).
# With the paper's parameters delta_s = 0.0800 m and delta_u = 0.0164 m, so y > 0 needs
# x_s - x_u > 0.08 and z > 0 (tire in tension) needs x_u - x_r > 0.0164.
CASES = [
    # rest: x = 0 is the static equilibrium; both accelerations are 0 in exact
    # arithmetic (the CSV shows ~1e-57, the rounding of the 60-digit delta_s)
    ("rest", "paper", 0, 0, "0", "0", "0", "0", "0", "0", "0.005"),
    ("y_neg_w_pos_c3_z_neg", "paper", 0, 0, "-0.03", "0.4", "0.01", "0.25", "0", "0", "0.005"),
    ("y_pos_w_neg_c3_z_neg", "paper", 0, 0, "0.12", "-0.3", "0.01", "0.5", "0", "0", "0.005"),
    ("y_pos_w_pos_c4_z_pos", "paper", 0, 0, "0.25", "0.6", "0.02", "-0.2", "0", "0", "0.005"),
    ("y_neg_w_neg_c4_z_pos", "paper", 0, 0, "0", "-1.1", "0.05", "-0.7", "0", "0", "0.005"),
    ("on_hump_c3", "paper", 0, 0, "0.03", "0.2", "0.01", "0.3", "0.005", "0", "0.005"),
    # v_u > 0 but v_u - xdot_r < 0: c4
    ("rate_c4_vu_pos", "paper", 0, 0, "0.04", "-0.15", "-0.005", "0.1", "0.005", "0.4", "0.005"),
    # v_u < 0 but v_u - xdot_r > 0: c3
    ("rate_c3_vu_neg", "paper", 0, 0, "-0.02", "0.05", "0.003", "-0.1", "0.002", "-0.3", "0.005"),
    # on the damper guard: v_u - xdot_r = 0 exactly, c3 (>= 0), F_cu = 0
    ("guard_vu_eq_rate", "paper", 0, 0, "0.01", "0.1", "0.002", "0.25", "0.001", "0.25", "0.005"),
    ("w_large_pos", "paper", 0, 0, "0.06", "1.5", "-0.01", "-0.5", "0", "0", "0.01"),
    ("w_large_neg", "paper", 0, 0, "-0.05", "-1.2", "0.004", "0.8", "0", "0", "0.01"),
    ("z_small_neg", "paper", 0, 0, "0.07", "0.02", "0.016", "-0.03", "0", "0", "0.005"),
    ("z_small_pos", "paper", 0, 0, "0.09", "-0.02", "0.0168", "0.03", "0", "0", "0.005"),
    ("deep_compression", "paper", 0, 0, "-0.25", "0.3", "-0.03", "-0.4", "0", "0", "0.02"),
    ("big_extension", "paper", 0, 0, "0.3", "-0.5", "0.01", "0.2", "0.005", "0", "0.05"),
    # symmetric damper: F_cs = c1 w + c2 w |w|
    ("sym_w_pos", "paper", 1, 0, "0.02", "0.7", "0.005", "-0.2", "0", "0", "0.005"),
    ("sym_w_neg", "paper", 1, 0, "0.02", "-0.9", "0.005", "0.3", "0", "0", "0.005"),
    ("sym_w_neg_y_pos_c4", "paper", 1, 0, "0.15", "-0.6", "0.01", "-0.1", "0", "0", "0.005"),
    ("sym_w_zero", "paper", 1, 0, "-0.01", "0.3", "0.002", "0.3", "0", "0", "0.005"),
    # tire lift-off: no tire force while z > 0
    ("lift_z_pos_c3", "paper", 0, 1, "0.1", "0.2", "0.04", "0.6", "0", "0", "0.005"),
    ("lift_z_pos_c4", "paper", 0, 1, "0.05", "-0.4", "0.03", "-0.5", "0.005", "0", "0.005"),
    ("lift_z_neg", "paper", 0, 1, "0.05", "-0.4", "0.01", "-0.5", "0", "0", "0.005"),
    ("sym_lift_z_pos_w_neg", "paper", 1, 1, "0.12", "-0.8", "0.025", "0.1", "0", "0", "0.005"),
    # non-default parameters (delta_s = 0.0933 m, delta_u = 0.0168 m with ALT)
    ("alt_rest", "alt", 0, 0, "0", "0", "0", "0", "0", "0", "0.02"),
    ("alt_y_pos_w_neg_c3", "alt", 0, 0, "0.15", "-0.5", "0.01", "0.4", "0", "0", "0.02"),
    ("alt_y_neg_w_pos_c4", "alt", 0, 0, "-0.06", "0.9", "-0.01", "-0.3", "0", "0", "0.02"),
    ("alt_z_pos_c4", "alt", 0, 0, "0.06", "-0.2", "0.03", "-0.6", "0.01", "0", "0.03"),
    ("alt_rate_c3", "alt", 0, 0, "0.02", "0.1", "-0.02", "-0.2", "0.01", "-0.5", "0.02"),
    ("alt_sym_w_neg", "alt", 1, 0, "0.05", "-1.3", "0.005", "0.2", "0", "0", "0.02"),
    ("alt_lift_z_pos", "alt", 0, 1, "0.2", "0.3", "0.04", "0.9", "0", "0", "0.02"),
    # alt2: n = 1, k2 > 0, c2 < 0, c3 = 0 (delta_s = 0.1049 m, delta_u = 0.0186 m)
    ("alt2_y_pos_w_pos_c3", "alt2", 0, 0, "0.15", "1.2", "0.005", "0.3", "0", "0", "0.05"),
    ("alt2_y_neg_w_neg_c4", "alt2", 0, 0, "-0.05", "-0.8", "0.01", "-0.2", "0", "0", "0.05"),
    ("alt2_z_pos_c4", "alt2", 0, 0, "0.02", "0.1", "0.03", "-0.4", "0", "0", "0.05"),
    ("alt2_sym_w_neg", "alt2", 1, 0, "0.02", "-1.5", "0.005", "0.5", "0", "0", "0.05"),
]

OUT_COLUMNS = ["delta_s", "delta_u", "y", "w", "z", "c4_branch", "tension",
               "F_ks", "F_cs", "F_ku", "F_cu", "xdd_s", "xdd_u", "vu_up", "vu_down"]


def exact(s):
    """The binary64 number nearest the decimal string s, as an exact Decimal."""
    return Decimal(float(s))


def power(a, b):
    """a^b for a > 0 by exp(b ln a) at the context's precision; a^1 = a exactly."""
    if b == 1:
        return a
    return (b * a.ln()).exp()


def static_suspension(p):
    """The positive root of k3 d^3 - k2 d^2 + k1 d - Ms g = 0 by bisection."""
    k1, k2, k3, w = p["k1"], p["k2"], p["k3"], p["ms"] * p["g"]
    # the cubic rises monotonically when its slope 3 k3 d^2 - 2 k2 d + k1 has no real
    # zero; then its root is unique (true of all sets here)
    assert 4 * k2 * k2 - 12 * k1 * k3 < 0, "set with a non-monotone spring"
    f = lambda d: ((k3 * d - k2) * d + k1) * d - w
    lo, hi = Decimal(0), Decimal(1)
    while f(hi) <= 0:
        hi *= 2
    for _ in range(220):  # 2^-220 ~ 1e-66: below the 60-digit precision
        mid = (lo + hi) / 2
        if f(mid) > 0:
            hi = mid
        else:
            lo = mid
    return (lo + hi) / 2


def evaluate(pset, sym, lift, xs, vs, xu, vu, xr, xrd, H):
    p = {k: exact(v) for k, v in pset.items()}
    ds = static_suspension(p)
    kt = power(Decimal(100), p["n"] - 1) * p["ku"]
    du = power((p["ms"] + p["mu"]) * p["g"] / kt, 1 / p["n"])
    y = xs - xu - ds
    w = vs - vu
    z = xu - xr - du
    fks = p["k1"] * y + p["k2"] * y * y + p["k3"] * y * y * y
    fcs = p["c1"] * w + p["c2"] * (w * abs(w) if sym else w * w)
    rel = vu - xrd
    c4_branch = rel < 0
    cu = p["c4"] if c4_branch else p["c3"]
    tension = z > 0
    if z == 0:
        fku = Decimal(0)
    else:
        fku = kt * power(abs(z), p["n"]) * (1 if z > 0 else -1)
    fcu = cu * rel
    if lift and tension:
        fku = Decimal(0)
        fcu = Decimal(0)
    xdd_s = (-fks - fcs) / p["ms"] - p["g"]
    xdd_u = (fks + fcs - fku - fcu) / p["mu"] - p["g"]
    vu_up = vu + p["c4"] * H / p["mu"]
    vu_down = vu - p["c3"] * H / p["mu"]
    return dict(delta_s=ds, delta_u=du, y=y, w=w, z=z, c4_branch=int(c4_branch),
                tension=int(tension), F_ks=fks, F_cs=fcs, F_ku=fku, F_cu=fcu,
                xdd_s=xdd_s, xdd_u=xdd_u, vu_up=vu_up, vu_down=vu_down)


def fmt(v):
    if isinstance(v, int):
        return str(v)
    if v == 0:
        return "0"
    return format(v, ".19e")


def main():
    out_path = sys.argv[1] if len(sys.argv) > 1 else None
    lines = [
        "# model_forces.csv - written by tests/reference/model_forces.py; do not edit.",
        "# Expected values of the quarter-car equations (eqs. 2-6) at chosen states in",
        "# 60-digit decimal arithmetic from the binary64 values of the inputs; rounded to",
        "# 20 digits. SI units; x_s v_s x_u v_u from the flat-road equilibrium.",
    ]
    header = (["case", "set"] + PARAM_NAMES + ["symmetric_damper", "tire_liftoff", "x_s",
              "v_s", "x_u", "v_u", "x_r", "xdot_r", "H"] + OUT_COLUMNS)
    lines.append(",".join(header))
    names = set()
    for (name, set_name, sym, lift, xs, vs, xu, vu, xr, xrd, H) in CASES:
        assert name not in names, name
        names.add(name)
        pset = SETS[set_name]
        r = evaluate(pset, sym, lift, *(exact(s) for s in (xs, vs, xu, vu, xr, xrd, H)))
        row = ([name, set_name] + [pset[k] for k in PARAM_NAMES] + [str(sym), str(lift)] +
               [xs, vs, xu, vu, xr, xrd, H] + [fmt(r[k]) for k in OUT_COLUMNS])
        lines.append(",".join(row))
    text = "\n".join(lines) + "\n"
    if out_path:
        with open(out_path, "w", encoding="ascii", newline="\n") as f:
            f.write(text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
