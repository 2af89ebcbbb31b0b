/*
 * road_derive.c - the road geometry from the user's inputs (docs/physics.md §2.5) and the
 * conversion of settings to library parameters.
 *
 * L = S + S0, phi = S / L. The user may give any consistent pair of (S, S0, phi); with
 * only phi, `keep` decides: width kept (S0 = S/phi - S) or period kept (S = phi L).
 * Precedence decides which inputs count as explicit: a width or gap set at a lower
 * precedence than the duty (e.g. in the config file, with --duty on the command line)
 * is overridden, one set at the same or a higher precedence must agree.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "humpdyn/io.h"
#include "humpdyn/status.h"

/* Relative tolerance for "S/(S+S0) agrees with phi": well above the round-off of the
 * division (a few DBL_EPSILON), well below any duty a user would type. */
#define DUTY_AGREE_RTOL 1e-9

static unsigned char src_of(const hd_settings *s, const char *name) {
  return s->source[hd_settings_key_index(hd_settings_find_key("road", name))];
}

/* How to name a road input in messages, by where it came from. */
static void name_input(const hd_settings *s, const char *key, const char *option, char *buf,
                       size_t len) {
  switch (src_of(s, key)) {
  case HD_SRC_OPTION:
    snprintf(buf, len, "%s", option);
    break;
  case HD_SRC_SET:
    snprintf(buf, len, "--set road.%s", key);
    break;
  case HD_SRC_CONFIG:
    snprintf(buf, len, "[road] %s", key);
    break;
  default:
    snprintf(buf, len, "the default %s", key);
    break;
  }
}

static const char *value_of(const hd_settings *s, const char *key, char buf[40]) {
  return hd_settings_format(s, hd_settings_find_key("road", key), buf, 40);
}

static int check_derived(const hd_settings *s, const char *key, double v, char *err,
                         size_t errlen) {
  const hd_key *k = hd_settings_find_key("road", key);
  char duty[64], range[96], dv[40];
  int ok = (k->min_open ? v > k->min : v >= k->min) && (k->max_open ? v < k->max : v <= k->max);
  if (ok)
    return HD_OK;
  name_input(s, "duty_pct", "--duty", duty, sizeof duty);
  if (err)
    snprintf(err, errlen, "%s %s gives %s = %.6g %s: must be %s", duty, value_of(s, "duty_pct", dv),
             key, v, k->unit, hd_key_range_text(k, range, sizeof range));
  return HD_EINVAL;
}

static int conflict(const hd_settings *s, char *err, size_t errlen) {
  char w[64], g[64], d[64], wv[40], gv[40], dv[40];
  const hd_road_user *r = &s->road;
  name_input(s, "width_mm", "--width", w, sizeof w);
  name_input(s, "gap_mm", "--gap", g, sizeof g);
  name_input(s, "duty_pct", "--duty", d, sizeof d);
  if (err)
    snprintf(err, errlen,
             "%s %s conflicts with %s %s and %s %s (they give a duty of %.6g %%); "
             "give at most two of width, gap, duty",
             d, value_of(s, "duty_pct", dv), w, value_of(s, "width_mm", wv), g,
             value_of(s, "gap_mm", gv), 100.0 * r->width_mm / (r->width_mm + r->gap_mm));
  return HD_EINVAL;
}

/* The duty was given: derive S and/or S0. */
static int derive_from_duty(hd_settings *s, char *err, size_t errlen) {
  hd_road_user *r = &s->road;
  unsigned char ld = src_of(s, "duty_pct");
  int es = src_of(s, "width_mm") >= ld, eg = src_of(s, "gap_mm") >= ld;
  double phi = r->duty_pct / 100.0, S = r->width_mm, G = r->gap_mm;
  if (es && eg) {
    if (fabs(S / (S + G) - phi) > DUTY_AGREE_RTOL * phi)
      return conflict(s, err, errlen);
    r->derived = 0;
    return HD_OK;
  }
  if (es || (!eg && r->keep == HD_KEEP_WIDTH)) {
    G = S / phi - S;
    r->derived = HD_DERIVED_GAP;
  } else if (eg) {
    S = phi * G / (1.0 - phi);
    r->derived = HD_DERIVED_WIDTH;
  } else {
    double L = S + G;
    S = phi * L;
    G = L - S;
    r->derived = HD_DERIVED_WIDTH | HD_DERIVED_GAP;
  }
  if (check_derived(s, "width_mm", S, err, errlen) != HD_OK)
    return HD_EINVAL;
  if (check_derived(s, "gap_mm", G, err, errlen) != HD_OK)
    return HD_EINVAL;
  r->width_mm = S;
  r->gap_mm = G;
  return HD_OK;
}

static int resolve_duty(hd_settings *s, char *err, size_t errlen) {
  hd_road_user *r = &s->road;
  unsigned char ld = src_of(s, "duty_pct");
  /* No duty, or one overridden by a width and a gap both given at a higher precedence. */
  if (ld == HD_SRC_DEFAULT || (src_of(s, "width_mm") > ld && src_of(s, "gap_mm") > ld)) {
    r->duty_pct = 100.0 * r->width_mm / (r->width_mm + r->gap_mm);
    r->derived = HD_DERIVED_DUTY;
    return HD_OK;
  }
  return derive_from_duty(s, err, errlen);
}

/* The profile's own constraints, in the user's units: a rectangular row needs a gap and
 * has no ramp; a sine ramp fits in half the hump. */
static int check_profile(const hd_settings *s, char *err, size_t errlen) {
  const hd_road_user *r = &s->road;
  const int rect = r->profile == HD_PROFILE_RECTANGULAR;
  char name[64], v[40];
  if (rect && r->ramp_mm != 0.0) {
    name_input(s, "ramp_mm", "--ramp", name, sizeof name);
    if (err)
      snprintf(err, errlen, "%s %s mm: the rectangular profile has no ramp (give --profile sine)",
               name, value_of(s, "ramp_mm", v));
    return HD_EINVAL;
  }
  if (rect && !(r->gap_mm > 0.0)) {
    name_input(s, "gap_mm", "--gap", name, sizeof name);
    if (err)
      snprintf(err, errlen,
               "%s %s mm: a rectangular row needs a gap > 0 mm (--profile sine "
               "allows 0)",
               name, value_of(s, "gap_mm", v));
    return HD_EINVAL;
  }
  if (!rect && r->ramp_mm > 0.5 * r->width_mm) {
    name_input(s, "ramp_mm", "--ramp", name, sizeof name);
    if (err)
      snprintf(err, errlen, "%s %s mm: must be at most half the hump width, S/2 = %.6g mm (0: S/2)",
               name, value_of(s, "ramp_mm", v), 0.5 * r->width_mm);
    return HD_EINVAL;
  }
  return HD_OK;
}

int hd_settings_resolve(hd_settings *s, char *err, size_t errlen) {
  int rc = resolve_duty(s, err, errlen);
  return rc != HD_OK ? rc : check_profile(s, err, errlen);
}

const char *hd_derived_text(unsigned derived) {
  if ((derived & HD_DERIVED_WIDTH) && (derived & HD_DERIVED_GAP))
    return "width+gap";
  if (derived & HD_DERIVED_WIDTH)
    return "width";
  if (derived & HD_DERIVED_GAP)
    return "gap";
  if (derived & HD_DERIVED_DUTY)
    return "duty";
  return "none";
}

void hd_settings_to_params(const hd_settings *s, hd_vehicle_params *vp, hd_road_params *rp,
                           hd_solver_config *sc, hd_run_spec *rs) {
  if (vp)
    *vp = s->vehicle;
  if (rp) {
    hd_road_params_default(rp);
    rp->height = s->road.height_mm / 1000.0;
    rp->width = s->road.width_mm / 1000.0;
    rp->gap = s->road.gap_mm / 1000.0;
    rp->speed = hd_kmh_to_ms(s->run.speed_kmh);
    rp->xr_rate = s->road.xr_rate == HD_XR_IGNORE ? HD_XR_IGNORE : HD_XR_IMPULSE;
    rp->profile = s->road.profile == HD_PROFILE_SINE ? HD_PROFILE_SINE : HD_PROFILE_RECTANGULAR;
    rp->ramp = s->road.ramp_mm / 1000.0;
  }
  if (sc) {
    hd_solver_config_default(sc);
    sc->method = hd_step_type_by_name(hd_method_names[s->solver.method]);
    sc->rtol = s->solver.rtol;
    sc->atol = s->solver.atol;
    sc->steps_per_period = (int)s->solver.steps_per_period;
  }
  if (rs) {
    hd_run_spec_default(rs);
    rs->transient = s->run.transient;
    rs->record = s->run.record;
    rs->theta = s->run.phase;
    rs->samples_per_period = (int)s->run.samples_per_period;
    rs->grid_all = 0;
    rs->psp = 0;
  }
}
