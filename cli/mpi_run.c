/*
 * mpi_run.c - fresh-mode sweeps over MPI ranks (see mpi_run.h). Without HD_HAVE_MPI every
 * function is a stub of a single-process run.
 *
 * Protocol (tags): worker -> master TAG_REQ (nothing: "give me work") or TAG_RES (the
 * results of its last chunk: i64 status, i64 first, i64 count, then per result u32 length
 * and hd_result_encode's bytes; it asks for more at the same time); master -> worker, one
 * reply per message: TAG_UNIT (i64 first, i64 count), TAG_ENDCALL (this sweep is done) or
 * TAG_QUIT (the run is over: finalize and leave).
 */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif

#include "mpi_run.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "humpdyn/status.h"

#ifdef HD_HAVE_MPI
#include <mpi.h>

enum {
  TAG_REQ = 1,
  TAG_RES,
  TAG_UNIT,
  TAG_ENDCALL,
  TAG_QUIT
};

static int g_rank, g_size = 1, g_on, g_dist;

void cli_mpi_init(int *argc, char ***argv, const char *command) {
  const char *n = getenv("OMPI_COMM_WORLD_SIZE");
  if (!n)
    n = getenv("PMI_SIZE");
  if (!n || atoi(n) < 2)
    return;
  if (MPI_Init(argc, argv) != MPI_SUCCESS)
    return;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  g_on = g_size > 1;
  g_dist = cli_mpi_distributed(command);
  if (g_on && g_rank > 0) {
    /* workers are silent: rank 0 reports */
    if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr))
      return;
  }
}

int cli_mpi_worker(void) { return g_on && g_rank > 0; }
int cli_mpi_master(void) { return g_on && g_dist && g_rank == 0; }

int cli_mpi_distributed(const char *name) {
  return strcmp(name, "bifurcation") == 0 || strcmp(name, "comfort") == 0 ||
         strcmp(name, "map") == 0;
}

void cli_mpi_worker_settings(hd_settings *s) {
  if (!cli_mpi_worker())
    return;
  s->out_path = "/dev/null";
  if (s->json_path)
    s->json_path = "/dev/null";
  if (s->summary_path)
    s->summary_path = "/dev/null";
  s->plot_path = NULL;
  s->quiet = 1;
  s->resume = 0;
}

static void put64(unsigned char *p, uint64_t v) {
  for (int i = 0; i < 8; i++)
    p[i] = (unsigned char)(v >> (8 * i));
}
static uint64_t get64(const unsigned char *p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; i++)
    v |= (uint64_t)p[i] << (8 * i);
  return v;
}

/* Receive any message into a malloc'd buffer. */
static unsigned char *recv_any(int src, MPI_Status *st, int *n) {
  /* wait without spinning (Open MPI's blocking probe polls at 100 % of a core, which the
   * workers need): test, then sleep 0.2 ms */
  for (int flag = 0;;) {
    MPI_Iprobe(src, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, st);
    if (flag)
      break;
    struct timespec ts = {0, 200000};
    nanosleep(&ts, NULL);
  }
  MPI_Get_count(st, MPI_BYTE, n);
  unsigned char *b = malloc(*n ? (size_t)*n : 1);
  MPI_Recv(b, *n, MPI_BYTE, st->MPI_SOURCE, st->MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return b;
}

static void send_tag(int dst, int tag, const void *p, int n) {
  MPI_Send((void *)p, n, MPI_BYTE, dst, tag, MPI_COMM_WORLD);
}

int cli_mpi_finish(int rc) {
  if (!g_on)
    return rc;
  if (g_rank == 0) {
    for (int w = 1; w < g_size; w++) {
      MPI_Status st;
      int n;
      free(recv_any(MPI_ANY_SOURCE, &st, &n));
      send_tag(st.MPI_SOURCE, TAG_QUIT, NULL, 0);
    }
    MPI_Finalize();
    return rc;
  }
  MPI_Status st;
  int n;
  send_tag(0, TAG_REQ, NULL, 0);
  free(recv_any(0, &st, &n));
  MPI_Finalize();
  return 0;
}

typedef struct wctx {
  hd_bytes *b;
  int (*encode)(hd_bytes *b, const hd_point_result *r);
  int bad;
} wctx;

static int w_point(void *v, const hd_point_result *r) {
  wctx *w = v;
  size_t at = w->b->len;
  if (w->b->len + 4 > w->b->cap) {
    size_t cap = w->b->cap ? 2 * w->b->cap : 65536;
    unsigned char *d = realloc(w->b->data, cap);
    if (!d)
      return -1;
    w->b->data = d;
    w->b->cap = cap;
  }
  w->b->len += 4;
  if (w->encode(w->b, r) != HD_OK)
    return -1;
  uint32_t n = (uint32_t)(w->b->len - at - 4);
  for (int i = 0; i < 4; i++)
    w->b->data[at + (size_t)i] = (unsigned char)(n >> (8 * i));
  return 0;
}

int cli_mpi_serve(const hd_sweep *sw, int (*encode)(hd_bytes *b, const hd_point_result *r)) {
  hd_bytes b = {0};
  int tag = TAG_REQ;
  for (;;) {
    MPI_Status st;
    int n;
    if (tag == TAG_REQ)
      send_tag(0, TAG_REQ, NULL, 0);
    else
      send_tag(0, TAG_RES, b.data, (int)b.len);
    unsigned char *m = recv_any(0, &st, &n);
    if (st.MPI_TAG == TAG_QUIT) {
      free(m);
      free(b.data);
      MPI_Finalize();
      exit(0);
    }
    if (st.MPI_TAG != TAG_UNIT || n != 16) {
      free(m);
      break;
    }
    long first = (long)get64(m), count = (long)get64(m + 8);
    free(m);
    b.len = 0;
    if (b.cap < 24) {
      b.data = realloc(b.data, 65536);
      b.cap = b.data ? 65536 : 0;
    }
    if (!b.data)
      return HD_ENOMEM;
    b.len = 24;
    wctx w = {&b, encode, 0};
    hd_sweep_sinks sinks = {&w, w_point, NULL};
    int rc = hd_sweep_run_range(sw, HD_DIR_UP, first, count, NULL, &sinks, NULL);
    put64(b.data, (uint64_t)(int64_t)rc);
    put64(b.data + 8, (uint64_t)first);
    put64(b.data + 16, (uint64_t)count);
    tag = TAG_RES;
  }
  free(b.data);
  return HD_OK;
}

void cli_mpi_end_call(void) {
  if (!cli_mpi_master())
    return;
  for (int w = 1; w < g_size; w++) {
    MPI_Status st;
    int n;
    free(recv_any(MPI_ANY_SOURCE, &st, &n));
    send_tag(st.MPI_SOURCE, TAG_ENDCALL, NULL, 0);
  }
}

int cli_mpi_run(const hd_sweep *sw, int threads,
                int (*emit)(void *ctx, const unsigned char *p, size_t n), void *ctx) {
  long P = hd_sweep_get_config(sw)->points;
  int W = g_size - 1;
  long chunk = 4L * (threads < 1 ? 1 : threads);
  if (chunk * 4 * W > P)
    chunk = P / (4L * W) > 0 ? P / (4L * W) : 1;
  long nchunks = (P + chunk - 1) / chunk, next = 0, emitted = 0, window = 2L * W;
  unsigned char **slot = calloc((size_t)nchunks, sizeof *slot);
  int *idle = calloc((size_t)W, sizeof *idle), nidle = 0, ended = 0, rc = HD_OK;
  if (!slot || !idle) {
    free(slot);
    free(idle);
    cli_mpi_end_call();
    return HD_ENOMEM;
  }
  while (ended < W) {
    MPI_Status st;
    int n;
    unsigned char *m = recv_any(MPI_ANY_SOURCE, &st, &n);
    if (st.MPI_TAG == TAG_RES) {
      long first = n >= 24 ? (long)get64(m + 8) : -1;
      int wrc = n >= 24 ? (int)(int64_t)get64(m) : HD_EINVAL;
      if (wrc != HD_OK || first < 0 || first % chunk || first / chunk >= nchunks) {
        if (rc == HD_OK)
          rc = wrc != HD_OK ? wrc : HD_EINVAL;
        free(m);
      } else {
        slot[first / chunk] = m;
      }
    } else {
      free(m);
    }
    idle[nidle++] = st.MPI_SOURCE;
    /* emit what is complete, in order */
    while (rc == HD_OK && emitted < nchunks && slot[emitted]) {
      const unsigned char *p = slot[emitted] + 24;
      long cnt = (long)get64(slot[emitted] + 16);
      /* the records one after the other, each with its length */
      for (long k = 0; k < cnt && rc == HD_OK; k++) {
        uint32_t len =
            (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
        int er = emit(ctx, p + 4, len);
        if (er)
          rc = er > 0 ? HD_STOPPED : HD_ESINK;
        p += 4 + len;
      }
      free(slot[emitted]);
      slot[emitted] = NULL;
      emitted++;
    }
    /* hand out work to idle workers, within the window; end them when all is handed out
     * (or after a failure) */
    while (nidle) {
      int w = idle[nidle - 1];
      if (rc == HD_OK && next < nchunks) {
        if (next - emitted >= window)
          break;
        unsigned char u[16];
        long first = next * chunk, cnt = first + chunk > P ? P - first : chunk;
        put64(u, (uint64_t)first);
        put64(u + 8, (uint64_t)cnt);
        send_tag(w, TAG_UNIT, u, 16);
        next++;
      } else if (rc != HD_OK || emitted == nchunks) {
        send_tag(w, TAG_ENDCALL, NULL, 0);
        ended++;
      } else {
        break; /* all handed out, results pending: the idle ones wait */
      }
      nidle--;
    }
  }
  for (long k = 0; k < nchunks; k++)
    free(slot[k]);
  free(slot);
  free(idle);
  return rc;
}

#else /* !HD_HAVE_MPI */

void cli_mpi_init(int *argc, char ***argv, const char *command) {
  (void)argc;
  (void)argv;
  (void)command;
}
int cli_mpi_worker(void) { return 0; }
int cli_mpi_master(void) { return 0; }
int cli_mpi_distributed(const char *name) {
  (void)name;
  return 0;
}
void cli_mpi_worker_settings(hd_settings *s) { (void)s; }
int cli_mpi_finish(int rc) { return rc; }
int cli_mpi_serve(const hd_sweep *sw, int (*encode)(hd_bytes *b, const hd_point_result *r)) {
  (void)sw;
  (void)encode;
  return HD_OK;
}
int cli_mpi_run(const hd_sweep *sw, int threads,
                int (*emit)(void *ctx, const unsigned char *p, size_t n), void *ctx) {
  (void)sw;
  (void)threads;
  (void)emit;
  (void)ctx;
  return HD_EINVAL;
}
void cli_mpi_end_call(void) {}

#endif
