/**
 * @file summary.h
 * @brief JSON summaries of a run: parameters, derived quantities, results and their tables (part of humpdyn/io.h).
 */
#ifndef HUMPDYN_SUMMARY_H
#define HUMPDYN_SUMMARY_H

#include <stddef.h>
#include "humpdyn/settings.h"
#include "humpdyn/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------------------ */
/* JSON summary                                                                          */
/* ------------------------------------------------------------------------------------ */

/** A JSON summary under construction (opaque; jansson inside). */
typedef struct hd_summary hd_summary;
/** A JSON table of rows (below). */
typedef struct hd_summary_table hd_summary_table;

/**
 * Start a summary: program, version, command, all parameters (from the key table),
 * the road in SI, the derived quantities of @p m (f, T, phi, L, delta_s, delta_u) and
 * the solver settings. @p m may be NULL (no derived section). Returns NULL on ENOMEM.
 */
hd_summary *hd_summary_alloc(const char *command, const hd_settings *s, const hd_model *m);

/** Free; NULL is a no-op. */
void hd_summary_free(hd_summary *j);

/** Record a run's outcome: status, t reached, final state and solver statistics. */
int hd_summary_set_run(hd_summary *j, const hd_run_result *res);

/** Add results.<key> = number (non-finite values become null). */
int hd_summary_result_double(hd_summary *j, const char *key, double v);
/** Add results.<key> = integer. */
int hd_summary_result_long(hd_summary *j, const char *key, long v);
/** Add results.<key> = a JSON boolean (@p v 0: false, > 0: true, < 0: null, no value). */
int hd_summary_result_bool(hd_summary *j, const char *key, int v);
/** Add results.<key> = string. */
int hd_summary_result_text(hd_summary *j, const char *key, const char *v);
/** Add results.<key> = an array of the @p n strings of @p v. */
int hd_summary_result_texts(hd_summary *j, const char *key, const char *const *v, size_t n);

/**
 * A table for a JSON summary: the rows of a CSV output, collected field by field as they
 * are written (the same values, the same column names), to be put into the summary with
 * hd_summary_result_table(). At most @p max_rows rows are kept; past that only the rows
 * are counted. Opaque; jansson inside.
 */

/** New table with @p ncols columns (names copied). NULL on ENOMEM. */
hd_summary_table *hd_summary_table_alloc(const char *const *cols, size_t ncols, long max_rows);
/** Free; NULL is a no-op. */
void hd_summary_table_free(hd_summary_table *t);
/** The next field of the current row: a number (non-finite: null), an integer, a text
 *  (NULL or empty: null). A field past the last column is ignored. */
void hd_summary_table_num(hd_summary_table *t, double v);
void hd_summary_table_long(hd_summary_table *t, long v);
void hd_summary_table_text(hd_summary_table *t, const char *v);
/** A JSON boolean field (its CSV twin writes true / false). */
void hd_summary_table_bool(hd_summary_table *t, int v);
/** End the current row. @return HD_OK or HD_ENOMEM (the table is then unusable). */
int hd_summary_table_end_row(hd_summary_table *t);
/** Rows ended so far (kept or only counted). */
long hd_summary_table_rows(const hd_summary_table *t);

/**
 * Add results.<key>_columns (the column names), results.<key>_rows (the count) and either
 * results.<key> = [{column: value, ...}, ...] (every row, in order) when there were at
 * most max_rows rows, or results.<key>_file = @p file (the CSV that holds them; NULL:
 * null) when there were more.
 */
int hd_summary_result_table(hd_summary *j, const char *key, const hd_summary_table *t,
                            const char *file);

/** Write the JSON text (and a final newline) to @p fp. @return HD_OK or HD_EIO. */
int hd_summary_dump(const hd_summary *j, FILE *fp);

/** Write atomically to @p path ("-": stdout). @return HD_OK or HD_EIO with a message. */
int hd_summary_write(const hd_summary *j, const char *path, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
