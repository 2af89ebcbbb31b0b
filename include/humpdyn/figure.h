/**
 * @file figure.h
 * @brief Figures of humpdyn's analyses with PLplot (io layer): time history, phase plane,
 *        Poincare map, PSP diagram, bifurcation diagrams, VS curves, overlays of several
 *        configurations and two-parameter maps.
 *
 * Format from the file's extension: .png (pngcairo), .svg (svgcairo), .pdf (pdfcairo).
 * Every figure is drawn into a temporary file `<path>.tmp.<pid>.<n>` beside the target and
 * renamed onto it only when complete, so a failed call leaves no partial file.
 *
 * PLplot keeps global state and is not thread-safe: every call here takes one process-wide
 * lock (hd_fig_lock()) and draws on a stream of its own (plmkstrm ... plend1), so calls
 * from several threads are serialised and leave other PLplot streams alone. Code elsewhere
 * that uses PLplot directly should hold the same lock.
 *
 * Look: white background, black axes, a palette that survives grey-scale printing and
 * colour blindness (Okabe-Ito), 1200 x 900 px by default with fonts sized for a figure
 * shrunk to a paper column. Clouds of points (bifurcation diagrams, up to millions of
 * samples) are reduced to one dot per device pixel before drawing: the picture is the same,
 * the drawing stays fast and SVG/PDF files stay small.
 *
 * The one figure back-end of humpdyn: the single-point commands (simulate, phase, poincare,
 * psp) draw through hd_plot_write() and the typed figures below, the sweeps and the paper
 * call the typed figures directly; all share one style (units, subtitle, axis floors).
 *
 * Text may use PLplot's escapes: `#d...#u` subscript, `#u...#d` superscript, `#gf` phi,
 * and UTF-8. Data arrays are SI unless a function says otherwise; the typed figures show
 * the paper's units: displacements in mm, velocities in mm/s (accelerations in m/s^2).
 */
#ifndef HUMPDYN_FIGURE_H
#define HUMPDYN_FIGURE_H

#include <stddef.h>

#include "humpdyn/road.h"
#include "humpdyn/sim.h"
#include "humpdyn/solver.h"

#ifdef __cplusplus
extern "C" {
#endif

/** File formats. */
typedef enum hd_fig_format {
  HD_FIG_PNG = 0,
  HD_FIG_SVG = 1,
  HD_FIG_PDF = 2
} hd_fig_format;

/** Format of @p path from its extension (case-insensitive), or -1 if not one of ours. */
int hd_fig_format_of(const char *path);

/** How a series is drawn. */
typedef enum hd_fig_style {
  HD_FIG_LINE = 0,        /**< polyline (a NaN breaks it) */
  HD_FIG_DOTS = 1,        /**< small dots, deduplicated per pixel: clouds, bifurcation */
  HD_FIG_MARKERS = 2,     /**< filled circles: Poincare points, sparse data */
  HD_FIG_LINE_MARKERS = 3 /**< both */
} hd_fig_style;

/** Palette size (colours 0 .. HD_FIG_NCOLORS-1, Okabe-Ito order starting with blue). */
#define HD_FIG_NCOLORS 8
/** hd_fig_series.color of background data drawn in mid grey (e.g. a sweep's samples
 *  behind a branch); never chosen automatically. */
#define HD_FIG_GREY 9
/** Most series in one panel. */
#define HD_FIG_MAX_SERIES 16

/** One data series. Points with a non-finite coordinate are skipped. */
typedef struct hd_fig_series {
  const char *name;    /**< legend text; NULL: not in the legend */
  const double *x, *y; /**< n values each, `stride` doubles apart */
  size_t n;
  size_t stride; /**< values apart (0, 1: contiguous; 4: rows of a Poincare array) */
  int style;     /**< hd_fig_style */
  int color;     /**< palette index, HD_FIG_GREY, -1: the next unused one */
  double size;   /**< scale of dots/markers and line width (0: 1) */
  int dashed;    /**< 1: dashed line */
} hd_fig_series;

/** Options common to all figures. Fill with hd_fig_opts_default(). */
typedef struct hd_fig_opts {
  const char *title;    /**< first title line (NULL: none) */
  const char *subtitle; /**< second, smaller line: the key parameters (NULL: none) */
  const char *xlabel;   /**< x axis label with unit (NULL: the figure's default) */
  const char *ylabel;   /**< y axis label with unit (NULL: the figure's default) */
  int width, height;    /**< page size, px (1200 x 900); SVG/PDF: the same in points */
  double xmin, xmax;    /**< x range (NaN: from the data) */
  double ymin, ymax;    /**< y range (NaN: from the data) */
  double font_scale;    /**< text size factor (1) */
  int legend;           /**< 1: a legend when a series has a name (1) */
  int legend_pos;       /**< -1 automatic: the inside corner with the least data, or room
                             made above the data (default); 0 top right, 1 top left,
                             2 bottom left, 3 bottom right (inside), 4 outside right */
  double xspan_min;     /**< smallest span of an automatic x range, display units (0: only
                             the relative floor HD_FIG_MIN_REL_SPAN) */
  double yspan_min;     /**< the same for y */
  const hd_solver_config *solver; /**< the engine that ran (NULL: unknown). Poincare and
                             PSP figures then take an axis floor from its accuracy and
                             label a periodic orbit (hd_fig_period_tolerance,
                             hd_fig_orbit_label) */
  double period;        /**< excitation period T, s (the velocity tolerance floor; 0:
                             unknown, then no label) */
  int max_period;       /**< longest period the label looks for (0: HD_MAX_PERIOD_DEFAULT) */
  const char *note;     /**< hd_fig_xy: one line inside the frame, at its top (shrunk to fit;
                             the y range raised when data would lie under it), e.g. the
                             period label; NULL: none */
  const double *xband;  /**< hd_fig_xy: nxband x intervals (lo, hi pairs, in x units) shaded
                             light grey behind the data, e.g. where a sweep's points
                             diverged (NULL: none) */
  size_t nxband;
  const double *xhatch; /**< hd_fig_xy, hd_fig_stack (every panel, as xband there too):
                             nxhatch x intervals hatched grey behind the data,
                             e.g. where a sweep's motion left the model's physical range
                             (NULL: none) */
  size_t nxhatch;
  const unsigned char *cell_mark; /**< nx * ny flags (as z); hd_fig_map_values: a cell
                             whose flag is set gets a black cross over its colour;
                             hd_fig_map: black hatching over its colour, e.g. outside the
                             model's physical range (NULL: none) */
} hd_fig_opts;

/** Defaults: no title, automatic labels and ranges, 1200 x 900, legend placed automatically. */
void hd_fig_opts_default(hd_fig_opts *o);

/* ---- axis ranges, accuracy floors, orbit labels ------------------------------------- */

/** Smallest span of every automatic range, relative to its largest magnitude: what
 *  tick labels of 6 significant digits still resolve. */
#define HD_FIG_MIN_REL_SPAN 1e-5
/** Poincare and PSP axes span at least this many period tolerances (hd_fig_min_span). */
#define HD_FIG_TOL_SPANS 10.0

/**
 * The automatic range of an axis: the data range of the @p n values @p v (@p stride
 * doubles apart, 0 or 1: contiguous; non-finite values skipped), widened about its centre
 * to at least max(@p min_span, HD_FIG_MIN_REL_SPAN * max |v|), then padded by 4 % of the
 * span on each side. Values all equal: +-10 % of the value (+-1 for 0), or
 * +-0.54 @p min_span when that is wider. No finite value: [-1, 1].
 */
void hd_fig_axis_range(const double *v, size_t n, size_t stride, double min_span, double *lo,
                       double *hi);

/**
 * The smallest span of a Poincare or PSP axis: max(HD_FIG_TOL_SPANS * @p tol,
 * HD_FIG_MIN_REL_SPAN * @p magnitude), with @p tol the period tolerance of the plotted
 * coordinate (hd_fig_period_tolerance, display units). Points the period test calls equal
 * then take at most a tenth of the axis: one dot, not a cloud of round-off.
 */
double hd_fig_min_span(double tol, double magnitude);

/**
 * The period tolerances the library's classification uses (hd_classify, chaos.h) for
 * @p n samples of @p dim components (row-major, SI): hd_period_tolerance() with
 * rel = tol_factor * rtol for adaptive methods (0 for rk4) and the floor tol_floor (m)
 * for displacements, tol_floor * 2 pi / @p T for velocities (components 1 and 3), with
 * hd_classify_opts_default()'s tol_factor and tol_floor. dim 1 (PSP values, m): the
 * displacement floor. @p sc NULL: dop853's defaults.
 */
void hd_fig_period_tolerance(const double *x, size_t n, size_t dim, const hd_solver_config *sc,
                             double T, double *tol);

/**
 * The label of a periodic set of samples, with hd_detect_period() at tolerances @p tol:
 * "period 1: the 100 samples lie within 3e-15 m, 2e-14 m/s" or "period 3: the 99 samples
 * lie on 3 points, each within ..." ("take 3 values" when @p dim is 1): the largest
 * spread (max - min) of each of the first
 * @p nshow components (units @p units) within one residue class. @p noun names the samples
 * ("samples", "PSP values"). No period <= @p max_period (0: HD_MAX_PERIOD_DEFAULT), fewer
 * than 2 samples: "" and 0. @return the period found (0: none).
 */
int hd_fig_orbit_label(char *buf, size_t len, const double *x, size_t n, size_t dim,
                       const double *tol, int max_period, const char *noun,
                       const char *const *units, size_t nshow);

/**
 * Whether simulate's figure keeps the sample at time @p t: the recorded window starts after
 * @p transient periods of length @p T (a sample within 1e-9 T before the start counts as
 * in it, for the rounding of t); @p with_transient 1 keeps every sample.
 */
int hd_fig_in_window(double t, double T, long transient, int with_transient);

/** The scalar solver of @p sc as figure subtitles name it: "dop853, rtol 1e-10, atol 1e-12"
 *  (adaptive) or "rk4, 200 steps/period" (fixed step); "" for none (NULL or no method).
 *  Returns @p buf. */
char *hd_fig_solver_text(const hd_solver_config *sc, char *buf, size_t len);

/**
 * A one-line description of a configuration for subtitles, e.g.
 * "H = 5 mm, S = 500 mm, S0 = 500 mm (phi = 50 %), V = 50 km/h; dop853, rtol 1e-10,
 * atol 1e-12, transient 500, record 100" (rk4: "rk4, 200 steps/period"). @p speed_too 0
 * leaves V out (for sweeps over speed); @p sc and @p spec may be NULL. Returns @p buf.
 */
char *hd_fig_describe(char *buf, size_t len, const hd_road_params *rp, int speed_too,
                      const hd_solver_config *sc, const hd_run_spec *spec);

/**
 * The general x-y figure and the overlay API: @p ns series (<= HD_FIG_MAX_SERIES) in one
 * panel, with a legend of the named ones (e.g. the paper's Figs. 9/10: PSP_0, PSP_1,
 * PSP_2 of three configurations against speed).
 * @return HD_OK; HD_EINVAL (unknown extension, no series, no finite point, too many
 *         series, bad size) or HD_EIO (cannot create or write the file, device missing),
 *         with a message in @p err naming the file.
 */
int hd_fig_xy(const char *path, const hd_fig_opts *o, const hd_fig_series *s, size_t ns, char *err,
              size_t errlen);

/**
 * Time history: x_s (mm) and a_s (m/s^2) against t (s), two panels sharing the time axis.
 * @p t, @p xs (m), @p as (m/s^2): n values each.
 */
int hd_fig_time_history(const char *path, const hd_fig_opts *o, const double *t, const double *xs,
                        const double *as, size_t n, char *err, size_t errlen);

/**
 * Phase plane: (x_s mm, v_s mm/s), and with @p wheel also (x_u mm, v_u mm/s) in a second
 * panel beside it. @p x: n rows of [x_s, v_s, x_u, v_u] (row-major, SI).
 */
int hd_fig_phase(const char *path, const hd_fig_opts *o, const double *x, size_t n, int wheel,
                 char *err, size_t errlen);

/**
 * Poincare map: (x_s mm, v_s mm/s) as points. @p x: n rows of [x_s, v_s, x_u, v_u] (SI).
 * With o->solver both axes span at least hd_fig_min_span() of the period tolerances
 * (hd_fig_period_tolerance), and with o->period > 0 as well a periodic set is labelled
 * inside the frame (hd_fig_orbit_label): a period-1 orbit is one dot, not round-off
 * spread over the frame.
 */
int hd_fig_poincare(const char *path, const hd_fig_opts *o, const double *x, size_t n, char *err,
                    size_t errlen);

/**
 * PSP diagram: PSP_k (mm) against the period index k = 0 .. n-1 (psp in m). With o->solver
 * the PSP axis spans at least hd_fig_min_span() of the displacement tolerance, and with
 * o->period > 0 a periodic PSP sequence is labelled (hd_fig_orbit_label, "PSP values").
 */
int hd_fig_psp(const char *path, const hd_fig_opts *o, const double *psp, size_t n, char *err,
               size_t errlen);

/**
 * Bifurcation diagram: Poincare samples of state component @p component (0 x_s, 1 v_s,
 * 2 x_u, 3 v_u; SI, shown in mm and mm/s) against the swept parameter @p value (in
 * the sweep's units: label it with o->xlabel, e.g. hd_param_info_get(p)->label).
 * n pairs, drawn as deduplicated dots: fast for millions of samples.
 */
int hd_fig_bifurcation(const char *path, const hd_fig_opts *o, const double *value, const double *y,
                       size_t n, int component, char *err, size_t errlen);

/**
 * PSP bifurcation: all recorded PSP_k (m, shown in mm) against the parameter (n pairs,
 * dots), with their per-point mean (@p nm pairs @p mvalue, @p mean; a line) on top.
 */
int hd_fig_psp_bifurcation(const char *path, const hd_fig_opts *o, const double *value,
                           const double *psp, size_t n, const double *mvalue, const double *mean,
                           size_t nm, char *err, size_t errlen);

/**
 * Two-parameter map of categories (motion types): cell (i, j) at x[i], y[j] has category
 * cat[j * nx + i] in [0, ncat) (negative: no data, left white), drawn in that category's
 * colour; the legend names the categories. Cell edges are halfway between neighbouring
 * values (grids need not be uniform). Known motion names get fixed colours: periodic blue,
 * quasiperiodic green, chaotic vermillion, unsettled yellow, diverged black, unknown and
 * invalid grey, and the classes of periodic motion "period 1" blue, "period 2" sky blue,
 * "period 3" reddish purple, "period 4" orange, "period > 4" dark blue; other names take
 * the palette in order.
 */
int hd_fig_map(const char *path, const hd_fig_opts *o, const double *x, size_t nx, const double *y,
               size_t ny, const int *cat, const char *const *names, size_t ncat, char *err,
               size_t errlen);

/**
 * Two-parameter map of a continuous value (e.g. the largest Lyapunov exponent, 1/s):
 * z[j * nx + i] at (x[i], y[j]), with a colour bar labelled @p zlabel. When z takes both
 * signs the scale diverges at 0 (blue below, white at 0, vermillion above, each side
 * stretched over its own range, so a small positive exponent stands out); otherwise a
 * sequential light-to-dark blue. Non-finite z: no value, drawn light grey with dark grey
 * hatching (distinct from every colour of the scale, its near-white end included).
 * o->cell_mark: a black cross over the flagged cells.
 */
int hd_fig_map_values(const char *path, const hd_fig_opts *o, const double *x, size_t nx,
                      const double *y, size_t ny, const double *z, const char *zlabel, char *err,
                      size_t errlen);

/** Most panels of hd_fig_stack(). */
#define HD_FIG_MAX_PANELS 4

/** One panel of hd_fig_stack(): its series, y label, and horizontal reference lines. */
typedef struct hd_fig_panel {
  const char *ylabel;         /**< y axis label with unit */
  const hd_fig_series *s;     /**< series (as hd_fig_xy) */
  size_t ns;                  /**< of them (1 .. HD_FIG_MAX_SERIES) */
  const double *hlines;       /**< nh y values of reference lines (grey, dashed), or NULL */
  const char *const *hlabels; /**< nh + 1 names of the intervals the lines bound, from
                                   below the first line to above the last (increasing
                                   hlines), written at the right in the middle of each
                                   interval's visible part where a line of text fits; NULL
                                   or a NULL entry: none */
  size_t nh;                  /**< reference lines; those outside the y range are left out
                                   (they do not widen it: ylo, yhi do) */
  double ylo, yhi;            /**< the y range covers at least [ylo, yhi] besides the data
                                   (NaN: the data alone) */
  int legend;                 /**< 1: this panel carries the legend of its named series */
} hd_fig_panel;

/**
 * Panels stacked from top to bottom (at most HD_FIG_MAX_PANELS), sharing the x axis (its
 * range: all panels' data, or o->xmin/xmax; its numbers and o->xlabel under the bottom
 * panel), each with its own y range from its data and its own y label; the title block
 * above the top panel. E.g. a_rms, a_w and VDV against speed, with the comfort categories'
 * boundaries as reference lines on the a_w panel.
 * @return as hd_fig_xy (also HD_EINVAL for 0 or too many panels, or a panel without a
 *         finite point).
 */
int hd_fig_stack(const char *path, const hd_fig_opts *o, const hd_fig_panel *pn, size_t np,
                 char *err, size_t errlen);

/* ---- the single-point commands' figures (simulate, phase, poincare, psp) ------------ */

/**
 * A bounded series of (x, y) points for a figure. When it holds @c cap points it drops
 * every other one and keeps only every 2nd following point, and so on: memory stays
 * bounded whatever the run length, and the figure keeps an even coverage.
 */
typedef struct hd_series {
  double *x, *y;
  size_t n, cap;
  size_t stride; /**< keep one point of every @c stride pushed */
  size_t skip;   /**< pushes since the last kept point */
} hd_series;

/** Allocate room for @p cap points (cap >= 2). @return HD_OK or HD_ENOMEM. */
int hd_series_init(hd_series *s, size_t cap);
/** Add a point. */
void hd_series_push(hd_series *s, double x, double y);
/** Release; safe on a zeroed or freed series. */
void hd_series_free(hd_series *s);

/** How the plain x-y figure (HD_PLOT_XY) draws its series. */
typedef enum hd_plot_style {
  HD_PLOT_LINE = 0,
  HD_PLOT_POINTS = 1
} hd_plot_style;

/** What an hd_figure shows; each kind is drawn by its typed figure (hd_fig_*). */
typedef enum hd_plot_kind {
  HD_PLOT_XY = 0,       /**< series as given, SI, one panel (hd_fig_xy) */
  HD_PLOT_TIME = 1,     /**< series (t, x_s) and series2 (t, a_s): hd_fig_time_history */
  HD_PLOT_PHASE = 2,    /**< series (x_s, v_s): hd_fig_phase, body panel */
  HD_PLOT_POINCARE = 3, /**< samples (rows of 4, SI), or else series (x_s, v_s):
                             hd_fig_poincare */
  HD_PLOT_PSP = 4       /**< samples (PSP_k, m, dim 1), or else series (k, PSP_k):
                             hd_fig_psp */
} hd_plot_kind;

/** One figure of a single-point command. Zero-initialise, then fill. */
typedef struct hd_figure {
  const char *title;
  const char *xlabel;       /**< NULL: the typed figure's label */
  const char *ylabel;       /**< NULL: the typed figure's label */
  hd_plot_style style;      /**< HD_PLOT_XY only */
  const hd_series *series;  /**< the points (thinned when long) */
  int kind;                 /**< hd_plot_kind */
  const hd_series *series2; /**< HD_PLOT_TIME: (t, a_s) pushed with series */
  const char *subtitle;     /**< the parameters and the engine (hd_fig_describe), or NULL */
  const hd_solver_config *solver; /**< the engine that ran (axis floors, period label) */
  double period;            /**< excitation period T, s */
  int max_period;           /**< period label: longest period (0: HD_MAX_PERIOD_DEFAULT) */
  const double *samples;    /**< HD_PLOT_POINCARE / PSP: every sample, unthinned, for the
                                 period label (rows of 4 / single values), or NULL */
  size_t nsamples;          /**< of them */
  long total;               /**< samples the run produced (> nsamples: the label says
                                 "the first nsamples of total") */
} hd_figure;

/** 1 if @p path ends in .png, .svg or .pdf (case-insensitive), else 0. */
int hd_plot_format_ok(const char *path);

/**
 * Check before a run that @p path can take a figure: known extension, PLplot device
 * installed, temporary creatable in its directory (created and removed again).
 * @return HD_OK, HD_EINVAL (extension) or HD_EIO, with a message.
 */
int hd_plot_check(const char *path, char *err, size_t errlen);

/**
 * Draw @p fig into @p path with the typed figure of its kind, in the figures' one style
 * (mm, the subtitle, the accuracy floors). Written atomically.
 * @return HD_OK, HD_EINVAL (unknown extension, empty series), HD_EIO, with a message
 *         starting "--plot PATH: ".
 */
int hd_plot_write(const hd_figure *fig, const char *path, char *err, size_t errlen);

/** Take / release the process-wide PLplot lock (for other code that calls PLplot). */
void hd_fig_lock(void);
void hd_fig_unlock(void);

#ifdef __cplusplus
}
#endif
#endif
