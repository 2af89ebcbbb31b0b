/*
 * test_bind.c - the binding core against the humpdyn program.
 *
 * For each case the same settings run twice: through hd_bind_run (in this process), and
 * through the CLI binary named by $HUMPDYN (popen, `--out -`: its CSV on a pipe). Every
 * number of the binding's result must equal, bit for bit, strtod of the field the CLI
 * printed (an empty field: NaN); every text field must equal the CLI's; the column / key
 * names and their order must be the CLI's. Bad input must give HD_BIND_BADINPUT and the
 * message of the CLI's stderr line, without its "humpdyn: error: " prefix (the CLI exits 2).
 * Two threads running the same poincare at once must give the same bits as one run.
 */
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hd_bind.h"

static int failures = 0;

#define CHECK(cond, ...)                                                                           \
  do {                                                                                             \
    if (!(cond)) {                                                                                 \
      failures++;                                                                                  \
      fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);                                         \
      fprintf(stderr, __VA_ARGS__);                                                                \
      fputc('\n', stderr);                                                                         \
    }                                                                                              \
  } while (0)

/* ---- running the CLI -------------------------------------------------------------------- */

/* Run "$HUMPDYN ARGS" with the shell, return what it wrote on stdout (or, with @p errs, on
 * stderr) as a malloc'd string; *status gets the exit status. */
static char *run_cli(const char *args, int errs, int *status) {
  const char *exe = getenv("HUMPDYN");
  char cmd[4096];
  char *buf = NULL;
  size_t len = 0, cap = 0;
  FILE *p;
  if (!exe) {
    fprintf(stderr, "HUMPDYN is not set (the humpdyn binary to compare with)\n");
    exit(1);
  }
  snprintf(cmd, sizeof cmd, errs ? "'%s' %s 2>&1 >/dev/null" : "'%s' %s 2>/dev/null", exe,
           args);
  p = popen(cmd, "r");
  if (!p) {
    perror("popen");
    exit(1);
  }
  for (;;) {
    if (len + 4096 + 1 > cap) {
      cap = cap ? 2 * cap : 65536;
      buf = realloc(buf, cap);
      if (!buf)
        exit(1);
    }
    size_t n = fread(buf + len, 1, 4096, p);
    len += n;
    if (n == 0)
      break;
  }
  buf[len] = '\0';
  int st = pclose(p);
  *status = st >= 0 && (st & 0x7f) == 0 ? (st >> 8) & 0xff : -1;
  return buf;
}

/* A CSV parsed by this test (independently of hd_bind.c): rows of field strings. */
typedef struct csv {
  char **f;
  size_t nf, ncols, nrows; /* nrows counts the header */
} csv;

static void csv_parse(char *buf, csv *c) {
  size_t cap = 0, in_row = 0;
  char *p = buf;
  memset(c, 0, sizeof *c);
  while (*p) {
    char *start = p, *w;
    if (*p == '"') { /* quoted: "" is a quote */
      w = start;
      p++;
      while (*p && !(*p == '"' && p[1] != '"')) {
        if (*p == '"')
          p++;
        *w++ = *p++;
      }
      if (*p == '"')
        p++;
    } else {
      p += strcspn(p, ",\n");
      w = p;
    }
    char sep = *p;
    if (*p)
      p++;
    *w = '\0';
    if (c->nf == cap) {
      cap = cap ? 2 * cap : 256;
      c->f = realloc(c->f, cap * sizeof *c->f);
      if (!c->f)
        exit(1);
    }
    c->f[c->nf++] = start;
    in_row++;
    if (sep != ',') {
      if (!c->ncols)
        c->ncols = in_row;
      c->nrows++;
      in_row = 0;
    }
  }
}

static int same_double(double a, const char *field) {
  double b;
  char *end;
  if (!*field)
    return isnan(a);
  b = strtod(field, &end);
  if (*end)
    return 0;
  return memcmp(&a, &b, sizeof a) == 0;
}

/* Compare a binding result with the CLI's CSV text. @return the number of values compared. */
static long compare(const char *what, const hd_bind_result *r, char *text) {
  csv c;
  long compared = 0;
  int before = failures;
  csv_parse(text, &c);
  CHECK(c.nrows >= 1 && c.ncols >= 1, "%s: the CLI wrote no table", what);
  if (c.ncols == 2 && c.nrows >= 1 && strcmp(c.f[0], "key") == 0) { /* key,value rows */
    CHECK(r->ncols == 0 && r->nscalars == c.nrows - 1, "%s: %zu scalars, the CLI %zu", what,
          r->nscalars, c.nrows - 1);
    for (size_t i = 0; i < r->nscalars && i + 1 < c.nrows && failures - before < 5; i++) {
      const hd_bind_scalar *s = &r->scalars[i];
      const char *key = c.f[2 * (i + 1)], *val = c.f[2 * (i + 1) + 1];
      CHECK(strcmp(s->name, key) == 0, "%s: scalar %zu is '%s', the CLI's '%s'", what, i, s->name,
            key);
      if (s->text)
        CHECK(strcmp(s->text, val) == 0, "%s: %s = '%s', the CLI '%s'", what, key, s->text, val);
      else
        CHECK(same_double(s->num, val), "%s: %s = %.17g, the CLI '%s'", what, key, s->num, val);
      compared++;
    }
  } else {
    CHECK(r->ncols == c.ncols && r->nrows + 1 == c.nrows, "%s: %zux%zu table, the CLI %zux%zu",
          what, r->nrows, r->ncols, c.nrows - 1, c.ncols);
    for (size_t j = 0; j < r->ncols && j < c.ncols; j++)
      CHECK(strcmp(r->cols[j].name, c.f[j]) == 0, "%s: column %zu is '%s', the CLI's '%s'", what,
            j, r->cols[j].name, c.f[j]);
    for (size_t i = 0; i < r->nrows && i + 1 < c.nrows && failures - before < 5; i++)
      for (size_t j = 0; j < r->ncols && j < c.ncols; j++) {
        const char *field = c.f[(i + 1) * c.ncols + j];
        const hd_bind_column *col = &r->cols[j];
        if (col->text)
          CHECK(strcmp(col->text[i], field) == 0, "%s: row %zu %s '%s', the CLI '%s'", what, i,
                col->name, col->text[i], field);
        else
          CHECK(same_double(col->num[i], field), "%s: row %zu %s %.17g, the CLI '%s'", what, i,
                col->name, col->num[i], field);
        compared++;
      }
  }
  free(c.f);
  return compared;
}

/* ---- cases -------------------------------------------------------------------------------- */

typedef struct bcase {
  const char *command;
  hd_bind_kv kv[16];
  const char *cli; /* the same run on the command line (without --out) */
  long min_values; /* at least this many values compared (guards a vacuous pass) */
} bcase;

static const bcase cases[] = {
    {"info", {{"speed", "58.6"}, {"height", "9"}}, "info --speed 58.6 --height 9", 20},
    {"simulate",
     {{"speed", "58.6"}, {"transient", "2"}, {"record", "2"}, {"samples_per_period", "10"}},
     "simulate --speed 58.6 --transient 2 --record 2 --samples-per-period 10", 41 * 7},
    {"poincare", {{"speed", "60"}, {"transient", "20"}, {"record", "10"}},
     "poincare --speed 60 --transient 20 --record 10", 60},
    {"poincare",
     {{"speed", "55"}, {"transient", "10"}, {"record", "5"}, {"vehicle.ms", "300"},
      {"method", "dopri5"}, {"phase", "0.25"}},
     "poincare --speed 55 --transient 10 --record 5 --set vehicle.ms=300 --method dopri5 "
     "--phase 0.25",
     30},
    {"phase", {{"speed", "60"}, {"transient", "5"}, {"record", "2"}, {"samples-per-period", "20"}},
     "phase --speed 60 --transient 5 --record 2 --samples-per-period 20", 41 * 5},
    {"psp", {{"speed", "60"}, {"transient", "5"}, {"record", "5"}},
     "psp --speed 60 --transient 5 --record 5", 10},
    {"comfort", {{"speed", "60"}, {"transient", "5"}, {"record", "5"}},
     "comfort --speed 60 --transient 5 --record 5", 8},
    {"comfort",
     {{"param", "speed"}, {"from", "50"}, {"to", "60"}, {"points", "3"}, {"transient", "5"},
      {"record", "5"}},
     "comfort --param speed --from 50 --to 60 --points 3 --transient 5 --record 5", 18},
    {"classify", {{"speed", "60"}, {"transient", "50"}, {"record", "200"}},
     "classify --speed 60 --transient 50 --record 200", 15},
    {"lyapunov", {{"speed", "60"}, {"transient", "30"}, {"record", "50"}},
     "lyapunov --speed 60 --transient 30 --record 50", 6},
    {"lyapunov", {{"speed", "60"}, {"transient", "30"}, {"record", "50"}, {"spectrum", "true"}},
     "lyapunov --speed 60 --transient 30 --record 50 --spectrum", 12},
    {"floquet", {{"speed", "60"}, {"transient", "50"}, {"period", "2"}},
     "floquet --speed 60 --transient 50 --period 2", 30},
    {"bifurcation",
     {{"param", "speed"}, {"from", "50"}, {"to", "60"}, {"points", "4"}, {"transient", "20"},
      {"record", "5"}},
     "bifurcation --param speed --from 50 --to 60 --points 4 --transient 20 --record 5", 120},
    {"bifurcation",
     {{"param", "speed"}, {"from", "50"}, {"to", "60"}, {"points", "3"}, {"transient", "20"},
      {"record", "4"}, {"mode", "follow"}, {"direction", "both"}, {"compare", "width=650"}},
     "bifurcation --param speed --from 50 --to 60 --points 3 --transient 20 --record 4 "
     "--mode follow --direction both --compare width=650",
     3 * 4 * 2 * 2 * 6},
    {"bifurcation",
     {{"param", "height"}, {"from", "6"}, {"to", "8"}, {"points", "3"}, {"transient", "20"},
      {"record", "4"}, {"engine", "scalar"}},
     "bifurcation --param height --from 6 --to 8 --points 3 --transient 20 --record 4 "
     "--engine scalar",
     3 * 4 * 6},
    {"map",
     {{"param", "speed"}, {"from", "50"}, {"to", "60"}, {"points", "2"}, {"param2", "height"},
      {"from2", "6"}, {"to2", "8"}, {"points2", "2"}, {"transient", "20"}, {"record", "200"}},
     "map --param speed --from 50 --to 60 --points 2 --param2 height --from2 6 --to2 8 "
     "--points2 2 --transient 20 --record 200",
     20},
    {"regions",
     {{"param", "speed"}, {"from", "50"}, {"to", "60"}, {"points", "3"}, {"transient", "20"},
      {"record", "200"}, {"resolution", "2"}},
     "regions --param speed --from 50 --to 60 --points 3 --transient 20 --record 200 "
     "--resolution 2",
     4},
    {"simulate", {{"config", HD_BIND_EXAMPLES "/duty_cycle.ini"}, {"record", "1"}},
     "simulate --config " HD_BIND_EXAMPLES "/duty_cycle.ini --record 1", 21 * 7},
    {"classify", {{"speed", "58.6"}, {"transient", "40"}, {"threads", "1"}, {"max_period", "4"}},
     "classify --speed 58.6 --transient 40 --threads 1 --max-period 4", 15},
};

static void run_case(const bcase *c) {
  hd_bind_result r;
  size_t nkv = 0;
  char err[1024], args[2048], what[2100];
  int st;
  while (nkv < 16 && c->kv[nkv].key)
    nkv++;
  snprintf(what, sizeof what, "[%s]", c->cli);
  hd_bind_result_init(&r);
  int rc = hd_bind_run(c->command, c->kv, nkv, &r, err, sizeof err);
  CHECK(rc == HD_BIND_OK, "%s: hd_bind_run returned %d: %s", what, rc, err);
  snprintf(args, sizeof args, "%s --out -", c->cli);
  char *text = run_cli(args, 0, &st);
  CHECK(st == 0, "%s: the CLI exited %d", what, st);
  if (rc == HD_BIND_OK && st == 0) {
    long n = compare(what, &r, text);
    CHECK(n >= c->min_values, "%s: only %ld values compared", what, n);
    printf("ok %-100.100s %ld values\n", c->cli, n);
  }
  free(text);
  hd_bind_result_free(&r);
}

/* bifurcation summary=true against the CLI's --summary FILE. */
static void run_summary(void) {
  static const hd_bind_kv kv[] = {{"param", "speed"}, {"from", "50"}, {"to", "60"},
                                  {"points", "3"},    {"transient", "20"}, {"record", "10"},
                                  {"summary", "true"}};
  char path[] = "/tmp/hd_bind_summaryXXXXXX";
  char args[1024], err[1024];
  hd_bind_result r;
  int st, fd = mkstemp(path);
  hd_bind_result_init(&r);
  CHECK(fd >= 0, "mkstemp");
  if (fd < 0)
    return;
  int rc = hd_bind_run("bifurcation", kv, sizeof kv / sizeof kv[0], &r, err, sizeof err);
  CHECK(rc == HD_BIND_OK, "summary: %d %s", rc, err);
  snprintf(args, sizeof args,
           "bifurcation --param speed --from 50 --to 60 --points 3 --transient 20 --record 10 "
           "--out /dev/null --summary %s",
           path);
  free(run_cli(args, 0, &st));
  CHECK(st == 0, "summary: the CLI exited %d", st);
  FILE *fp = fopen(path, "r");
  char buf[65536];
  size_t n = fp ? fread(buf, 1, sizeof buf - 1, fp) : 0;
  buf[n] = '\0';
  if (fp)
    fclose(fp);
  remove(path);
  if (rc == HD_BIND_OK && st == 0) {
    long m = compare("[bifurcation summary]", &r, buf);
    CHECK(m >= 3 * 6 && r.ncols >= 6 && strcmp(r.cols[1].name, "motion") == 0 && r.cols[1].text,
          "summary: %ld values, %zu columns", m, r.ncols);
    printf("ok bifurcation summary=true (--summary FILE) %ld values\n", m);
  }
  hd_bind_result_free(&r);
}

/* Warnings: the CLI's stderr lines without "humpdyn: " (a sweep with diverged points). */
static void run_warning(void) {
  static const hd_bind_kv kv[] = {{"param", "height"}, {"from", "5"},      {"to", "30"},
                                  {"points", "3"},     {"transient", "20"}, {"record", "3"}};
  const char *args = "bifurcation --param height --from 5 --to 30 --points 3 --transient 20 "
                     "--record 3";
  char err[1024], full[512];
  hd_bind_result r;
  int st;
  hd_bind_result_init(&r);
  int rc = hd_bind_run("bifurcation", kv, sizeof kv / sizeof kv[0], &r, err, sizeof err);
  CHECK(rc == HD_BIND_OK, "warning case: %d %s", rc, err);
  snprintf(full, sizeof full, "%s --out -", args);
  char *text = run_cli(full, 0, &st);
  snprintf(full, sizeof full, "%s --out /dev/null", args);
  char *line = run_cli(full, 1, &st);
  line[strcspn(line, "\n")] = '\0';
  CHECK(strncmp(line, "humpdyn: warning: ", 18) == 0, "the CLI gave no warning: '%s'", line);
  CHECK(r.warning && strcmp(r.warning, line + strlen("humpdyn: ")) == 0,
        "warning:\n  binding: %s\n  CLI:     %s", r.warning ? r.warning : "(none)", line);
  if (rc == HD_BIND_OK)
    compare("[bifurcation with diverged points]", &r, text);
  printf("ok warning: %s\n", r.warning ? r.warning : "(none)");
  free(text);
  free(line);
  hd_bind_result_free(&r);
}

/* ---- bad input ------------------------------------------------------------------------------ */

typedef struct badcase {
  const char *command;
  hd_bind_kv kv[4];
  const char *cli; /* NULL: not a CLI message (binding-only) */
} badcase;

static const badcase bad[] = {
    {"bogus", {{NULL, NULL}}, "bogus"},
    {"poincare", {{"sped", "60"}}, "poincare --sped 60"},
    {"poincare", {{"speed", "nan"}}, "poincare --speed nan"},
    {"poincare", {{"speed", "fast"}}, "poincare --speed fast"},
    {"poincare", {{"record", "-5"}}, "poincare --record -5"},
    {"poincare", {{"vehicle.nokey", "1"}}, "poincare --set vehicle.nokey=1"},
    {"simulate", {{"samples_per_period", "0"}}, "simulate --samples-per-period 0"},
    {"bifurcation", {{"param", "speed"}, {"points", "1000000000000"}},
     "bifurcation --param speed --points 1000000000000"},
    {"bifurcation", {{"param", "wobble"}}, "bifurcation --param wobble"},
    {"bifurcation", {{"param", "speed"}, {"points", "10000000"}},
     "bifurcation --param speed --points 10000000 --out -"}, /* the 2 GiB output cap */
    {"simulate", {{"record", "10000000"}}, "simulate --record 10000000 --out -"},
    {"lyapunov", {{"spectrum", "maybe"}}, "lyapunov --spectrum=maybe"},
    {"classify", {{"engine", "batch"}}, "classify --engine batch"},
    {"poincare", {{"out", "x.csv"}}, NULL},
    {"poincare", {{"json", "x.json"}}, NULL},
    {"map", {{"resume", "true"}}, NULL},
    {"poincare", {{"speed", NULL}}, NULL},
    {"poincare", {{"", "1"}}, NULL},
    {"design", {{NULL, NULL}}, NULL},
    {"bifurcation", {{"summary", "yes"}}, NULL},
};

static void run_bad(const badcase *b) {
  hd_bind_result r;
  char err[1024];
  size_t nkv = 0;
  while (nkv < 4 && (b->kv[nkv].key || b->kv[nkv].value))
    nkv++;
  hd_bind_result_init(&r);
  int rc = hd_bind_run(b->command, b->kv, nkv, &r, err, sizeof err);
  CHECK(rc == HD_BIND_BADINPUT, "bad %s: returned %d (%s)", b->cli ? b->cli : b->command, rc, err);
  CHECK(err[0] && !strchr(err, '\n'), "bad %s: message '%s'", b->cli ? b->cli : b->command, err);
  CHECK(r.nrows == 0 && r.ncols == 0 && r.nscalars == 0, "bad input left a result");
  if (b->cli) {
    int st;
    char *line = run_cli(b->cli, 1, &st);
    const char *pre = "humpdyn: error: ";
    size_t n = strcspn(line, "\n");
    line[n] = '\0';
    CHECK(st == 2, "bad %s: the CLI exited %d", b->cli, st);
    CHECK(strncmp(line, pre, strlen(pre)) == 0 && strcmp(line + strlen(pre), err) == 0,
          "bad %s:\n  binding: %s\n  CLI:     %s", b->cli, err, line);
    free(line);
  }
  printf("ok bad input %-40s -> %s\n", b->cli ? b->cli : b->command, err);
  hd_bind_result_free(&r);
}

/* A run that fails (the state diverges): HD_BIND_FAILED and the CLI's message (exit 1; the
 * CLI with --out to a file, whose wording "no output written" the binding shares). */
static void run_failed(void) {
  static const hd_bind_kv kv[] = {{"height", "60"}, {"transient", "2"}, {"record", "2"}};
  hd_bind_result r;
  char err[1024];
  int st;
  hd_bind_result_init(&r);
  int rc = hd_bind_run("simulate", kv, 3, &r, err, sizeof err);
  char *line = run_cli("simulate --height 60 --transient 2 --record 2 --out /dev/null", 1, &st);
  line[strcspn(line, "\n")] = '\0';
  CHECK(rc == HD_BIND_FAILED && st == 1, "failed run: binding %d, CLI exit %d", rc, st);
  CHECK(strncmp(line, "humpdyn: error: ", 16) == 0 && strcmp(line + 16, err) == 0,
        "failed run:\n  binding: %s\n  CLI:     %s", err, line);
  CHECK(r.nrows == 0 && r.ncols == 0, "a failed run left a table");
  printf("ok failed run -> %s\n", err);
  free(line);
  hd_bind_result_free(&r);
}

static void null_args(void) {
  hd_bind_result r;
  char err[256];
  hd_bind_kv kv = {"speed", "60"};
  hd_bind_result_init(&r);
  CHECK(hd_bind_run(NULL, &kv, 1, &r, err, sizeof err) == HD_BIND_BADINPUT, "NULL command");
  CHECK(hd_bind_run("poincare", NULL, 1, &r, err, sizeof err) == HD_BIND_BADINPUT, "NULL kv");
  CHECK(hd_bind_run("poincare", &kv, 1, NULL, err, sizeof err) == HD_BIND_BADINPUT, "NULL out");
  CHECK(hd_bind_run("bogus", &kv, 1, &r, NULL, 0) == HD_BIND_BADINPUT, "NULL err");
  hd_bind_result_free(&r);
  hd_bind_result_free(NULL);
  const char *const *cmds = hd_bind_commands();
  size_t n = 0;
  while (cmds[n])
    n++;
  CHECK(n >= 10, "hd_bind_commands lists %zu", n);
}

/* ---- threads --------------------------------------------------------------------------------- */

/* Four runs at once (two poincare, a bifurcation with a warning, a bad input): each must give
 * what it gives alone, bit for bit, with its own warning and message. */
typedef struct job {
  const char *command;
  const hd_bind_kv *kv;
  size_t nkv;
  hd_bind_result r;
  int rc;
  char err[512];
} job;

static const hd_bind_kv thread_kv[] = {{"speed", "61"}, {"transient", "30"}, {"record", "40"}};
static const hd_bind_kv warn_kv[] = {{"param", "height"}, {"from", "5"},       {"to", "30"},
                                     {"points", "3"},     {"transient", "20"}, {"record", "3"}};
static const hd_bind_kv bad_kv[] = {{"speed", "nan"}};

static void *thread_main(void *arg) {
  job *j = arg;
  hd_bind_result_init(&j->r);
  j->rc = hd_bind_run(j->command, j->kv, j->nkv, &j->r, j->err, sizeof j->err);
  return NULL;
}

static int same_result(const hd_bind_result *a, const hd_bind_result *b) {
  if (a->nrows != b->nrows || a->ncols != b->ncols || !a->warning != !b->warning ||
      (a->warning && strcmp(a->warning, b->warning) != 0))
    return 0;
  for (size_t j = 0; j < a->ncols; j++)
    if (!a->cols[j].num || !b->cols[j].num ||
        memcmp(a->cols[j].num, b->cols[j].num, a->nrows * sizeof(double)) != 0)
      return 0;
  return 1;
}

static void threads(void) {
  job alone[4] = {{"poincare", thread_kv, 3, {0}, 0, ""},
                  {"poincare", thread_kv, 3, {0}, 0, ""},
                  {"bifurcation", warn_kv, 6, {0}, 0, ""},
                  {"poincare", bad_kv, 1, {0}, 0, ""}};
  job both[4];
  pthread_t t[4];
  memcpy(both, alone, sizeof both);
  for (int i = 0; i < 4; i++)
    thread_main(&alone[i]);
  for (int i = 0; i < 4; i++)
    CHECK(pthread_create(&t[i], NULL, thread_main, &both[i]) == 0, "pthread_create");
  for (int i = 0; i < 4; i++)
    pthread_join(t[i], NULL);
  for (int i = 0; i < 4; i++) {
    CHECK(both[i].rc == alone[i].rc && strcmp(both[i].err, alone[i].err) == 0,
          "thread %d: %d '%s', alone %d '%s'", i, both[i].rc, both[i].err, alone[i].rc,
          alone[i].err);
    CHECK(same_result(&both[i].r, &alone[i].r), "thread %d: result differs from a run alone", i);
  }
  CHECK(alone[0].rc == HD_BIND_OK && alone[0].r.nrows == 40 && alone[2].rc == HD_BIND_OK &&
            alone[2].r.warning && alone[3].rc == HD_BIND_BADINPUT,
        "threads: the runs alone are not what they should be");
  printf("ok four threads at once (poincare x2, bifurcation with a warning, bad input): each as "
         "when run alone\n");
  for (int i = 0; i < 4; i++) {
    hd_bind_result_free(&alone[i].r);
    hd_bind_result_free(&both[i].r);
  }
}

int main(void) {
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
    run_case(&cases[i]);
  run_summary();
  run_warning();
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
    run_bad(&bad[i]);
  null_args();
  run_failed();
  threads();
  if (failures)
    fprintf(stderr, "%d check(s) failed\n", failures);
  else
    printf("all checks passed\n");
  return failures ? 1 : 0;
}
