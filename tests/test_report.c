/*
 * test_report.c - the Markdown/HTML report builder.
 *
 * Compares: the rendered files with what was put in (headings, escaped text, tables,
 * figure links); the embedded base64 figure decodes back to the PNG's bytes (RFC 4648
 * decoding written here independently of the encoder); a banner's place and markup, and
 * its absence from a report without one.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "humpdyn/report.h"

static char *slurp(const char *path, size_t *len) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *b = malloc((size_t)n + 1);
  size_t got = fread(b, 1, (size_t)n, f);
  fclose(f);
  b[got] = 0;
  if (len) *len = got;
  return b;
}

static int b64val(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

static void test_report_roundtrip(void **state) {
  (void)state;
  char dir[] = "/tmp/hd-report-XXXXXX";
  assert_non_null(mkdtemp(dir));
  /* a fake "PNG": arbitrary bytes of a length that is not a multiple of 3 */
  unsigned char png[100];
  for (int i = 0; i < 100; ++i) png[i] = (unsigned char)(i * 37 + 11);
  char path[256];
  snprintf(path, sizeof path, "%s/fig.png", dir);
  FILE *f = fopen(path, "wb");
  fwrite(png, 1, sizeof png, f);
  fclose(f);

  hd_report *r = hd_report_alloc("Title <A&B>");
  hd_report_heading(r, 2, "Claim %d", 1);
  hd_report_para(r, "x < y & \"z\"");
  const char *h[] = {"a", "b|c"};
  hd_report_table(r, 2, h);
  const char *c1[] = {"1", "2"};
  hd_report_row(r, c1);
  hd_report_figure(r, "fig.png", "fig.svg", "Fig. 1");
  hd_report_code(r, "code <here>");
  char err[256] = "";
  assert_int_equal(hd_report_write(r, dir, "r.md", "r.html", err, sizeof err), 0);
  hd_report_free(r);

  snprintf(path, sizeof path, "%s/r.md", dir);
  char *md = slurp(path, NULL);
  assert_non_null(md);
  assert_non_null(strstr(md, "# Title <A&B>\n"));
  assert_non_null(strstr(md, "## Claim 1\n"));
  assert_non_null(strstr(md, "| a | b\\|c |\n|---|---|\n| 1 | 2 |\n"));
  assert_non_null(strstr(md, "![Fig. 1](fig.png)"));
  assert_non_null(strstr(md, "[SVG](fig.svg)"));

  snprintf(path, sizeof path, "%s/r.html", dir);
  char *html = slurp(path, NULL);
  assert_non_null(html);
  assert_non_null(strstr(html, "<h1>Title &lt;A&amp;B&gt;</h1>"));
  assert_non_null(strstr(html, "<p>x &lt; y &amp; &quot;z&quot;</p>"));
  assert_non_null(strstr(html, "<th>b|c</th>"));
  assert_non_null(strstr(html, "<pre>code &lt;here&gt;</pre>"));
  assert_non_null(strstr(html, "</html>"));
  /* decode the data URI and compare with the file's bytes */
  const char *p = strstr(html, "data:image/png;base64,");
  assert_non_null(p);
  p += strlen("data:image/png;base64,");
  unsigned char out[200];
  size_t n = 0;
  while (p[0] && p[0] != '"') {
    int v[4];
    for (int i = 0; i < 4; ++i) v[i] = p[i] == '=' ? 0 : b64val(p[i]);
    for (int i = 0; i < 4; ++i) assert_true(v[i] >= 0);
    unsigned w = (unsigned)v[0] << 18 | (unsigned)v[1] << 12 | (unsigned)v[2] << 6 | (unsigned)v[3];
    out[n++] = (unsigned char)(w >> 16);
    if (p[2] != '=') out[n++] = (unsigned char)(w >> 8);
    if (p[3] != '=') out[n++] = (unsigned char)w;
    p += 4;
  }
  assert_int_equal(n, sizeof png);
  assert_memory_equal(out, png, sizeof png);
  free(md);
  free(html);

  /* a missing figure is an error with a message, and no HTML is left behind */
  r = hd_report_alloc("x");
  hd_report_figure(r, "missing.png", NULL, "none");
  assert_int_equal(hd_report_write(r, dir, "s.md", "s.html", err, sizeof err), -1);
  assert_non_null(strstr(err, "missing.png"));
  hd_report_free(r);
  snprintf(path, sizeof path, "%s/s.html", dir);
  assert_int_equal(access(path, F_OK), -1);
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  assert_int_equal(system(cmd), 0);
}

/* A banner: right after the title, a bold block quote on one line in Markdown, a framed
 * note in HTML, escaped; a report without one has neither. */
static void test_report_banner(void **state) {
  (void)state;
  char dir[] = "/tmp/hd-report-XXXXXX";
  assert_non_null(mkdtemp(dir));
  char path[256], err[256] = "";
  hd_report *r = hd_report_alloc("T");
  hd_report_banner(r, "Quick run: %d of %d <points> & more", 119, 155);
  hd_report_para(r, "body");
  assert_int_equal(hd_report_write(r, dir, "b.md", "b.html", err, sizeof err), 0);
  hd_report_free(r);
  snprintf(path, sizeof path, "%s/b.md", dir);
  char *md = slurp(path, NULL);
  assert_non_null(md);
  assert_string_equal(md, "# T\n\n> **Quick run: 119 of 155 <points> & more**\n\nbody\n\n");
  snprintf(path, sizeof path, "%s/b.html", dir);
  char *html = slurp(path, NULL);
  assert_non_null(html);
  const char *want = "<h1>T</h1>\n<div class=\"banner\" role=\"note\"><strong>Quick run: 119 of "
                     "155 &lt;points&gt; &amp; more</strong></div>\n<p>body</p>";
  assert_non_null(strstr(html, want));
  assert_non_null(strstr(html, ".banner{")); /* the style it is framed with */
  free(md);
  free(html);

  r = hd_report_alloc("T");
  hd_report_para(r, "body");
  assert_int_equal(hd_report_write(r, dir, "n.md", "n.html", err, sizeof err), 0);
  hd_report_free(r);
  snprintf(path, sizeof path, "%s/n.md", dir);
  md = slurp(path, NULL);
  assert_string_equal(md, "# T\n\nbody\n\n");
  snprintf(path, sizeof path, "%s/n.html", dir);
  html = slurp(path, NULL);
  assert_null(strstr(html, "<div class=\"banner\""));
  free(md);
  free(html);
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  assert_int_equal(system(cmd), 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_report_roundtrip),
                                     cmocka_unit_test(test_report_banner)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
