/*
 * settings_ini.c - settings from an INI file (inih) and from --set SECTION.KEY=VALUE.
 *
 * Both go through the key table of settings.c: an unknown section or key is an error
 * naming it and listing the known ones; values are parsed strictly by hd_settings_set().
 * inih reports only the line of the first error, so the file is fed through a reader
 * that counts lines: a handler error then carries its own line number too.
 */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif

#include <errno.h>
#include <ini.h>
#include <stdio.h>
#include <string.h>

#include "humpdyn/io.h"
#include "humpdyn/status.h"

static const char *const sections[] = {"vehicle", "road", "solver", "run", NULL};

static int known_section(const char *name) {
  for (size_t i = 0; sections[i]; i++)
    if (strcmp(sections[i], name) == 0)
      return 1;
  return 0;
}

/* "ms mu k1 ..." for the keys of one section. */
static void list_keys(const char *section, char *buf, size_t len) {
  size_t n, used = 0;
  const hd_key *k = hd_settings_keys(&n);
  buf[0] = '\0';
  for (size_t i = 0; i < n && used + 1 < len; i++) {
    if (strcmp(k[i].section, section) != 0)
      continue;
    int w = snprintf(buf + used, len - used, "%s%s", used ? " " : "", k[i].name);
    if (w < 0)
      break;
    used += (size_t)w;
  }
}

/* Find the key or explain why not ("unknown section [x] ..." / "unknown key ..."). */
static const hd_key *find_or_explain(const char *section, const char *name, char *why, size_t len) {
  char known[256];
  const hd_key *k;
  if (!known_section(section)) {
    snprintf(why, len, "unknown section [%s] (sections: vehicle, road, solver, run)", section);
    return NULL;
  }
  k = hd_settings_find_key(section, name);
  if (!k) {
    list_keys(section, known, sizeof known);
    snprintf(why, len, "unknown key '%s' in section [%s] (keys: %s)", name, section, known);
  }
  return k;
}

/* ---- --set ------------------------------------------------------------------------ */

int hd_settings_apply_set(hd_settings *s, const char *assignment, char *err, size_t errlen) {
  char section[64], name[64], why[400];
  const char *eq = strchr(assignment, '=');
  const char *dot = eq ? memchr(assignment, '.', (size_t)(eq - assignment)) : NULL;
  size_t ls = dot ? (size_t)(dot - assignment) : 0;
  size_t ln = dot ? (size_t)(eq - dot - 1) : 0;
  const hd_key *k;
  if (!eq || !dot || ls == 0 || ln == 0 || ls >= sizeof section || ln >= sizeof name) {
    if (err)
      snprintf(err, errlen, "--set '%s': expected SECTION.KEY=VALUE (e.g. vehicle.ms=300)",
               assignment);
    return HD_EINVAL;
  }
  memcpy(section, assignment, ls);
  section[ls] = '\0';
  memcpy(name, dot + 1, ln);
  name[ln] = '\0';
  k = find_or_explain(section, name, why, sizeof why);
  if (!k) {
    if (err)
      snprintf(err, errlen, "--set %s: %s", assignment, why);
    return HD_EINVAL;
  }
  return hd_settings_set(s, k, eq + 1, HD_SRC_SET, NULL, err, errlen);
}

/* ---- INI file --------------------------------------------------------------------- */

typedef struct ini_ctx {
  hd_settings *s;
  FILE *fp;
  const char *path;
  int line; /* line being parsed (1-based) */
  int at_line_start;
  int failed;    /* a handler error was recorded ... */
  int fail_line; /* ... at this line */
  char *err;
  size_t errlen;
} ini_ctx;

static char *counting_reader(char *str, int num, void *stream) {
  ini_ctx *c = stream;
  char *r;
  if (c->at_line_start)
    c->line++;
  r = fgets(str, num, c->fp);
  if (r) {
    size_t n = strlen(r);
    c->at_line_start = n > 0 && r[n - 1] == '\n';
  }
  return r;
}

static int on_key(void *user, const char *section, const char *name, const char *value) {
  ini_ctx *c = user;
  char where[300], why[400];
  const hd_key *k;
  if (c->failed)
    return 0;
  c->fail_line = c->line;
  snprintf(where, sizeof where, "%s:%d", c->path, c->line);
  if (!section[0]) {
    if (c->err)
      snprintf(c->err, c->errlen,
               "%s: key '%s' outside any section (sections: vehicle, road, "
               "solver, run)",
               where, name);
    c->failed = 1;
    return 0;
  }
  k = find_or_explain(section, name, why, sizeof why);
  if (!k) {
    if (c->err)
      snprintf(c->err, c->errlen, "%s: %s", where, why);
    c->failed = 1;
    return 0;
  }
  if (hd_settings_set(c->s, k, value, HD_SRC_CONFIG, where, c->err, c->errlen) != HD_OK) {
    c->failed = 1;
    return 0;
  }
  return 1;
}

int hd_settings_load_ini(hd_settings *s, const char *path, char *err, size_t errlen) {
  ini_ctx c;
  int rc;
  memset(&c, 0, sizeof c);
  c.s = s;
  c.path = path;
  c.at_line_start = 1;
  c.err = err;
  c.errlen = errlen;
  c.fp = fopen(path, "r");
  if (!c.fp) {
    if (err)
      snprintf(err, errlen, "--config %s: cannot open: %s", path, strerror(errno));
    return HD_EIO;
  }
  rc = ini_parse_stream(counting_reader, &c, on_key, &c);
  if (ferror(c.fp)) {
    if (err)
      snprintf(err, errlen, "--config %s: read error: %s", path, strerror(errno));
    fclose(c.fp);
    return HD_EIO;
  }
  fclose(c.fp);
  if (rc == 0)
    return HD_OK;
  if ((!c.failed || rc < c.fail_line) && err) {
    if (rc > 0)
      snprintf(err, errlen, "%s:%d: syntax error (expected [section] or key = value)", path, rc);
    else
      snprintf(err, errlen, "--config %s: cannot parse (out of memory)", path);
  }
  return rc > 0 ? HD_EINVAL : HD_ENOMEM;
}
