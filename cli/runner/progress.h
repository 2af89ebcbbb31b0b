/*
 * progress.h - a progress bar with an ETA on stderr.
 *
 * Shown only when stderr is a terminal, --quiet is not given and the work has run for
 * more than about a second; redrawn at most 10 times a second. The caller reports
 * progress as a fraction of work done (periods done / periods in all).
 */
#ifndef HUMPDYN_CLI_PROGRESS_H
#define HUMPDYN_CLI_PROGRESS_H

typedef struct cli_progress {
  int enabled;  /* stderr is a TTY and not --quiet */
  int shown;    /* something was drawn (to be cleared) */
  double start; /* monotonic clock at start, s */
  double last;  /* last redraw, s */
  double total; /* units of work in all (periods) */
  const char *unit;
} cli_progress;

/** Start; @p total units of @p unit ("periods"). */
void cli_progress_start(cli_progress *p, int quiet, double total, const char *unit);

/** Report @p done units (cheap when nothing is drawn). */
void cli_progress_update(cli_progress *p, double done);

/** Clear the bar (if one was drawn). */
void cli_progress_finish(cli_progress *p);

#endif
