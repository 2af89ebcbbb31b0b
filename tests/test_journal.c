/*
 * test_journal.c - the checkpoint journal (journal.h): the serialized result round-trips
 * bit for bit; a journal written, closed and resumed reads back what was appended and
 * appends after it; a torn last record is dropped, a corrupt record in the middle, a bad
 * header, a foreign file and a header with other settings are refused; no journal is
 * HD_EIO; hd_journal_remove deletes the file; raw records and design candidates round-trip.
 */
#include <math.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "humpdyn/humpdyn.h"
#include "humpdyn/journal.h"
#include "humpdyn/sweep.h"

#define NPTS 8

typedef struct fixture {
  hd_sweep *sw;
  hd_point_result res[NPTS];
  long n;
  char dir[64];
  char path[128];
} fixture;

static int collect(void *ctx, const hd_point_result *r) {
  fixture *f = ctx;
  hd_point_result *d = &f->res[f->n++];
  double *pc = d->poincare, *ps = d->psp;
  long cap = d->record;
  *d = *r;
  d->poincare = pc;
  d->psp = ps;
  d->record = cap;
  memcpy(pc, r->poincare, (size_t)r->nsec * 4 * sizeof *pc);
  memcpy(ps, r->psp, (size_t)r->npsp * sizeof *ps);
  return 0;
}

static int setup(void **state) {
  fixture *f = calloc(1, sizeof *f);
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_solver_config sc;
  hd_run_spec spec;
  hd_sweep_config cfg;
  char err[256];
  assert_non_null(f);
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  hd_solver_config_default(&sc);
  hd_run_spec_default(&spec);
  spec.transient = 20;
  spec.record = 5;
  hd_sweep_config_default(&cfg);
  cfg.param = HD_PARAM_SPEED;
  cfg.unit_div = hd_param_info_get(HD_PARAM_SPEED)->user_div;
  cfg.from = 40;
  cfg.to = 70;
  cfg.points = NPTS;
  cfg.mode = HD_SWEEP_FOLLOW;
  cfg.threads = 1;
  f->sw = hd_sweep_alloc(&cfg, &vp, &rp, &sc, &spec, err, sizeof err);
  assert_non_null(f->sw);
  for (int i = 0; i < NPTS; i++)
    assert_int_equal(hd_point_result_init(&f->res[i], f->sw), HD_OK);
  hd_sweep_sinks sinks = {f, collect, NULL};
  assert_int_equal(hd_sweep_run(f->sw, &sinks, NULL), HD_OK);
  assert_int_equal(f->n, NPTS);
  f->res[3].summary.motion = HD_MOTION_PERIODIC; /* a motion other than the defaults */
  f->res[3].summary.flags = HD_SUMMARY_UNDECIDED; /* and a flag */
  f->res[3].why = "a reason";
  strcpy(f->dir, "/tmp/hd-journal-XXXXXX");
  assert_non_null(mkdtemp(f->dir));
  snprintf(f->path, sizeof f->path, "%s/x.csv.journal", f->dir);
  *state = f;
  return 0;
}

static int teardown(void **state) {
  fixture *f = *state;
  for (int i = 0; i < NPTS; i++)
    hd_point_result_free(&f->res[i]);
  hd_sweep_free(f->sw);
  unlink(f->path);
  rmdir(f->dir);
  free(f);
  return 0;
}

/* Equal bit for bit: the re-encoded bytes are the same. */
static void assert_same(const hd_point_result *a, const hd_point_result *b) {
  hd_bytes x = {0}, y = {0};
  assert_int_equal(hd_result_encode(&x, a, 0), HD_OK);
  assert_int_equal(hd_result_encode(&y, b, 0), HD_OK);
  assert_int_equal(x.len, y.len);
  assert_memory_equal(x.data, y.data, x.len);
  assert_int_equal(a->nsec, b->nsec);
  assert_memory_equal(a->poincare, b->poincare, (size_t)a->nsec * 4 * sizeof(double));
  assert_memory_equal(a->x_final, b->x_final, sizeof a->x_final);
  assert_int_equal(a->summary.motion, b->summary.motion);
  assert_int_equal(a->summary.flags, b->summary.flags);
  free(x.data);
  free(y.data);
}

static void test_roundtrip(void **state) {
  fixture *f = *state;
  hd_point_result r;
  unsigned flags = 0;
  assert_int_equal(hd_point_result_init(&r, f->sw), HD_OK);
  for (int i = 0; i < NPTS; i++) {
    hd_bytes b = {0};
    assert_int_equal(hd_result_encode(&b, &f->res[i], 5u), HD_OK);
    assert_int_equal(hd_result_decode(b.data, b.len, &r, &flags), HD_OK);
    assert_int_equal(flags, 5u);
    assert_same(&f->res[i], &r);
    if (i == 3)
      assert_string_equal(r.why, "a reason");
    /* truncated or extended bytes are refused */
    assert_int_equal(hd_result_decode(b.data, b.len - 1, &r, NULL), HD_EINVAL);
    assert_int_equal(hd_result_decode(b.data, b.len / 2, &r, NULL), HD_EINVAL);
    free(b.data);
  }
  /* a real divergence reason, the library's own text (hd_vehicle_state_bounded on a state
   * whose velocity is far beyond its bound: over 96 characters, which
   * a 96-byte intern table could not decode) comes back whole */
  {
    hd_vehicle_params vp;
    hd_road_params rp;
    hd_model m;
    const char *why = NULL;
    hd_vehicle_params_default(&vp);
    hd_road_params_default(&rp);
    assert_int_equal(hd_model_init(&m, &vp, &rp, NULL, 0), HD_OK);
    const double x[4] = {0.0, -1e3, 0.0, 0.0};
    assert_int_equal(hd_vehicle_state_bounded(&m.veh, x, 0.0, &why), 0);
    assert_non_null(why);
    assert_true(strlen(why) > 96);
    hd_bytes b = {0};
    const char *keep = f->res[2].why;
    f->res[2].why = why;
    assert_int_equal(hd_result_encode(&b, &f->res[2], 0), HD_OK);
    f->res[2].why = keep;
    assert_int_equal(hd_result_decode(b.data, b.len, &r, NULL), HD_OK);
    assert_non_null(r.why);
    assert_string_equal(r.why, why);
    free(b.data);
  }
  /* more samples than the result can hold */
  {
    hd_bytes b = {0};
    long cap = r.record;
    assert_int_equal(hd_result_encode(&b, &f->res[0], 0), HD_OK);
    r.record = f->res[0].nsec - 1;
    assert_int_equal(hd_result_decode(b.data, b.len, &r, NULL), HD_EINVAL);
    r.record = cap;
    free(b.data);
  }
  hd_point_result_free(&r);
}

static void write_journal(fixture *f, long n) {
  hd_journal *j;
  char err[512];
  assert_int_equal(hd_journal_create(&j, f->path, "a=1\nb=2\n", err, sizeof err), HD_OK);
  for (long i = 0; i < n; i++)
    assert_int_equal(hd_journal_append(j, &f->res[i], (unsigned)i), HD_OK);
  assert_int_equal(hd_journal_count(j), n);
  hd_journal_close(j);
}

static long file_size(const char *p) {
  struct stat st;
  assert_int_equal(stat(p, &st), 0);
  return (long)st.st_size;
}

static void test_resume_and_append(void **state) {
  fixture *f = *state;
  hd_journal *j;
  hd_point_result r;
  char err[512];
  unsigned flags;
  assert_int_equal(hd_point_result_init(&r, f->sw), HD_OK);
  write_journal(f, 5);
  assert_int_equal(hd_journal_resume(&j, f->path, "a=1\nb=2\n", err, sizeof err), HD_OK);
  assert_int_equal(hd_journal_pending(j), 5);
  for (long i = 0; i < 5; i++) {
    assert_int_equal(hd_journal_read(j, &r, &flags, err, sizeof err), HD_OK);
    assert_int_equal(flags, (unsigned)i);
    assert_same(&f->res[i], &r);
  }
  assert_int_equal(hd_journal_pending(j), 0);
  for (long i = 5; i < NPTS; i++)
    assert_int_equal(hd_journal_append(j, &f->res[i], 0), HD_OK);
  hd_journal_close(j);
  assert_int_equal(hd_journal_resume(&j, f->path, "a=1\nb=2\n", err, sizeof err), HD_OK);
  assert_int_equal(hd_journal_pending(j), NPTS);
  for (long i = 0; i < NPTS; i++) {
    assert_int_equal(hd_journal_read(j, &r, NULL, err, sizeof err), HD_OK);
    assert_same(&f->res[i], &r);
  }
  hd_journal_remove(j);
  assert_int_equal(access(f->path, F_OK), -1);
  hd_point_result_free(&r);
}

static void test_torn_tail(void **state) {
  fixture *f = *state;
  hd_journal *j;
  char err[512];
  long full, four;
  write_journal(f, 4);
  four = file_size(f->path);
  write_journal(f, 5);
  full = file_size(f->path);
  for (long cut = 1; cut < full - four; cut += 37) {
    write_journal(f, 5);
    assert_int_equal(truncate(f->path, full - cut), 0);
    assert_int_equal(hd_journal_resume(&j, f->path, "a=1\nb=2\n", err, sizeof err), HD_OK);
    assert_int_equal(hd_journal_pending(j), 4);
    hd_journal_close(j);
    assert_int_equal(file_size(f->path), four); /* the torn record is cut off */
  }
  /* a last record of the right length but with garbage (a crash before the data landed) */
  write_journal(f, 5);
  {
    FILE *fp = fopen(f->path, "r+b");
    assert_non_null(fp);
    fseek(fp, full - 10, SEEK_SET);
    fputc('Z', fp);
    fclose(fp);
  }
  assert_int_equal(hd_journal_resume(&j, f->path, "a=1\nb=2\n", err, sizeof err), HD_OK);
  assert_int_equal(hd_journal_pending(j), 4);
  hd_journal_close(j);
}

static void test_refusals(void **state) {
  fixture *f = *state;
  hd_journal *j = NULL;
  char err[512];
  long size;
  unlink(f->path);
  assert_int_equal(hd_journal_resume(&j, f->path, "a=1\n", err, sizeof err), HD_EIO);
  assert_non_null(strstr(err, "no journal"));
  write_journal(f, 5);
  size = file_size(f->path);
  /* other settings: the first differing line is named */
  assert_int_equal(hd_journal_resume(&j, f->path, "a=1\nb=3\n", err, sizeof err), HD_EINVAL);
  assert_non_null(strstr(err, "written with b=2, this run has b=3"));
  assert_int_equal(hd_journal_resume(&j, f->path, "a=1\nb=2\nc=4\n", err, sizeof err), HD_EINVAL);
  assert_non_null(strstr(err, "c=4"));
  /* a changed byte in the second record (not the last): corrupt */
  {
    FILE *fp = fopen(f->path, "r+b");
    assert_non_null(fp);
    fseek(fp, size / 2, SEEK_SET);
    int c = fgetc(fp);
    fseek(fp, size / 2, SEEK_SET);
    fputc(c ^ 0x40, fp);
    fclose(fp);
  }
  assert_int_equal(hd_journal_resume(&j, f->path, "a=1\nb=2\n", err, sizeof err), HD_EINVAL);
  assert_non_null(strstr(err, "corrupt"));
  /* a damaged header */
  write_journal(f, 2);
  {
    FILE *fp = fopen(f->path, "r+b");
    assert_non_null(fp);
    fseek(fp, 16, SEEK_SET);
    fputc('X', fp);
    fclose(fp);
  }
  assert_int_equal(hd_journal_resume(&j, f->path, "a=1\nb=2\n", err, sizeof err), HD_EINVAL);
  /* a foreign file */
  {
    FILE *fp = fopen(f->path, "wb");
    assert_non_null(fp);
    fputs("value,k,x_s\n", fp);
    fclose(fp);
  }
  assert_int_equal(hd_journal_resume(&j, f->path, "a=1\nb=2\n", err, sizeof err), HD_EINVAL);
  assert_non_null(strstr(err, "not a humpdyn journal"));
  assert_null(j);
}

/* Raw records (design's candidates): written, resumed, read back bit for bit, appended
 * after; a candidate's encoding round-trips and rejects what is not one. */
static void test_candidates(void **state) {
  fixture *f = *state;
  hd_journal *j;
  char err[512];
  hd_bytes b = {0};
  hd_design_candidate c[3], d;
  memset(c, 0, sizeof c);
  for (int i = 0; i < 3; i++) {
    c[i].index = i;
    c[i].width_mm = 300.0 + 0.1 * i; /* not exact in binary: must come back bit for bit */
    c[i].duty_pct = 100.0 / 3.0;
    c[i].gap_mm = -0.0;
    c[i].height_mm = 1e-300;
    c[i].n_periodic = 11 - i;
    c[i].n_chaotic = i;
    c[i].max_period = 8;
    c[i].feasible = i == 0;
    c[i].aw_worst = NAN;
    c[i].objective = INFINITY;
    c[i].lambda_max = -1.1864079729527925;
  }
  assert_int_equal(hd_journal_create(&j, f->path, "design=1\n", err, sizeof err), HD_OK);
  for (int i = 0; i < 2; i++) {
    b.len = 0;
    assert_int_equal(hd_candidate_encode(&b, &c[i]), HD_OK);
    assert_int_equal(hd_journal_append_bytes(j, b.data, b.len), HD_OK);
  }
  hd_journal_close(j);
  assert_int_equal(hd_journal_resume(&j, f->path, "design=1\n", err, sizeof err), HD_OK);
  assert_int_equal(hd_journal_pending(j), 2);
  for (int i = 0; i < 2; i++) {
    const unsigned char *p;
    size_t n;
    hd_bytes want = {0};
    assert_int_equal(hd_journal_read_bytes(j, &p, &n, err, sizeof err), HD_OK);
    assert_int_equal(hd_candidate_decode(p, n, &d), HD_OK);
    assert_int_equal(hd_candidate_encode(&want, &d), HD_OK); /* bit-identical fields */
    b.len = 0;
    assert_int_equal(hd_candidate_encode(&b, &c[i]), HD_OK);
    assert_int_equal(want.len, b.len);
    assert_memory_equal(want.data, b.data, b.len);
    free(want.data);
    assert_int_equal(d.index, i);
    assert_int_equal(d.n_periodic, 11 - i);
    assert_true(isnan(d.aw_worst) && isinf(d.objective));
    /* a short or longer payload is not a candidate */
    assert_int_equal(hd_candidate_decode(p, n - 1, &d), HD_EINVAL);
  }
  b.len = 0;
  assert_int_equal(hd_candidate_encode(&b, &c[2]), HD_OK);
  assert_int_equal(hd_journal_append_bytes(j, b.data, b.len), HD_OK);
  hd_journal_close(j);
  assert_int_equal(hd_journal_resume(&j, f->path, "design=1\n", err, sizeof err), HD_OK);
  assert_int_equal(hd_journal_pending(j), 3);
  hd_journal_remove(j);
  /* a sweep result's bytes are not a candidate */
  b.len = 0;
  assert_int_equal(hd_result_encode(&b, &f->res[0], 0), HD_OK);
  assert_int_equal(hd_candidate_decode(b.data, b.len, &d), HD_EINVAL);
  free(b.data);
}

/* Threads decoding at once (an MPI master and the resume of another run in one process,
 * or the bindings' threads): each result's reason comes back whole, for 4 threads x 200
 * decodes of 8 distinct reasons (the intern table is shared: without its lock two
 * threads can fill one slot, or read one half written). */
typedef struct dec_job {
  const fixture *f;
  hd_bytes b[8];
  int bad;
} dec_job;

static const char *const reasons[8] = {"r0: the first reason",  "r1: another one",
                                       "r2: a third",           "r3: and a fourth",
                                       "r4: five reasons",      "r5: six of them",
                                       "r6: seven, almost all", "r7: the last of eight"};

static void *decode_many(void *v) {
  dec_job *j = v;
  hd_point_result r;
  if (hd_point_result_init(&r, j->f->sw) != HD_OK) {
    j->bad = 1;
    return NULL;
  }
  for (int it = 0; it < 200; it++) {
    int k = it % 8;
    if (hd_result_decode(j->b[k].data, j->b[k].len, &r, NULL) != HD_OK || !r.why ||
        strcmp(r.why, reasons[k]) != 0)
      j->bad = 1;
  }
  hd_point_result_free(&r);
  return NULL;
}

static void test_concurrent_decode(void **state) {
  fixture *f = *state;
  dec_job job[4];
  pthread_t th[4];
  for (int t = 0; t < 4; t++) {
    memset(&job[t], 0, sizeof job[t]);
    job[t].f = f;
    for (int k = 0; k < 8; k++) {
      hd_point_result r = f->res[k % NPTS];
      r.why = reasons[k];
      assert_int_equal(hd_result_encode(&job[t].b[k], &r, 0), HD_OK);
    }
  }
  for (int t = 0; t < 4; t++)
    assert_int_equal(pthread_create(&th[t], NULL, decode_many, &job[t]), 0);
  for (int t = 0; t < 4; t++) {
    assert_int_equal(pthread_join(th[t], NULL), 0);
    assert_int_equal(job[t].bad, 0);
    for (int k = 0; k < 8; k++)
      free(job[t].b[k].data);
  }
}

static void test_fnv(void **state) {
  (void)state;
  /* the published FNV-1a 64 test vectors */
  assert_true(hd_fnv1a64("", 0, HD_FNV64_INIT) == 0xcbf29ce484222325ULL);
  assert_true(hd_fnv1a64("a", 1, HD_FNV64_INIT) == 0xaf63dc4c8601ec8cULL);
  assert_true(hd_fnv1a64("foobar", 6, HD_FNV64_INIT) == 0x85944171f73967e8ULL);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_fnv),
      cmocka_unit_test_setup_teardown(test_roundtrip, setup, teardown),
      cmocka_unit_test_setup_teardown(test_resume_and_append, setup, teardown),
      cmocka_unit_test_setup_teardown(test_torn_tail, setup, teardown),
      cmocka_unit_test_setup_teardown(test_refusals, setup, teardown),
      cmocka_unit_test_setup_teardown(test_candidates, setup, teardown),
      cmocka_unit_test_setup_teardown(test_concurrent_decode, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
