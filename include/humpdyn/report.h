/**
 * @file report.h
 * @brief A small document builder that writes the same report as Markdown and as a
 *        self-contained HTML page (figures embedded as base64 data URIs).
 *
 * Blocks are kept in memory in order (headings, paragraphs, tables, figures, code) and
 * rendered when written. Text is plain: HTML special characters are escaped; in
 * Markdown, table cells have their '|' escaped. Files are written atomically (a
 * temporary renamed on success). I/O layer: not part of the numerical core.
 */
#ifndef HUMPDYN_REPORT_H
#define HUMPDYN_REPORT_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct hd_report hd_report;

/** New report with a title (level-1 heading). NULL when out of memory. */
hd_report *hd_report_alloc(const char *title);
/** Free; NULL is a no-op. */
void hd_report_free(hd_report *r);

/** Heading of @p level 2..4. */
void hd_report_heading(hd_report *r, int level, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/** A paragraph. */
void hd_report_para(hd_report *r, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/**
 * A banner: a paragraph set apart from the text (Markdown: a block quote in bold; HTML: a
 * framed box, role "note"), for what a reader must see first, e.g. that a run cannot
 * decide what the report judges.
 */
void hd_report_banner(hd_report *r, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/** A preformatted block (monospace, no wrapping). */
void hd_report_code(hd_report *r, const char *text);

/** Start a table with @p ncols columns and their headers (copied). */
void hd_report_table(hd_report *r, size_t ncols, const char *const *headers);
/** Add a row of @p ncols cells (copied) to the table just started. */
void hd_report_row(hd_report *r, const char *const *cells);

/**
 * A figure: @p png is the path of a PNG relative to the report's directory (embedded
 * in the HTML, linked in the Markdown); @p svg (may be NULL) a vector version linked
 * beside it; @p caption a one-line caption.
 */
void hd_report_figure(hd_report *r, const char *png, const char *svg, const char *caption);

/**
 * Write DIR/MD_NAME and DIR/HTML_NAME. @return 0, or -1 with a one-line message in
 * @p err (out of memory while building, a missing figure file, an I/O error).
 */
int hd_report_write(const hd_report *r, const char *dir, const char *md_name,
                    const char *html_name, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
