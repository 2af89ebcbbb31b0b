/*
 * hd_bind_shim.h - force-included (-include) into every cli source file that the binding
 * core compiles into humpdyn_bind (never into the humpdyn executable). It reroutes, by
 * macros, the few places where the CLI touches the process rather than its own data:
 *   stderr              -> the calling thread's capture stream (cli_error, warnings);
 *   hd_outfile_open/commit/abort
 *                       -> --out (stdout) and --summary go to the calling thread's
 *                          memory streams; any other file is refused;
 *   sigaction(...)      -> a no-op: no signal handler is installed in the host process;
 *   main                -> humpdyn_bind_cli_main (cli/humpdyn.c's main is never called).
 * The cli sources themselves are compiled unchanged.
 */
#ifndef HUMPDYN_BIND_SHIM_H
#define HUMPDYN_BIND_SHIM_H

#ifndef _XOPEN_SOURCE
#define _XOPEN_SOURCE 700 /* cli/runner/run.c wants realpath; it must come before the first header */
#endif
#include <signal.h>
#include <stdio.h>

#include "humpdyn/io.h"
#include "humpdyn/status.h"

FILE *hd_bind_stderr(void);
int hd_bind_outfile_open(hd_outfile *f, const char *path, const char *what, char *err,
                         size_t errlen);
int hd_bind_outfile_commit(hd_outfile *f, const char *what, char *err, size_t errlen);
void hd_bind_outfile_abort(hd_outfile *f);
int hd_bind_sigaction(int sig, const struct sigaction *act, struct sigaction *old);

#ifndef HD_BIND_SHIM_SELF
#undef stderr
#define stderr (hd_bind_stderr())
#define hd_outfile_open hd_bind_outfile_open
#define hd_outfile_commit hd_bind_outfile_commit
#define hd_outfile_abort hd_bind_outfile_abort
#define sigaction(sig, act, old) hd_bind_sigaction(sig, act, old)
#endif

#endif
