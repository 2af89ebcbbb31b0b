/*
 * paper.h - `humpdyn paper`: reproduce the source paper's figures, judge its claims and
 * write report.md and a self-contained report.html beside the figures and CSV files.
 */
#ifndef HUMPDYN_CLI_PAPER_H
#define HUMPDYN_CLI_PAPER_H

#include <stddef.h>

#include "humpdyn/humpdyn.h"

typedef struct paper_opts {
  const char *out_dir;    /* results/paper */
  long points;            /* points of the 30 km/h sweeps (301: 0.1 km/h) */
  long transient, record; /* periods of every run (500, 100) */
  double resolution;      /* region boundaries, km/h (0.05) */
  int design;             /* 1: include the design search */
  long design_points;     /* grid points per design axis (S, duty); heights 3 */
  int threads;            /* 0: all cores */
  int quiet;              /* no stage lines on stderr */
  int quick;              /* 1: --quick (the report says it cannot decide the claims) */
  hd_solver_config sc;    /* integrator of every run */
  hd_vehicle_params vp;   /* the vehicle (paper's by default) */
  hd_road_params rp;      /* the base road (paper's by default) */
  const char *command;    /* the command line, for the report */
} paper_opts;

/** Defaults: the paper's parameters, dop853 1e-10/1e-12, 301 points, 500 + 100 periods. */
void paper_opts_default(paper_opts *o);

/**
 * Compute everything, write the figures (PNG + SVG), CSV files and the reports into
 * o->out_dir (created if missing). @return 0, or 1 with a one-line message in @p err.
 */
int paper_run(const paper_opts *o, char *err, size_t errlen);

#endif
