/*
 * mpi_run.h - fresh-mode sweeps over MPI ranks (only with HD_HAVE_MPI, and only when the
 * process was started by mpirun with more than one rank: OMPI_COMM_WORLD_SIZE or
 * PMI_SIZE in the environment; a plain run never calls MPI_Init).
 *
 * Every rank runs the same command with the same arguments, so every rank builds the same
 * sweeps in the same order. Rank 0 is the master and the only writer: in each
 * cli_sweep_execute call it hands out chunks of positions to the workers as they ask,
 * receives each chunk's results serialized (hd_result_encode, the journal's bytes),
 * and emits them in index order through the command's callback (a reorder window of at
 * most 2 chunks per worker). Workers compute their chunks with hd_sweep_run_range() and
 * write nothing (their outputs go to /dev/null, their stderr too; they exit 0: rank 0's
 * status is the run's). Calls rank 0 runs itself (follow mode, a resumed call) end the
 * workers' part of that call at once. `regions` is not distributed (its bisection works
 * on the command's own state): its workers skip the command.
 */
#ifndef HUMPDYN_CLI_MPI_RUN_H
#define HUMPDYN_CLI_MPI_RUN_H

#include <stddef.h>

#include "humpdyn/io.h"
#include "humpdyn/journal.h"
#include "humpdyn/sweep.h"

/** Before running @p command: MPI_Init when under mpirun with several ranks. */
void cli_mpi_init(int *argc, char ***argv, const char *command);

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
 *  MPI_Finalize. @return @p rc on the master, 0 on a worker. */
int cli_mpi_finish(int rc);

/** Worker: serve one cli_sweep_execute call of @p sw (fresh mode). @return HD_OK. */
int cli_mpi_serve(const hd_sweep *sw, int (*encode)(hd_bytes *b, const hd_point_result *r));

/**
 * Master: run @p sw (fresh mode, all of it) on the workers and hand the serialized results
 * to @p emit in index order. @return HD_OK, emit's nonzero return (as HD_ESINK /
 * HD_STOPPED: negative / positive), HD_ENOMEM, or a worker's failure code.
 */
int cli_mpi_run(const hd_sweep *sw, int threads,
                int (*emit)(void *ctx, const unsigned char *p, size_t n), void *ctx);

/** Master: end the workers' part of a call it ran itself. */
void cli_mpi_end_call(void);

#endif
