/*
 * cmd_info.c - `humpdyn info`: the parameters used and the derived quantities, as
 * `key,value` rows: every settings key as SECTION.KEY (the spelling of --set), then
 * f_hz T_s phi L_m S_m S0_m H_m V_ms speed_kmh delta_s_m delta_u_m derived.
 * All SI unless the name says otherwise (docs/physics.md §1).
 */
#include <string.h>

#include "cli.h"
#include "run.h"

static int write_keys(FILE *fp, const hd_settings *s) {
  size_t n;
  const hd_key *k = hd_settings_keys(&n);
  char name[64], value[64];
  for (size_t i = 0; i < n; i++) {
    snprintf(name, sizeof name, "%s.%s", k[i].section, k[i].name);
    if (hd_csv_kv_text(fp, name, hd_settings_format(s, &k[i], value, sizeof value)) != HD_OK)
      return HD_EIO;
  }
  return HD_OK;
}

/* Returns HD_OK, HD_EIO, or HD_EINVAL with *bad naming a non-finite quantity. */
static int write_derived(FILE *fp, const hd_settings *s, const hd_model *m, const char **bad) {
  const hd_road *r = &m->road;
  const char *names[] = {"f_hz", "T_s",  "phi",       "L_m",       "S_m",      "S0_m",
                         "H_m",  "V_ms", "speed_kmh", "delta_s_m", "delta_u_m"};
  double values[] = {r->freq,          r->period,      r->duty,       r->period_len,
                     r->p.width,       r->p.gap,       r->p.height,   r->p.speed,
                     s->run.speed_kmh, m->veh.delta_s, m->veh.delta_u};
  for (size_t i = 0; i < sizeof values / sizeof values[0]; i++) {
    int rc = hd_csv_kv_double(fp, names[i], values[i]);
    if (rc != HD_OK) {
      *bad = names[i];
      return rc;
    }
  }
  return hd_csv_kv_text(fp, "derived", hd_derived_text(s->road.derived));
}

static int write_info(cli_run *r) {
  const char *bad = NULL;
  int rc = write_keys(r->out.fp, &r->set);
  if (rc == HD_OK)
    rc = write_derived(r->out.fp, &r->set, &r->model, &bad);
  if (rc == HD_OK)
    return CLI_CONTINUE;
  if (rc == HD_EINVAL)
    cli_error("%s is not finite with these parameters; no output written", bad);
  else
    cli_error("--out %s: write failed", r->set.out_path ? r->set.out_path : "-");
  return CLI_EXIT_FAIL;
}

int cmd_info(const cli_command *cmd, int argc, char **argv) {
  static const char *const cols[] = {"key", "value"};
  cli_run r;
  int rc = cli_setup_model(&r, cmd, argc, argv);
  if (rc == CLI_CONTINUE)
    rc = cli_check_outputs(&r.set, NULL, NULL, 0);
  if (rc == CLI_CONTINUE)
    rc = cli_open_out(&r, cols, 2);
  if (rc == CLI_CONTINUE)
    rc = write_info(&r);
  if (rc == CLI_CONTINUE)
    rc = cli_finish(&r, NULL, NULL, NULL, NULL);
  cli_cleanup(&r);
  return rc;
}
