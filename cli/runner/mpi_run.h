/*
 * mpi_run.h - sweeps and design searches over MPI ranks (only with HD_HAVE_MPI, and only
 * when the process was started by an MPI launcher with more than one rank:
 * OMPI_COMM_WORLD_SIZE (Open MPI's mpirun), PMI_SIZE (MPICH's mpiexec, srun --mpi=pmi2) or
 * PMIX_RANK with SLURM_STEP_NUM_TASKS (srun --mpi=pmix) in the environment, or
 * HUMPDYN_MPI_INIT=1; a plain run never calls MPI_Init).
 *
 * Every rank runs the same command with the same arguments, so every rank builds the same
 * work in the same order. Rank 0 is the master and the only writer: in each distributed
 * call (a fresh-mode cli_sweep_execute call, or `design`'s candidates) it hands out chunks
 * of positions to the workers as they ask (dynamic balancing; the chunk size adapts, see
 * mpi_run.c), receives each chunk's results serialized (the journal's bytes:
 * hd_result_encode, hd_candidate_encode), and emits them in index order through the
 * command's callback (a reorder window of at most 2 chunks per worker and
 * CLI_MPI_BUFFER_BYTES). Rank 0 computes nothing itself. Workers compute their chunks
 * (hd_sweep_run_range; hd_design_run from a first candidate) and write nothing (their
 * outputs go to /dev/null, their stderr too; they exit 0: rank 0's status is the run's).
 * Calls rank 0 runs itself (follow mode) end the workers' part of that call at once; a
 * resumed call replays the journal on rank 0 and distributes the rest. `regions`
 * distributes its grid (one cli_sweep_execute call); its bisection rounds
 * (cli_points_execute, a few points each, on the command's own state) run on rank 0 with
 * its threads, while the workers pass them by without computing.
 *
 * Failures. mpirun (and srun --kill-on-bad-exit=1) ends every rank with SIGTERM when one
 * dies: rank 0 then stops at once, discards its outputs (their temporaries first: mpirun's
 * SIGKILL follows within 1 s), says so and keeps the journal, which holds every result it
 * has emitted (each record is written as it is emitted), so `--resume` continues with any
 * number of ranks or none. Where the launcher lets the others run on (srun without
 * --kill-on-bad-exit, mpirun --mca orte_enable_recovery 1) or a worker hangs, rank 0
 * notices a worker that keeps its chunk too long (HUMPDYN_MPI_TIMEOUT, see cli_mpi_init)
 * or an MPI error (MPI_ERRORS_RETURN), reports "MPI rank N stopped ...", and
 * cli_mpi_finish aborts the job (MPI_Abort) once the command has cleaned up. Workers stop
 * computing on SIGINT/SIGTERM and leave after a grace (they hold nothing worth keeping;
 * mpirun kills every rank as soon as one exits, so they must not leave before rank 0).
 */
#ifndef HUMPDYN_CLI_MPI_RUN_H
#define HUMPDYN_CLI_MPI_RUN_H

#include <stddef.h>

#include "humpdyn/io.h"
#include "humpdyn/journal.h"

/**
 * Before running @p command: MPI_Init when under an MPI launcher with several ranks
 * (HUMPDYN_MPI_INIT=1: always; 0: never; anything else is an error). Rank 0 reads
 * HUMPDYN_MPI_TIMEOUT (seconds a worker may keep a chunk before it is taken as stopped;
 * 0: never; unset: max(CLI_MPI_TIMEOUT_MIN_S, CLI_MPI_TIMEOUT_FACTOR x the slowest chunk
 * so far), counted once a first chunk has come back) and HUMPDYN_MPI_STATS (1: print one
 * `humpdyn: mpi stats: key=value ...` line to stderr at the end).
 * @return CLI_CONTINUE, or CLI_EXIT_USAGE after printing the error of a bad
 *         HUMPDYN_MPI_INIT (every process, before MPI_Init) or HUMPDYN_MPI_TIMEOUT (rank 0);
 *         pass it to cli_mpi_finish, which releases the workers.
 */
int cli_mpi_init(int *argc, char ***argv, const char *command);

/** 1 when this process is an MPI worker (rank > 0) of a distributed run. */
int cli_mpi_worker(void);

/** 1 when this process is the master (rank 0) of a run with workers (a distributed
 *  command). */
int cli_mpi_master(void);

/** Whether a worker takes part in command @p name (else it skips it). */
int cli_mpi_distributed(const char *name);

/** A worker's settings: no output, no journal, quiet. */
void cli_mpi_worker_settings(hd_settings *s);

/** At program end: release the workers (master) / wait for the release (worker), then
 *  MPI_Finalize. After a rank failure or an interrupt the master does not wait: it aborts
 *  the job (MPI_Abort with @p rc). @return @p rc on the master, 0 on a worker. */
int cli_mpi_finish(int rc);

/** Points per work unit of the batched engine (batch.h: block_lanes, 64 by default, 8
 *  SIMD vectors of 8 lanes): a sweep's chunk gives each worker thread at least one. */
#define CLI_MPI_SWEEP_UNIT 64

/**
 * The work of one distributed call: positions [0, points), independent of each other, so
 * that any chunking gives the same bytes. Every rank builds the same job (the same
 * command line), in the same order of calls.
 */
typedef struct cli_mpi_job {
  long points; /* positions of the call */
  long unit;   /* a chunk's positions at least (fewer when the call is small) */
  /* Worker: compute positions [first, first + count) and append each one's bytes to @p b
   * in order, framed by cli_mpi_frame_begin / cli_mpi_frame_end. Call cli_mpi_worker_poll
   * now and then (it leaves on SIGINT/SIGTERM). @return HD_OK or the chunk's error code. */
  int (*compute)(void *ctx, long first, long count, hd_bytes *b);
  void *ctx;
} cli_mpi_job;

/** Worker: start a position's bytes in @p b (room for its length). @return the frame's
 *  start, or (size_t)-1 when out of memory. */
size_t cli_mpi_frame_begin(hd_bytes *b);

/** Worker: end the position's bytes that began at @p at (writes their length). */
void cli_mpi_frame_end(hd_bytes *b, size_t at);

/** Worker: leave (after a grace) when SIGINT/SIGTERM came; else return at once. */
void cli_mpi_worker_poll(void);

/** Worker: serve one distributed call of @p job (the master's cli_mpi_run). @return
 *  HD_OK. */
int cli_mpi_serve(const cli_mpi_job *job);

/**
 * Master: run positions [@p from, job->points) on the workers (job->compute runs there)
 * and hand each position's bytes to @p emit in index order.
 * @return HD_OK; emit's nonzero return (as HD_ESINK / HD_STOPPED: negative / positive);
 *         HD_ENOMEM; a worker's failure code; HD_EIO when a rank stopped (a timeout or an
 *         MPI error: the message, "MPI rank N stopped ...", is in @p err; the workers are
 *         left as they are and cli_mpi_finish aborts the job).
 */
int cli_mpi_run(const cli_mpi_job *job, long from,
                int (*emit)(void *ctx, const unsigned char *p, size_t n), void *ctx, char *err,
                size_t errlen);

/** Master: end the workers' part of a call it ran itself. @return HD_OK, or HD_EIO when a
 *  worker did not answer (message in @p err, as cli_mpi_run). */
int cli_mpi_end_call(char *err, size_t errlen);

#endif
