/*
 * hd_bind.c - the binding core (hd_bind.h): one humpdyn command run in process.
 *
 * How: the pairs become the argv the CLI would get ({"poincare", "--speed=60", ...,
 * "--quiet"}), and the command's own main (cli/commands/cmd_*.c, found with cli_find_command) runs
 * with it, unchanged: the CLI's option parsing, defaults, checks, engine choice, sweep frame
 * and CSV writer. The cli sources are compiled into humpdyn_bind with hd_bind_shim.h
 * force-included, which sends --out (stdout) and --summary to memory streams of the
 * calling thread and stderr to a capture stream of the calling thread, and makes
 * sigaction a no-op. The CSV text the command wrote is then read back into the result:
 * numbers were written "%.17g" (parameter values: the shortest of %.15g..%.17g that reads
 * back exactly), so strtod gives back the very doubles the CLI computed.
 */
#include "hd_bind.h"

#include <errno.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "hd_bind_shim.h"
#include "humpdyn/io.h"
#include "humpdyn/status.h"

/* hd_bind_shim.h is force-included here too: this file wants the real names */
#undef stderr
#undef hd_outfile_open
#undef hd_outfile_commit
#undef hd_outfile_abort
#undef sigaction

/* ---- the calling thread's streams ------------------------------------------------------ */

typedef struct bind_ctx {
  FILE *err_fp; /* stderr of the cli code */
  char *err_buf;
  size_t err_len;
  FILE *out_fp; /* --out (stdout) */
  char *out_buf;
  size_t out_len;
  FILE *sum_fp; /* --summary (bifurcation, summary=true), or NULL */
  char *sum_buf;
  size_t sum_len;
} bind_ctx;

static _Thread_local bind_ctx *tl_ctx;

FILE *hd_bind_stderr(void) { return tl_ctx && tl_ctx->err_fp ? tl_ctx->err_fp : stderr; }

static int own_fp(const bind_ctx *c, const FILE *fp) {
  return c && fp && (fp == c->out_fp || fp == c->sum_fp);
}

int hd_bind_outfile_open(hd_outfile *f, const char *path, const char *what, char *err,
                         size_t errlen) {
  bind_ctx *c = tl_ctx;
  if (!c)
    return hd_outfile_open(f, path, what, err, errlen);
  memset(f, 0, sizeof *f);
  if (what && strcmp(what, "--out") == 0 && (!path || strcmp(path, "-") == 0)) {
    f->fp = c->out_fp; /* is_stdout 0: failures say "no output written", as for --out FILE */
    return HD_OK;
  }
  if (what && strcmp(what, "--summary") == 0 && c->sum_fp) {
    f->fp = c->sum_fp;
    return HD_OK;
  }
  snprintf(err, errlen, "%s: the binding writes no files", what ? what : "output");
  return HD_EIO;
}

int hd_bind_outfile_commit(hd_outfile *f, const char *what, char *err, size_t errlen) {
  if (!own_fp(tl_ctx, f->fp))
    return hd_outfile_commit(f, what, err, errlen);
  if (fflush(f->fp) != 0) {
    snprintf(err, errlen, "%s: out of memory", what);
    return HD_EIO;
  }
  f->fp = NULL; /* closed (and read) by hd_bind_run */
  return HD_OK;
}

void hd_bind_outfile_abort(hd_outfile *f) {
  if (!own_fp(tl_ctx, f->fp)) {
    hd_outfile_abort(f);
    return;
  }
  f->fp = NULL;
}

int hd_bind_sigaction(int sig, const struct sigaction *act, struct sigaction *old) {
  (void)sig;
  (void)act;
  if (old)
    memset(old, 0, sizeof *old);
  return 0;
}

/* ---- results --------------------------------------------------------------------------- */

void hd_bind_result_init(hd_bind_result *r) {
  if (r)
    memset(r, 0, sizeof *r);
}

void hd_bind_result_free(hd_bind_result *r) {
  if (!r)
    return;
  for (size_t j = 0; j < r->ncols; j++) {
    hd_bind_column *c = &r->cols[j];
    free(c->name);
    free(c->num);
    if (c->text)
      for (size_t i = 0; i < r->nrows; i++)
        free(c->text[i]);
    free(c->text);
  }
  free(r->cols);
  for (size_t i = 0; i < r->nscalars; i++) {
    free(r->scalars[i].name);
    free(r->scalars[i].text);
  }
  free(r->scalars);
  free(r->warning);
  memset(r, 0, sizeof *r);
}

static char *dup_str(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d)
    memcpy(d, s, n);
  return d;
}

static const char *const bind_commands[] = {
    "info",     "simulate", "poincare",    "phase", "psp",     "comfort", "classify",
    "lyapunov", "floquet",  "continue", "bifurcation", "map",   "regions", "basins", NULL};

const char *const *hd_bind_commands(void) { return bind_commands; }

/* ---- reading the CSV back -------------------------------------------------------------- */

typedef struct fields {
  char **f;
  size_t n, cap;
} fields;

static int fields_push(fields *fs, char *s) {
  if (fs->n == fs->cap) {
    size_t cap = fs->cap ? 2 * fs->cap : 64;
    char **f = realloc(fs->f, cap * sizeof *f);
    if (!f)
      return -1;
    fs->f = f;
    fs->cap = cap;
  }
  fs->f[fs->n++] = s;
  return 0;
}

/* Split @p buf (NUL-terminated, modified in place) into fields; @p ncols gets the number of
 * fields of the first line (the header). Quoted fields ("a,b", "" for ") are unquoted in
 * place. @return 0, -1 out of memory, -2 a ragged row. */
static int split_csv(char *buf, fields *fs, size_t *ncols) {
  char *p = buf;
  size_t in_row = 0;
  *ncols = 0;
  while (*p) {
    char *start = p, *w = p;
    if (*p == '"') {
      p++;
      for (;;) {
        if (*p == '\0')
          break;
        if (*p == '"' && p[1] == '"') {
          *w++ = '"';
          p += 2;
        } else if (*p == '"') {
          p++;
          break;
        } else {
          *w++ = *p++;
        }
      }
    } else {
      while (*p && *p != ',' && *p != '\n' && *p != '\r')
        p++;
      w = p;
    }
    char sep = *p;
    if (sep == '\r' && p[1] == '\n')
      p++;
    if (*p)
      p++;
    *w = '\0';
    if (fields_push(fs, start) != 0)
      return -1;
    in_row++;
    if (sep != ',') { /* end of a line */
      if (*ncols == 0)
        *ncols = in_row;
      else if (in_row != *ncols)
        return -2;
      in_row = 0;
    }
  }
  return in_row == 0 ? 0 : -2;
}

/* The number in @p s, all of it; 0 if it is not one (or empty). */
static int read_num(const char *s, double *v) {
  char *end;
  if (!*s)
    return 0;
  errno = 0;
  *v = strtod(s, &end);
  return *end == '\0' && end != s;
}

/* Keys and columns that hold text even where the CLI leaves them empty. */
static int text_name(const char *name) {
  static const char *const names[] = {"key",          "motion",           "direction",
                                      "reason",       "derived",          "refined_motion",
                                      "converged",    "settled",          "lambda_agree",
                                      "comfort_category", "verdict",      "valid",
                                      "valid_reason", "transient_outside", "stable",
                                      "event"};
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
    if (strcmp(name, names[i]) == 0)
      return 1;
  return 0;
}

static int fill_scalars(hd_bind_result *r, char **f, size_t nrows) {
  r->scalars = calloc(nrows ? nrows : 1, sizeof *r->scalars);
  if (!r->scalars)
    return -1;
  for (size_t i = 0; i < nrows; i++) {
    hd_bind_scalar *s = &r->scalars[r->nscalars++];
    const char *key = f[2 * i], *val = f[2 * i + 1];
    double v;
    s->num = NAN;
    if (!(s->name = dup_str(key)))
      return -1;
    if (read_num(val, &v))
      s->num = v;
    else if ((val[0] || text_name(key)) && !(s->text = dup_str(val)))
      return -1;
  }
  return 0;
}

static int fill_table(hd_bind_result *r, char **f, size_t ncols, size_t nrows) {
  r->cols = calloc(ncols ? ncols : 1, sizeof *r->cols);
  if (!r->cols)
    return -1;
  r->nrows = nrows;
  for (size_t j = 0; j < ncols; j++) {
    hd_bind_column *c = &r->cols[r->ncols++];
    int text = text_name(f[j]);
    double v;
    if (!(c->name = dup_str(f[j])))
      return -1;
    for (size_t i = 0; i < nrows && !text; i++) {
      const char *s = f[(i + 1) * ncols + j];
      text = s[0] && !read_num(s, &v);
    }
    if (text) {
      if (!(c->text = calloc(nrows ? nrows : 1, sizeof *c->text)))
        return -1;
      for (size_t i = 0; i < nrows; i++)
        if (!(c->text[i] = dup_str(f[(i + 1) * ncols + j])))
          return -1;
    } else {
      if (!(c->num = malloc((nrows ? nrows : 1) * sizeof *c->num)))
        return -1;
      for (size_t i = 0; i < nrows; i++)
        c->num[i] = read_num(f[(i + 1) * ncols + j], &v) ? v : NAN;
    }
  }
  return 0;
}

/* Read the CSV text @p buf into @p r. @return HD_BIND_OK or HD_BIND_FAILED (message). */
static int read_result(hd_bind_result *r, char *buf, char *err, size_t errlen) {
  fields fs = {0};
  size_t ncols;
  int rc = buf ? split_csv(buf, &fs, &ncols) : 0;
  if (rc == 0 && fs.n > 0) {
    size_t nrows = fs.n / ncols - 1;
    if (ncols == 2 && strcmp(fs.f[0], "key") == 0 && strcmp(fs.f[1], "value") == 0)
      rc = fill_scalars(r, fs.f + 2, nrows);
    else
      rc = fill_table(r, fs.f, ncols, nrows);
  }
  free(fs.f);
  if (rc == 0)
    return HD_BIND_OK;
  if (err && errlen)
    snprintf(err, errlen, "%s",
             rc == -2 ? "internal error: the command wrote a ragged CSV table" : "out of memory");
  return HD_BIND_FAILED;
}

/* ---- the run ----------------------------------------------------------------------------- */

static void set_err(char *err, size_t errlen, const char *fmt, const char *a, const char *b) {
  if (err && errlen)
    snprintf(err, errlen, fmt, a, b ? b : "");
}

/* Options a binding cannot take: they name files or the terminal. */
static const char *refused_option(const char *name) {
  static const char *const names[] = {"out", "json", "plot", "resume", "quiet",
                                      "force", "help", "out-dir", "h"};
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
    if (strcmp(name, names[i]) == 0)
      return names[i];
  return NULL;
}

typedef struct argvec {
  char **v;
  int n;
} argvec;

static int arg_add(argvec *a, const char *p1, const char *p2, const char *p3, const char *p4) {
  size_t n1 = strlen(p1), n2 = p2 ? strlen(p2) : 0, n3 = p3 ? strlen(p3) : 0,
         n4 = p4 ? strlen(p4) : 0;
  char *s = malloc(n1 + n2 + n3 + n4 + 1);
  if (!s)
    return -1;
  memcpy(s, p1, n1);
  if (p2)
    memcpy(s + n1, p2, n2);
  if (p3)
    memcpy(s + n1 + n2, p3, n3);
  if (p4)
    memcpy(s + n1 + n2 + n3, p4, n4);
  s[n1 + n2 + n3 + n4] = '\0';
  a->v[a->n++] = s;
  return 0;
}

/* The argv entry of option NAME (dashes, not underscores) = VALUE. @return 0, -1 out of
 * memory, or HD_BIND_BADINPUT with err set. */
static int option_arg(argvec *a, const char *name, const char *value, int *want_summary,
                      char *err, size_t errlen) {
  if (refused_option(name)) {
    set_err(err, errlen,
            "'%s' is a file or terminal option of the CLI: the binding returns the result as "
            "a table and writes nothing",
            name, NULL);
    return HD_BIND_BADINPUT;
  }
  if (strcmp(name, "summary") == 0) {
    if (strcmp(value, "false") == 0)
      return 0;
    if (strcmp(value, "true") != 0) {
      set_err(err, errlen,
              "summary: true or false (the per-point table instead of the samples; got '%s')",
              value, NULL);
      return HD_BIND_BADINPUT;
    }
    *want_summary = 1;
    return arg_add(a, "--summary=/dev/null", NULL, NULL, NULL); /* the path is never opened */
  }
  if (strcmp(name, "spectrum") == 0) { /* the one flag a binding may give */
    if (strcmp(value, "false") == 0)
      return 0;
    if (strcmp(value, "true") == 0)
      return arg_add(a, "--", name, NULL, NULL);
    /* else the CLI says "--spectrum takes no value (got ...)" */
  }
  return arg_add(a, "--", name, "=", value);
}

/* Build the argv. @return HD_BIND_OK, or HD_BIND_BADINPUT / HD_BIND_FAILED with err set. */
static int build_argv(const char *command, const hd_bind_kv *kv, size_t nkv, argvec *a,
                      int *want_summary, char *err, size_t errlen) {
  *want_summary = 0;
  a->n = 0;
  a->v = calloc(nkv + 3, sizeof *a->v);
  if (!a->v || arg_add(a, command, NULL, NULL, NULL) != 0) {
    set_err(err, errlen, "out of memory", NULL, NULL);
    return HD_BIND_FAILED;
  }
  for (size_t i = 0; i < nkv; i++) {
    const char *key = kv[i].key, *value = kv[i].value;
    int rc;
    if (!key || !value) {
      set_err(err, errlen, "option %s has no %s (NULL)", key ? key : "(no name)",
              key ? "value" : "name");
      return HD_BIND_BADINPUT;
    }
    while (*key == '-')
      key++;
    if (!*key) {
      set_err(err, errlen, "an option without a name (value '%s')", value, NULL);
      return HD_BIND_BADINPUT;
    }
    if (strchr(key, '.') && !strchr(key, '=')) { /* SECTION.KEY: --set SECTION.KEY=VALUE */
      rc = arg_add(a, "--set=", key, "=", value);
    } else {
      char *name = dup_str(key);
      if (!name) {
        set_err(err, errlen, "out of memory", NULL, NULL);
        return HD_BIND_FAILED;
      }
      for (char *q = name; *q; q++)
        if (*q == '_')
          *q = '-';
      rc = option_arg(a, name, value, want_summary, err, errlen);
      free(name);
      if (rc == HD_BIND_BADINPUT)
        return rc;
    }
    if (rc != 0) {
      set_err(err, errlen, "out of memory", NULL, NULL);
      return HD_BIND_FAILED;
    }
  }
  if (arg_add(a, "--quiet", NULL, NULL, NULL) != 0) {
    set_err(err, errlen, "out of memory", NULL, NULL);
    return HD_BIND_FAILED;
  }
  return HD_BIND_OK;
}

/* Split the captured stderr: the last "humpdyn: error: " line into err, the other lines
 * (without "humpdyn: ") into r->warning. */
static void read_stderr(char *buf, hd_bind_result *r, char *err, size_t errlen, int *got_err) {
  static const char pre[] = "humpdyn: ", epre[] = "humpdyn: error: ";
  size_t wlen = 0;
  char *w = NULL;
  *got_err = 0;
  if (!buf)
    return;
  w = malloc(strlen(buf) + 1);
  for (char *line = buf; *line;) {
    char *nl = strchr(line, '\n'), *next = nl ? nl + 1 : line + strlen(line);
    if (nl)
      *nl = '\0';
    if (strncmp(line, epre, sizeof epre - 1) == 0) {
      if (err && errlen)
        snprintf(err, errlen, "%s", line + sizeof epre - 1);
      *got_err = 1;
    } else if (w && *line) {
      const char *t = strncmp(line, pre, sizeof pre - 1) == 0 ? line + sizeof pre - 1 : line;
      size_t n = strlen(t);
      memcpy(w + wlen, t, n);
      wlen += n;
      w[wlen++] = '\n';
    }
    line = next;
  }
  if (w && wlen) {
    w[wlen - 1] = '\0';
    r->warning = w;
  } else {
    free(w);
  }
}

int hd_bind_run(const char *command, const hd_bind_kv *kv, size_t nkv, hd_bind_result *out,
                char *err, size_t errlen) {
  const cli_command *cmd = NULL;
  bind_ctx ctx, *prev = tl_ctx;
  argvec a = {0};
  int want_summary = 0, rc, got_err = 0, known = 0;
  locale_t cloc, oldloc = (locale_t)0;

  if (err && errlen)
    err[0] = '\0';
  if (out)
    hd_bind_result_free(out);
  if (!command || !out || (nkv && !kv)) {
    set_err(err, errlen, "%s is NULL", !command ? "the command" : !out ? "the result" : "kv",
            NULL);
    return HD_BIND_BADINPUT;
  }
  for (size_t i = 0; bind_commands[i]; i++)
    known |= strcmp(command, bind_commands[i]) == 0;
  cmd = cli_find_command(command);
  if (!cmd) {
    set_err(err, errlen, "unknown command '%s' (try 'humpdyn --help')", command, NULL);
    return HD_BIND_BADINPUT;
  }
  if (!known) {
    set_err(err, errlen, "'%s' writes files of its own: run it with the humpdyn program",
            command, NULL);
    return HD_BIND_BADINPUT;
  }
  rc = build_argv(command, kv, nkv, &a, &want_summary, err, errlen);
  if (rc == HD_BIND_OK) {
    memset(&ctx, 0, sizeof ctx);
    ctx.err_fp = open_memstream(&ctx.err_buf, &ctx.err_len);
    ctx.out_fp = open_memstream(&ctx.out_buf, &ctx.out_len);
    if (want_summary)
      ctx.sum_fp = open_memstream(&ctx.sum_buf, &ctx.sum_len);
    cloc = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    if (!ctx.err_fp || !ctx.out_fp || (want_summary && !ctx.sum_fp) || !cloc) {
      set_err(err, errlen, "out of memory", NULL, NULL);
      rc = HD_BIND_FAILED;
    } else {
      int crc;
      oldloc = uselocale(cloc); /* the CSV is "C" whatever the host's LC_NUMERIC */
      tl_ctx = &ctx;
      crc = cmd->main(cmd, a.n, a.v);
      tl_ctx = prev;
      fclose(ctx.err_fp);
      ctx.err_fp = NULL;
      fclose(ctx.out_fp);
      ctx.out_fp = NULL;
      if (ctx.sum_fp)
        fclose(ctx.sum_fp);
      ctx.sum_fp = NULL;
      read_stderr(ctx.err_buf, out, err, errlen, &got_err);
      if (crc == CLI_EXIT_OK) {
        rc = read_result(out, want_summary ? ctx.sum_buf : ctx.out_buf, err, errlen);
      } else {
        rc = crc == CLI_EXIT_USAGE ? HD_BIND_BADINPUT : HD_BIND_FAILED;
        if (!got_err && err && errlen)
          snprintf(err, errlen, "%s failed (exit status %d)", command, crc);
      }
      uselocale(oldloc);
    }
    if (cloc)
      freelocale(cloc);
    if (ctx.err_fp)
      fclose(ctx.err_fp);
    if (ctx.out_fp)
      fclose(ctx.out_fp);
    if (ctx.sum_fp)
      fclose(ctx.sum_fp);
    free(ctx.err_buf);
    free(ctx.out_buf);
    free(ctx.sum_buf);
  }
  for (int i = 0; i < a.n; i++)
    free(a.v[i]);
  free(a.v);
  if (rc != HD_BIND_OK) {
    char *w = out->warning;
    out->warning = NULL;
    hd_bind_result_free(out);
    out->warning = w;
  }
  return rc;
}
