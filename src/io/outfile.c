/*
 * outfile.c - atomic output files.
 *
 * The data goes to `<path>.tmp.<pid>` in the same directory (so rename(2) stays inside
 * one file system and is atomic), is flushed and fsync'ed, and only then renamed onto
 * the final name. A failed or aborted run unlinks the temporary: no half-written file
 * is ever left under the final name. "-" (or no path) writes straight to stdout.
 * An existing path that is not a regular file (a device such as /dev/null, a FIFO) is
 * written directly: renaming a temporary onto it would replace the device node itself.
 * A symbolic link is followed: the temporary goes beside the file it names, which is
 * replaced; the link stays.
 */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif
#ifndef _XOPEN_SOURCE
#define _XOPEN_SOURCE 700 /* realpath */
#endif

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "humpdyn/io.h"
#include "humpdyn/status.h"

static char *dup_text(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d)
    memcpy(d, s, n);
  return d;
}

static int open_stdout(hd_outfile *f) {
  f->fp = stdout;
  f->is_stdout = 1;
  return HD_OK;
}

/* A device, FIFO or socket: written in place, no temporary (f->tmp stays NULL). */
static int open_direct(hd_outfile *f, const char *path, const char *what, char *err,
                       size_t errlen) {
  f->path = dup_text(path);
  f->fp = f->path ? fopen(path, "w") : NULL;
  if (!f->fp) {
    int e = f->path ? errno : ENOMEM;
    free(f->path);
    f->path = NULL;
    if (err)
      snprintf(err, errlen, "%s %s: cannot open: %s", what, path, strerror(e));
    return HD_EIO;
  }
  return HD_OK;
}

/* The file a temporary of @p path is renamed onto: @p path, or the target of a symbolic
 * link (malloc'ed). NULL when out of memory (errno ENOMEM). */
static char *final_path(const char *path) {
  struct stat lst;
  char *real = NULL;
  if (lstat(path, &lst) == 0 && S_ISLNK(lst.st_mode))
    real = realpath(path, NULL);
  return real ? real : dup_text(path); /* realpath's buffer is malloc'ed too */
}

int hd_outfile_open(hd_outfile *f, const char *path, const char *what, char *err, size_t errlen) {
  struct stat st;
  size_t n;
  int fd;
  memset(f, 0, sizeof *f);
  if (!path || strcmp(path, "-") == 0)
    return open_stdout(f);
  if (stat(path, &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      if (err)
        snprintf(err, errlen, "%s %s: is a directory", what, path);
      return HD_EIO;
    }
    if (!S_ISREG(st.st_mode))
      return open_direct(f, path, what, err, errlen);
  }
  f->path = final_path(path);
  n = (f->path ? strlen(f->path) : 0) + 32;
  f->tmp = malloc(n);
  if (!f->path || !f->tmp) {
    hd_outfile_abort(f);
    if (err)
      snprintf(err, errlen, "%s %s: out of memory", what, path);
    return HD_ENOMEM;
  }
  snprintf(f->tmp, n, "%s.tmp.%ld", f->path, (long)getpid());
  fd = open(f->tmp, O_WRONLY | O_CREAT | O_EXCL, 0666);
  if (fd >= 0)
    f->fp = fdopen(fd, "w");
  if (fd < 0 || !f->fp) {
    int e = errno;
    if (fd >= 0) {
      close(fd);
      unlink(f->tmp);
    }
    free(f->tmp);
    f->tmp = NULL;
    free(f->path);
    f->path = NULL;
    if (err)
      snprintf(err, errlen, "%s %s: cannot create: %s", what, path, strerror(e));
    return HD_EIO;
  }
  return HD_OK;
}

static void release(hd_outfile *f) {
  free(f->path);
  free(f->tmp);
  f->path = f->tmp = NULL;
  f->fp = NULL;
}

int hd_outfile_commit(hd_outfile *f, const char *what, char *err, size_t errlen) {
  int e = 0;
  errno = 0;
  if (f->is_stdout) {
    if (fflush(f->fp) != 0 || ferror(f->fp)) {
      if (err)
        snprintf(err, errlen, "%s: writing to stdout failed: %s", what, strerror(errno));
      return HD_EIO;
    }
    return HD_OK;
  }
  if (!f->fp)
    return HD_EIO;
  if (!f->tmp) { /* written in place (a device or FIFO): nothing to sync or rename */
    if (fflush(f->fp) != 0 || ferror(f->fp))
      e = errno ? errno : EIO;
    if (fclose(f->fp) != 0 && !e)
      e = errno ? errno : EIO;
    f->fp = NULL;
    if (e && err)
      snprintf(err, errlen, "%s %s: write failed: %s", what, f->path, strerror(e));
    release(f);
    return e ? HD_EIO : HD_OK;
  }
  if (fflush(f->fp) != 0 || ferror(f->fp) || fsync(fileno(f->fp)) != 0)
    e = errno ? errno : EIO;
  if (fclose(f->fp) != 0 && !e)
    e = errno ? errno : EIO;
  f->fp = NULL;
  if (!e && rename(f->tmp, f->path) != 0)
    e = errno;
  if (e) {
    unlink(f->tmp);
    if (err)
      snprintf(err, errlen, "%s %s: write failed: %s", what, f->path, strerror(e));
    release(f);
    return HD_EIO;
  }
  release(f);
  return HD_OK;
}

void hd_outfile_abort(hd_outfile *f) {
  if (f->is_stdout) {
    if (f->fp)
      fflush(f->fp);
    f->fp = NULL;
    return;
  }
  if (f->fp)
    fclose(f->fp);
  if (f->tmp)
    unlink(f->tmp);
  release(f);
}

/* The pid of a temporary's name: "<digits>" or "<digits>.<digits>" after ".tmp."; 0 if
 * @p rest is not of that form. */
static long tmp_pid(const char *rest) {
  long pid = 0;
  const char *p = rest;
  if (*p < '0' || *p > '9')
    return 0;
  for (; *p >= '0' && *p <= '9'; p++) {
    if (pid > 99999999L)
      return 0;
    pid = 10 * pid + (*p - '0');
  }
  if (*p == '.') {
    if (p[1] < '0' || p[1] > '9')
      return 0;
    for (p++; *p >= '0' && *p <= '9'; p++)
      ;
  }
  return *p ? 0 : pid;
}

/* Whether process @p pid still runs: it exists (or is not ours to judge: EPERM) and is not a
 * zombie (a killed writer that its parent has not reaped yet holds no file open: its
 * temporary is stale; /proc/<pid>/stat's state after the command name, where /proc is). */
static int pid_alive(long pid) {
  if (kill((pid_t)pid, 0) != 0 && errno == ESRCH)
    return 0;
  char path[64], buf[512];
  snprintf(path, sizeof path, "/proc/%ld/stat", pid);
  FILE *f = fopen(path, "r");
  if (!f)
    return 1;
  size_t n = fread(buf, 1, sizeof buf - 1, f);
  fclose(f);
  buf[n] = '\0';
  const char *close = strrchr(buf, ')'); /* the command name may hold spaces and ')' */
  return !(close && close[1] == ' ' && (close[2] == 'Z' || close[2] == 'X'));
}

int hd_outfile_remove_stale(const char *path) {
  struct stat st;
  int removed = 0;
  if (!path || strcmp(path, "-") == 0)
    return 0;
  if (stat(path, &st) == 0 && !S_ISREG(st.st_mode))
    return 0; /* written in place: no temporaries */
  char *fin = final_path(path);
  if (!fin)
    return -1;
  char *slash = strrchr(fin, '/');
  const char *base = slash ? slash + 1 : fin;
  size_t nb = strlen(base);
  if (slash == fin)
    fin[0] = '\0'; /* "/name": the directory is "/" */
  else if (slash)
    *slash = '\0';
  const char *dir = slash ? (fin[0] ? fin : "/") : ".";
  DIR *d = opendir(dir);
  if (!d) {
    free(fin);
    return -1;
  }
  struct dirent *e;
  while ((e = readdir(d)) != NULL) {
    const char *name = e->d_name;
    if (strncmp(name, base, nb) != 0 || strncmp(name + nb, ".tmp.", 5) != 0)
      continue;
    long pid = tmp_pid(name + nb + 5);
    if (pid <= 0 || pid == (long)getpid())
      continue;
    if (pid_alive(pid))
      continue; /* its process lives (or is not ours to judge): not stale */
    size_t n = strlen(dir) + strlen(name) + 2;
    char *full = malloc(n);
    if (!full)
      break;
    snprintf(full, n, "%s/%s", dir, name);
    struct stat fst;
    if (lstat(full, &fst) == 0 && S_ISREG(fst.st_mode) && unlink(full) == 0)
      removed++;
    free(full);
  }
  closedir(d);
  free(fin);
  return removed;
}
