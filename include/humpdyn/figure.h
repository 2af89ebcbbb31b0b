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
 * Text may use PLplot's escapes: `#d...#u` subscript, `#u...#d` superscript, `#gf` phi,
 * and UTF-8. Data arrays are SI unless a function says otherwise; the typed figures scale
 * displacements to mm for display.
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
/** Most series in one panel. */
#define HD_FIG_MAX_SERIES 16

/** One data series. Points with a non-finite coordinate are skipped. */
typedef struct hd_fig_series {
  const char *name;    /**< legend text; NULL: not in the legend */
  const double *x, *y; /**< n values each, `stride` doubles apart */
  size_t n;
  size_t stride; /**< values apart (0, 1: contiguous; 4: rows of a Poincare array) */
  int style;     /**< hd_fig_style */
  int color;     /**< palette index, -1: the next unused one */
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
} hd_fig_opts;

/** Defaults: no title, automatic labels and ranges, 1200 x 900, legend placed automatically. */
void hd_fig_opts_default(hd_fig_opts *o);

/**
 * A one-line description of a configuration for subtitles, e.g.
 * "H = 5 mm, S = 500 mm, S0 = 500 mm (phi = 50 %), V = 50 km/h; dop853 rtol 1e-10,
 * transient 500, record 100". @p speed_too 0 leaves V out (for sweeps over speed);
 * @p sc and @p spec may be NULL. Returns @p buf.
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
 * Phase plane: (x_s mm, v_s m/s), and with @p wheel also (x_u mm, v_u m/s) in a second
 * panel beside it. @p x: n rows of [x_s, v_s, x_u, v_u] (row-major, SI).
 */
int hd_fig_phase(const char *path, const hd_fig_opts *o, const double *x, size_t n, int wheel,
                 char *err, size_t errlen);

/** Poincare map: (x_s mm, v_s m/s) as points. @p x: n rows of [x_s, v_s, x_u, v_u]. */
int hd_fig_poincare(const char *path, const hd_fig_opts *o, const double *x, size_t n, char *err,
                    size_t errlen);

/** PSP diagram: PSP_k (mm) against the period index k = 0 .. n-1 (psp in m). */
int hd_fig_psp(const char *path, const hd_fig_opts *o, const double *psp, size_t n, char *err,
               size_t errlen);

/**
 * Bifurcation diagram: Poincare samples of state component @p component (0 x_s, 1 v_s,
 * 2 x_u, 3 v_u; SI, displacements shown in mm) against the swept parameter @p value (in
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
 * sequential light-to-dark blue. Non-finite z: no data (white).
 */
int hd_fig_map_values(const char *path, const hd_fig_opts *o, const double *x, size_t nx,
                      const double *y, size_t ny, const double *z, const char *zlabel, char *err,
                      size_t errlen);

/** Take / release the process-wide PLplot lock (for other code that calls PLplot). */
void hd_fig_lock(void);
void hd_fig_unlock(void);

#ifdef __cplusplus
}
#endif
#endif
