/*
 * harness_ini.c - fuzz_ini: an INI file and --set overrides through the functions the
 * CLI uses (hd_settings_load_ini, hd_settings_apply_set, hd_settings_resolve,
 * hd_settings_to_params), then hd_model_init, hd_solver_alloc and the JSON summary.
 *
 * Input: the INI text (any bytes), optionally followed by a line "@@set" and then one
 * SECTION.KEY=VALUE assignment per line. The text goes to a per-process temporary file,
 * removed before returning (the loader takes a path, as the CLI gives it one).
 *
 * Properties: every message is one line; a loaded setting is finite, in its key's range,
 * and formats to text that parses back to the same value; a model accepted by
 * hd_model_init has a finite positive period and finite static deflections.
 */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"
#include "humpdyn/humpdyn.h"
#include "humpdyn/io.h"

#define SET_MARK "\n@@set\n"

static const char *temp_path(void) {
  static char path[512];
  if (!path[0]) {
    const char *dir = getenv("TMPDIR");
    snprintf(path, sizeof path, "%s/humpdyn-fuzz-ini.%ld.ini", dir && dir[0] ? dir : "/tmp",
             (long)getpid());
  }
  return path;
}

/* Every key: in range, finite, and format -> parse gives the same bits. */
static void check_settings(const hd_settings *s) {
  size_t n;
  const hd_key *k = hd_settings_keys(&n);
  for (size_t i = 0; i < n; i++) {
    char text[64], err[512];
    hd_settings copy = *s;
    const char *base = (const char *)s + k[i].offset;
    hd_settings_format(s, &k[i], text, sizeof text);
    if (hd_settings_set(&copy, &k[i], text, HD_SRC_SET, NULL, err, sizeof err) != HD_OK)
      hd_fuzz_fail("a stored setting does not parse back", err);
    if (memcmp(base, (const char *)&copy + k[i].offset,
               k[i].type == HD_KEY_DOUBLE ? sizeof(double)
               : k[i].type == HD_KEY_LONG ? sizeof(long)
                                          : sizeof(int)) != 0)
      hd_fuzz_fail("a stored setting does not round-trip through its text", text);
    if (k[i].type == HD_KEY_DOUBLE) {
      double d;
      memcpy(&d, base, sizeof d);
      if (!isfinite(d))
        hd_fuzz_fail("a stored double is not finite", k[i].name);
    }
  }
}

static void check_model(const hd_model *m) {
  const hd_road *r = &m->road;
  if (!(isfinite(r->period) && r->period > 0 && isfinite(r->freq) && r->freq > 0))
    hd_fuzz_fail("an accepted road has a bad period or frequency", NULL);
  if (!(r->duty > 0 && r->duty < 1))
    hd_fuzz_fail("an accepted road has a duty outside (0, 1)", NULL);
  if (!(isfinite(m->veh.delta_s) && m->veh.delta_s > 0 && isfinite(m->veh.delta_u)))
    hd_fuzz_fail("an accepted vehicle has bad static deflections", NULL);
}

/* The JSON summary of these settings and this model (printed to nowhere). */
static void summary(const hd_settings *s, const hd_model *m) {
  static FILE *null_fp;
  hd_summary *j;
  if (!null_fp)
    null_fp = fopen("/dev/null", "w");
  j = hd_summary_alloc("fuzz", s, m);
  if (!j)
    return;
  if (null_fp)
    hd_summary_dump(j, null_fp);
  hd_summary_free(j);
}

/* Apply each line of [p, end) as --set; stop at the first error, as the CLI does. */
static int apply_sets(hd_settings *s, const char *p, const char *end, char *err, size_t errlen) {
  while (p < end) {
    const char *nl = memchr(p, '\n', (size_t)(end - p));
    size_t len = nl ? (size_t)(nl - p) : (size_t)(end - p);
    char *line = malloc(len + 1);
    int rc;
    if (!line)
      return HD_ENOMEM;
    memcpy(line, p, len);
    line[len] = '\0';
    rc = hd_settings_apply_set(s, line, err, errlen);
    free(line);
    if (rc != HD_OK)
      return rc;
    p += len + (nl ? 1 : 0);
  }
  return HD_OK;
}

int hd_fuzz_ini(const uint8_t *data, size_t size) {
  const char *text = (const char *)data, *mark = NULL;
  size_t ini_len = size;
  char err[1024];
  hd_settings s;
  hd_model m;
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_solver_config sc;
  hd_run_spec rs;
  FILE *fp;
  int rc;

  for (size_t i = 0; i + sizeof SET_MARK - 1 <= size; i++)
    if (memcmp(text + i, SET_MARK, sizeof SET_MARK - 1) == 0) {
      mark = text + i;
      break;
    }
  if (mark)
    ini_len = (size_t)(mark - text) + 1; /* keep the newline that ends the INI text */

  fp = fopen(temp_path(), "wb");
  if (!fp)
    hd_fuzz_fail("cannot create the temporary INI file", temp_path());
  if (ini_len && fwrite(text, 1, ini_len, fp) != ini_len)
    hd_fuzz_fail("cannot write the temporary INI file", temp_path());
  if (fclose(fp) != 0)
    hd_fuzz_fail("cannot close the temporary INI file", temp_path());

  hd_settings_default(&s);
  err[0] = '\0';
  rc = hd_settings_load_ini(&s, temp_path(), err, sizeof err);
  remove(temp_path());
  if (rc == HD_OK && mark)
    rc = apply_sets(&s, mark + sizeof SET_MARK - 1, text + size, err, sizeof err);
  if (rc != HD_OK) {
    hd_fuzz_check_message(err, sizeof err);
    return 0;
  }
  check_settings(&s);
  if (hd_settings_resolve(&s, err, sizeof err) != HD_OK) {
    hd_fuzz_check_message(err, sizeof err);
    return 0;
  }
  hd_settings_to_params(&s, &vp, &rp, &sc, &rs);
  err[0] = '\0';
  rc = hd_model_init(&m, &vp, &rp, err, sizeof err);
  if (rc != HD_OK) {
    hd_fuzz_check_message(err, sizeof err);
    summary(&s, NULL);
    return 0;
  }
  check_model(&m);
  hd_model_solver_config(&m, &sc);
  {
    hd_solver *solver = hd_solver_alloc(&sc, 4, err, sizeof err);
    if (!solver)
      hd_fuzz_fail("settings accepted by the io layer are refused by hd_solver_alloc", err);
    hd_solver_free(solver);
  }
  summary(&s, &m);
  return 0;
}
