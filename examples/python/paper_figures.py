#!/usr/bin/python3
"""Draw the source paper's Fig. 3 and its three phase portraits with the humpdyn Python
package and matplotlib.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/paper_figures.py OUTDIR [--quick]

Writes into OUTDIR (created if missing):
  fig03_bifurcation.png    Poincare samples of the body displacement x_s against the speed,
                           40-70 km/h (the paper's Fig. 3; the CLI's `humpdyn bifurcation`)
  fig04_phase_50.60.png    phase portraits v_s against x_s over the recorded periods at the
  fig05_phase_58.60.png    paper's speeds of Figs. 4-6 (`humpdyn phase`), with the
  fig06_phase_66.98.png    Poincare samples of the same window as dots (`humpdyn poincare`)

The settings are those of `humpdyn paper` (cli/paper/paper.c): the paper's vehicle and road
(H = 5 mm, S = S0 = 500 mm), dop853 at rtol 1e-10, 500 transient and 100 recorded excitation
periods, 301 speeds, 200 samples per period for the phase portraits. --quick (what the test
runs) takes 31 speeds, 200 transient and 20 recorded periods (3 for the portraits): the
transient of the paper's initial condition has then decayed by a factor of about 1e-6.
A period-1 orbit shows as one dot per speed in Fig. 3 and as one closed curve with a
single Poincare dot in a portrait. The figures show what the library computes: with these
settings every speed is a period-1 orbit (the paper's chaos at 58.6 km/h and period-8 orbit
at 66.98 km/h are not reproduced; `humpdyn paper` writes the report with the numbers).
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

import humpdyn  # noqa: E402

PAPER_SPEEDS = (50.60, 58.60, 66.98)  # km/h, Figs. 4, 5, 6


def settings(quick):
    if quick:
        return dict(points=31, transient=200, record=20, phase_record=3)
    return dict(points=301, transient=500, record=100, phase_record=100)


def subtitle(s, record):
    return ("humpdyn %s: H = 5 mm, S = S0 = 500 mm, dop853 rtol 1e-10, %d transient + %d "
            "recorded periods" % (humpdyn.__version__, s["transient"], record))


def fig3(outdir, s):
    r = humpdyn.bifurcation(param="speed", from_=40.0, to=70.0, points=s["points"],
                            transient=s["transient"], record=s["record"])
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.plot(r["value"], 1e3 * r["x_s"], color="k", marker=".", markersize=2,
            linestyle="none")
    ax.set_xlabel("speed V (km/h)")
    ax.set_ylabel("x_s at the Poincare section (mm)")
    ax.set_title("Fig. 3: bifurcation diagram of x_s against V (%d speeds)\n%s"
                 % (s["points"], subtitle(s, s["record"])), fontsize=9)
    ax.set_xlim(40, 70)
    ax.grid(alpha=0.3)
    path = os.path.join(outdir, "fig03_bifurcation.png")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def portrait(outdir, s, kmh, fignum):
    common = dict(speed=kmh, transient=s["transient"], record=s["phase_record"])
    ph = humpdyn.phase(samples_per_period=200, **common)
    pc = humpdyn.poincare(**common)
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(1e3 * ph["x_s"], ph["v_s"], "-", color="tab:blue", linewidth=0.8,
            label="trajectory (%d periods)" % s["phase_record"])
    ax.plot(1e3 * pc["x_s"], pc["v_s"], "o", color="tab:red", markersize=5,
            label="Poincare samples")
    ax.set_xlabel("x_s (mm)")
    ax.set_ylabel("v_s (m/s)")
    ax.set_title("Fig. %d(a): phase plane at V = %.2f km/h\n%s"
                 % (fignum, kmh, subtitle(s, s["phase_record"])), fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    path = os.path.join(outdir, "fig%02d_phase_%.2f.png" % (fignum, kmh))
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("outdir", help="directory for the PNG files (created if missing)")
    ap.add_argument("--quick", action="store_true", help="few speeds and periods (tests)")
    a = ap.parse_args(argv)
    os.makedirs(a.outdir, exist_ok=True)
    s = settings(a.quick)
    paths = [fig3(a.outdir, s)]
    for i, kmh in enumerate(PAPER_SPEEDS):
        paths.append(portrait(a.outdir, s, kmh, 4 + i))
    for p in paths:
        print(p)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except humpdyn.Error as e:
        print("paper_figures.py: error: %s" % e, file=sys.stderr)
        sys.exit(2 if isinstance(e, humpdyn.InputError) else 1)
