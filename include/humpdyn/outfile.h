/**
 * @file outfile.h
 * @brief Atomic output files: a temporary beside the target, renamed into place when complete (part of humpdyn/io.h).
 */
#ifndef HUMPDYN_OUTFILE_H
#define HUMPDYN_OUTFILE_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------------------ */
/* Atomic output files                                                                   */
/* ------------------------------------------------------------------------------------ */

/**
 * An output file written under a temporary name `<path>.tmp.<pid>` in the same
 * directory and renamed onto @p path only on success, so that a failed or interrupted
 * run leaves no half-written file. Path NULL or "-" writes to stdout directly. An existing
 * path that is not a regular file (/dev/null, a FIFO) is written in place (renaming onto
 * it would replace the device node); a symbolic link is followed (its target is replaced).
 */
typedef struct hd_outfile {
  FILE *fp;      /**< where to write */
  char *path;    /**< final path (owned), NULL for stdout */
  char *tmp;     /**< temporary path (owned), NULL for stdout */
  int is_stdout; /**< 1 when writing to stdout */
} hd_outfile;

/**
 * Create the temporary file (exclusively, mode 0666 & ~umask). @p what names the option
 * in messages ("--out"). @return HD_OK or HD_EIO / HD_ENOMEM with a message.
 */
int hd_outfile_open(hd_outfile *f, const char *path, const char *what, char *err, size_t errlen);

/**
 * Flush, fsync, close and rename onto the final path (stdout: flush only).
 * On any failure the temporary is removed. @return HD_OK or HD_EIO with a message.
 */
int hd_outfile_commit(hd_outfile *f, const char *what, char *err, size_t errlen);

/** Close and unlink the temporary (stdout: flush only). Safe to call twice. */
void hd_outfile_abort(hd_outfile *f);

/**
 * Remove the temporaries that runs writing @p path left behind when they were killed
 * (SIGKILL, a crash): the regular files `<path>.tmp.<pid>` and `<path>.tmp.<pid>.<n>`
 * (figures) beside the file @p path names (a symbolic link: beside its target, where
 * hd_outfile_open puts them) whose process <pid> no longer exists or is a zombie (killed,
 * not yet reaped: it holds no file open). Never this process's
 * own, never one of a live process, never a file of another name. Stdout, devices, FIFOs:
 * nothing to do. @return the number removed, or -1 when the directory cannot be read.
 */
int hd_outfile_remove_stale(const char *path);

#ifdef __cplusplus
}
#endif
#endif
