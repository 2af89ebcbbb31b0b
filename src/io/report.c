/*
 * report.c - the report builder: blocks in memory, rendered as Markdown and as one
 * self-contained HTML file (PNG figures embedded as base64 data URIs, RFC 4648).
 */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "humpdyn/io.h"
#include "humpdyn/report.h"

enum { B_HEAD, B_PARA, B_CODE, B_TABLE, B_ROW, B_FIG, B_BANNER };

typedef struct block {
  int kind, level;
  size_t ncols;
  char **cells; /* B_TABLE: headers; B_ROW: cells; B_FIG: png, svg, caption */
  char *text;   /* B_HEAD, B_PARA, B_CODE, B_BANNER */
} block;

struct hd_report {
  char *title;
  block *b;
  size_t n, cap;
  size_t table_cols; /* columns of the table being built */
  int oom;
};

static char *dupstr(const char *s) {
  if (!s) return NULL;
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

static char *vformat(const char *fmt, va_list ap) {
  va_list aq;
  va_copy(aq, ap);
  int n = vsnprintf(NULL, 0, fmt, aq);
  va_end(aq);
  if (n < 0) return NULL;
  char *s = malloc((size_t)n + 1);
  if (s) vsnprintf(s, (size_t)n + 1, fmt, ap);
  return s;
}

static block *push(hd_report *r, int kind) {
  if (r->oom) return NULL;
  if (r->n == r->cap) {
    size_t nc = r->cap ? 2 * r->cap : 64;
    block *nb = realloc(r->b, nc * sizeof *nb);
    if (!nb) {
      r->oom = 1;
      return NULL;
    }
    r->b = nb;
    r->cap = nc;
  }
  block *b = &r->b[r->n++];
  memset(b, 0, sizeof *b);
  b->kind = kind;
  return b;
}

static char **dup_cells(hd_report *r, size_t n, const char *const *src) {
  char **c = calloc(n, sizeof *c);
  if (!c) {
    r->oom = 1;
    return NULL;
  }
  for (size_t i = 0; i < n; ++i) {
    c[i] = dupstr(src[i] ? src[i] : "");
    if (!c[i]) r->oom = 1;
  }
  return c;
}

hd_report *hd_report_alloc(const char *title) {
  hd_report *r = calloc(1, sizeof *r);
  if (!r) return NULL;
  r->title = dupstr(title ? title : "");
  if (!r->title) {
    free(r);
    return NULL;
  }
  return r;
}

void hd_report_free(hd_report *r) {
  if (!r) return;
  for (size_t i = 0; i < r->n; ++i) {
    block *b = &r->b[i];
    free(b->text);
    if (b->cells)
      for (size_t j = 0; j < b->ncols; ++j) free(b->cells[j]);
    free(b->cells);
  }
  free(r->b);
  free(r->title);
  free(r);
}

/* A text block of @p kind (heading level @p level), its text formatted from @p fmt. */
static void push_text(hd_report *r, int kind, int level, const char *fmt, va_list ap) {
  block *b = push(r, kind);
  if (!b) return;
  b->level = level;
  b->text = vformat(fmt, ap);
  if (!b->text) r->oom = 1;
}

void hd_report_heading(hd_report *r, int level, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  push_text(r, B_HEAD, level < 2 ? 2 : level > 4 ? 4 : level, fmt, ap);
  va_end(ap);
}

void hd_report_para(hd_report *r, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  push_text(r, B_PARA, 0, fmt, ap);
  va_end(ap);
}

void hd_report_banner(hd_report *r, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  push_text(r, B_BANNER, 0, fmt, ap);
  va_end(ap);
}



void hd_report_code(hd_report *r, const char *text) {
  block *b = push(r, B_CODE);
  if (!b) return;
  b->text = dupstr(text);
  if (!b->text) r->oom = 1;
}

void hd_report_table(hd_report *r, size_t ncols, const char *const *headers) {
  block *b = push(r, B_TABLE);
  if (!b) return;
  b->ncols = ncols;
  b->cells = dup_cells(r, ncols, headers);
  r->table_cols = ncols;
}

void hd_report_row(hd_report *r, const char *const *cells) {
  block *b = push(r, B_ROW);
  if (!b) return;
  b->ncols = r->table_cols;
  b->cells = dup_cells(r, r->table_cols, cells);
}

void hd_report_figure(hd_report *r, const char *png, const char *svg, const char *caption) {
  block *b = push(r, B_FIG);
  if (!b) return;
  const char *c[3] = {png, svg ? svg : "", caption};
  b->ncols = 3;
  b->cells = dup_cells(r, 3, c);
}

/* ---- rendering ---------------------------------------------------------------------- */

static void md_cell(FILE *fp, const char *s) {
  for (; *s; ++s) {
    if (*s == '|') fputs("\\|", fp);
    else if (*s == '\n') fputc(' ', fp);
    else fputc(*s, fp);
  }
}

static void render_md(const hd_report *r, FILE *fp) {
  fprintf(fp, "# %s\n\n", r->title);
  for (size_t i = 0; i < r->n; ++i) {
    const block *b = &r->b[i];
    switch (b->kind) {
    case B_HEAD:
      fprintf(fp, "%.*s %s\n\n", b->level, "####", b->text);
      break;
    case B_PARA:
      fprintf(fp, "%s\n\n", b->text);
      break;
    case B_CODE:
      fprintf(fp, "```\n%s\n```\n\n", b->text);
      break;
    case B_BANNER: /* a block quote, bold, one line (a newline would end the quote) */
      fputs("> **", fp);
      md_cell(fp, b->text);
      fputs("**\n\n", fp);
      break;
    case B_TABLE:
    case B_ROW:
      fputc('|', fp);
      for (size_t j = 0; j < b->ncols; ++j) {
        fputc(' ', fp);
        md_cell(fp, b->cells[j]);
        fputs(" |", fp);
      }
      fputc('\n', fp);
      if (b->kind == B_TABLE) {
        fputc('|', fp);
        for (size_t j = 0; j < b->ncols; ++j) fputs("---|", fp);
        fputc('\n', fp);
      }
      if (i + 1 == r->n || r->b[i + 1].kind != B_ROW) fputc('\n', fp);
      break;
    case B_FIG:
      fprintf(fp, "![%s](%s)\n\n*%s*", b->cells[2], b->cells[0], b->cells[2]);
      if (b->cells[1][0]) fprintf(fp, " ([SVG](%s))", b->cells[1]);
      fputs("\n\n", fp);
      break;
    default:
      break;
    }
  }
}

static void html_text(FILE *fp, const char *s) {
  for (; *s; ++s) {
    switch (*s) {
    case '<': fputs("&lt;", fp); break;
    case '>': fputs("&gt;", fp); break;
    case '&': fputs("&amp;", fp); break;
    case '"': fputs("&quot;", fp); break;
    default: fputc(*s, fp);
    }
  }
}

static int base64_file(FILE *out, const char *path) {
  static const char tab[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  FILE *in = fopen(path, "rb");
  if (!in) return -1;
  unsigned char buf[3];
  size_t n;
  while ((n = fread(buf, 1, 3, in)) > 0) {
    unsigned v = (unsigned)buf[0] << 16 | (n > 1 ? (unsigned)buf[1] << 8 : 0u) |
                 (n > 2 ? (unsigned)buf[2] : 0u);
    fputc(tab[(v >> 18) & 63], out);
    fputc(tab[(v >> 12) & 63], out);
    fputc(n > 1 ? tab[(v >> 6) & 63] : '=', out);
    fputc(n > 2 ? tab[v & 63] : '=', out);
  }
  int bad = ferror(in);
  fclose(in);
  return bad ? -1 : 0;
}

static int render_html(const hd_report *r, const char *dir, FILE *fp, char *err, size_t len) {
  fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>", fp);
  html_text(fp, r->title);
  fputs("</title>\n<style>\n"
        "body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;"
        "line-height:1.45;color:#111}\n"
        "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #aaa;"
        "padding:.25em .6em;text-align:left;vertical-align:top}th{background:#eee}\n"
        "figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}"
        "figcaption{font-style:italic}pre{background:#f4f4f4;padding:.6em;overflow-x:auto}\n"
        ".banner{border:2px solid #b35900;background:#fff3e0;padding:.6em 1em;margin:1em 0}\n"
        "</style></head><body>\n<h1>",
        fp);
  html_text(fp, r->title);
  fputs("</h1>\n", fp);
  for (size_t i = 0; i < r->n; ++i) {
    const block *b = &r->b[i];
    switch (b->kind) {
    case B_HEAD:
      fprintf(fp, "<h%d>", b->level);
      html_text(fp, b->text);
      fprintf(fp, "</h%d>\n", b->level);
      break;
    case B_PARA:
      fputs("<p>", fp);
      html_text(fp, b->text);
      fputs("</p>\n", fp);
      break;
    case B_BANNER:
      fputs("<div class=\"banner\" role=\"note\"><strong>", fp);
      html_text(fp, b->text);
      fputs("</strong></div>\n", fp);
      break;
    case B_CODE:
      fputs("<pre>", fp);
      html_text(fp, b->text);
      fputs("</pre>\n", fp);
      break;
    case B_TABLE:
    case B_ROW: {
      const char *tag = b->kind == B_TABLE ? "th" : "td";
      if (b->kind == B_TABLE) fputs("<table>\n", fp);
      fputs("<tr>", fp);
      for (size_t j = 0; j < b->ncols; ++j) {
        fprintf(fp, "<%s>", tag);
        html_text(fp, b->cells[j]);
        fprintf(fp, "</%s>", tag);
      }
      fputs("</tr>\n", fp);
      if (i + 1 == r->n || r->b[i + 1].kind != B_ROW) fputs("</table>\n", fp);
      break;
    }
    case B_FIG: {
      size_t need = strlen(dir) + strlen(b->cells[0]) + 2;
      char *path = malloc(need);
      if (!path) {
        snprintf(err, len, "report: out of memory");
        return -1;
      }
      snprintf(path, need, "%s/%s", dir, b->cells[0]);
      fputs("<figure><img alt=\"", fp);
      html_text(fp, b->cells[2]);
      fputs("\" src=\"data:image/png;base64,", fp);
      int rc = base64_file(fp, path);
      free(path);
      if (rc) {
        snprintf(err, len, "report: cannot read figure %s/%s: %s", dir, b->cells[0],
                 strerror(errno));
        return -1;
      }
      fputs("\"><figcaption>", fp);
      html_text(fp, b->cells[2]);
      if (b->cells[1][0]) {
        fputs(" (<a href=\"", fp);
        html_text(fp, b->cells[1]);
        fputs("\">SVG</a>)", fp);
      }
      fputs("</figcaption></figure>\n", fp);
      break;
    }
    default:
      break;
    }
  }
  fputs("</body></html>\n", fp);
  return 0;
}

static char *join(const char *dir, const char *name) {
  size_t need = strlen(dir) + strlen(name) + 2;
  char *p = malloc(need);
  if (p) snprintf(p, need, "%s/%s", dir, name);
  return p;
}

int hd_report_write(const hd_report *r, const char *dir, const char *md_name,
                    const char *html_name, char *err, size_t errlen) {
  if (r->oom) {
    snprintf(err, errlen, "report: out of memory while building the report");
    return -1;
  }
  char *md = join(dir, md_name), *html = join(dir, html_name);
  int rc = -1;
  hd_outfile f;
  memset(&f, 0, sizeof f);
  if (!md || !html) {
    snprintf(err, errlen, "report: out of memory");
    goto done;
  }
  if (hd_outfile_open(&f, md, "report", err, errlen) != 0) goto done;
  render_md(r, f.fp);
  if (hd_outfile_commit(&f, "report", err, errlen) != 0) goto done;
  if (hd_outfile_open(&f, html, "report", err, errlen) != 0) goto done;
  if (render_html(r, dir, f.fp, err, errlen) != 0) {
    hd_outfile_abort(&f);
    goto done;
  }
  if (hd_outfile_commit(&f, "report", err, errlen) != 0) goto done;
  rc = 0;
done:
  free(md);
  free(html);
  return rc;
}
