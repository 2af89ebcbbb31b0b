/**
 * @file csv.h
 * @brief The one CSV writer and the number formats of the outputs (part of humpdyn/io.h).
 */
#ifndef HUMPDYN_CSV_H
#define HUMPDYN_CSV_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------------------ */
/* CSV                                                                                   */
/* ------------------------------------------------------------------------------------ */

/** A JSON table of rows (humpdyn/summary.h). */
typedef struct hd_summary_table hd_summary_table;


/**
 * The one CSV writer: a row built field by field and written in one fwrite at its end
 * (or when it outgrows the buffer). A non-finite number is an empty field; a text is
 * quoted when it holds , " or a newline; every field also goes to @c tab when one is
 * given (the --json table of a sweep holds what its CSV holds). The functions below that
 * refuse non-finite values (hd_csv_row, hd_csv_kv_double) check before they write.
 */
typedef struct hd_csv_writer {
  FILE *fp;
  hd_summary_table *tab; /**< NULL, or the table that gets every field too */
  int n;                 /**< fields written in this row */
  int bad;               /**< a write failed */
  size_t len;            /**< bytes in buf */
  char buf[512];
} hd_csv_writer;

/** Start a row on @p fp (and in @p tab, NULL: none). */
void hd_csv_begin(hd_csv_writer *c, FILE *fp, hd_summary_table *tab);
/** A number, "%.17g" (hd_format_g17), empty when not finite. */
void hd_csv_num(hd_csv_writer *c, double v);
/** A parameter value: the shortest text that reads back exactly (hd_format_shortest, "58.6"
 *  rather than "58.600000000000001"), empty when not finite. */
void hd_csv_value(hd_csv_writer *c, double v);
void hd_csv_long(hd_csv_writer *c, long v);
/** A text, quoted when it holds , " or a newline (a table: empty text is null). */
void hd_csv_text(hd_csv_writer *c, const char *s);
/** true / false (a table: a JSON boolean). */
void hd_csv_bool(hd_csv_writer *c, int v);
/** End the row. @return 0, or -1 when a write failed (errno says why). */
int hd_csv_end(hd_csv_writer *c);

/** The shortest "%.15g", "%.16g" or "%.17g" of @p v that reads back exactly, into @p buf
 *  (@p len bytes, at least 32). @return its length. */
size_t hd_format_shortest(char *buf, size_t len, double v);

/** Write the header line `c0,c1,...`. @return HD_OK or HD_EIO. */
int hd_csv_header(FILE *fp, const char *const *cols, size_t n);

/** Bytes hd_format_g17 may write, the terminating NUL included. */
#define HD_G17_BUF 32

/**
 * Write @p v into @p buf (HD_G17_BUF bytes) exactly as snprintf's "%.17g" would (17
 * significant digits, correctly rounded: round-trip exact), several times faster for
 * magnitudes from 1e-11 to 1e17 (an exact integer path; other values go to snprintf).
 * @return the length written (without the NUL).
 */
size_t hd_format_g17(char *buf, double v);

/**
 * Write one row of doubles with "%.17g" (round-trip exact; hd_format_g17).
 * @return HD_OK, HD_EINVAL if a value is not finite (nothing written: the CSV never
 *         holds NaN or inf), HD_EIO on a write error.
 */
int hd_csv_row(FILE *fp, const double *v, size_t n);

/** Write a `key,value` row with a double value ("%.17g"). Non-finite: HD_EINVAL. */
int hd_csv_kv_double(FILE *fp, const char *key, double v);

/** Write a `key,value` row with a text value (quoted if it holds , " or newline). */
int hd_csv_kv_text(FILE *fp, const char *key, const char *v);

#ifdef __cplusplus
}
#endif
#endif
