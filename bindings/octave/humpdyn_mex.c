/*
 * humpdyn_mex.c - the Octave / MATLAB function `humpdyn`: one humpdyn command run in
 * process through the binding core (bindings/core/hd_bind.h), its table and scalars
 * returned as a struct.
 *
 *   r = humpdyn(COMMAND, NAME, VALUE, ...)
 *   [r, meta] = humpdyn(COMMAND, NAME, VALUE, ...)
 *   v = humpdyn('version')      the library's version, e.g. '0.1.0'
 *   c = humpdyn('commands')     the commands, a 1 x n cell array of char
 *
 * NAME is a CLI option without the leading "--" ("speed", "samples_per_period" or
 * "samples-per-period") or a config key "SECTION.KEY" ("vehicle.ms"). VALUE is a real
 * scalar (written as text with "%.17g", which reads back as the same double; NaN and
 * Inf as "nan", "inf", "-inf", which the library refuses with the CLI's message), a
 * logical scalar ("true" / "false") or a char row vector (passed as is). Checking,
 * defaults and units are the CLI's (km/h, mm, percent).
 *
 * r has one field per CSV column of the CLI's output of the same command (a column
 * vector of doubles, NaN where the CLI writes an empty field; a text column such as
 * `motion` as an n x 1 cell array of char), in the CLI's order, then one field per
 * key,value row of the CLI (a double, or a char row vector). A name that is not a valid
 * identifier is mapped: every character other than A-Z a-z 0-9 _ becomes '_'
 * ("vehicle.ms" -> "vehicle_ms"), a name that does not start with a letter gets an 'x'
 * in front, the result is cut to 63 characters, and a name equal to an earlier one gets
 * "_2", "_3", ... at its end. meta.names holds the CLI's names in the order of
 * fieldnames(r).
 *
 * Errors: humpdyn:badinput (bad call, command, option or value; the library's one-line
 * message verbatim), humpdyn:failed (the run itself failed). Warnings the CLI would
 * print go out as warnings with the identifier humpdyn:warning (and into meta.warning).
 *
 * Messages: the library's line as it is (the CLI's error line without "humpdyn: error: ");
 * Octave itself puts "humpdyn: " in front of a MEX file's errors and warnings.
 *
 * Only the MEX API (mex.h, mx*) is used, so the same file should build with MATLAB's `mex`
 * as it does with Octave's `mkoctfile --mex` (MATLAB has not been tried).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "mex.h"

#include "hd_bind.h"
#include "humpdyn/humpdyn.h"

#define ID_BADINPUT "humpdyn:badinput"
#define ID_FAILED "humpdyn:failed"
#define ID_WARNING "humpdyn:warning"

/* MATLAB's namelengthmax: field names longer than this are refused there. */
#define FIELD_MAX 63

static void bad_input(const char *msg) { mexErrMsgIdAndTxt(ID_BADINPUT, "%s", msg); }

/* A char row vector (or an empty char array) as a NUL-terminated string allocated with
 * mxMalloc (freed by MATLAB/Octave when the MEX function returns or raises an error), or
 * NULL when `a` is not one. An embedded NUL character is refused through *has_nul. */
static char *row_string(const mxArray *a, int *has_nul) {
  *has_nul = 0;
  if (!mxIsChar(a) || mxGetNumberOfDimensions(a) != 2)
    return NULL;
  size_t n = (size_t)mxGetNumberOfElements(a);
  if (n > 0 && mxGetM(a) != 1)
    return NULL;
  char *s = mxArrayToString(a);
  if (s == NULL)
    return NULL;
  /* Octave stores chars as bytes, MATLAB as UTF-16 converted to the locale's encoding:
   * a string shorter than its array can only have met a NUL character. */
  if (strlen(s) < n)
    *has_nul = 1;
  return s;
}

/* The text of option value `v` (of option `key`, for messages) into buf. */
static void value_text(const mxArray *v, const char *key, char *buf, size_t len, char **out) {
  char msg[512];
  int has_nul = 0;
  if (mxIsChar(v)) {
    char *s = row_string(v, &has_nul);
    if (s == NULL || has_nul) {
      snprintf(msg, sizeof msg, "option '%s': a text value must be a char row vector%s", key,
               has_nul ? " without NUL characters" : "");
      bad_input(msg);
    }
    *out = s;
    return;
  }
  if (mxIsCell(v) || mxIsStruct(v) || mxIsSparse(v) || (!mxIsNumeric(v) && !mxIsLogical(v))) {
    snprintf(msg, sizeof msg,
             "option '%s': the value must be a real scalar, a logical scalar or a "
             "char row vector, not a %s%s",
             key, mxIsSparse(v) ? "sparse " : "", mxGetClassName(v));
    bad_input(msg);
  }
  if (mxGetNumberOfElements(v) != 1) {
    snprintf(msg, sizeof msg,
             "option '%s': the value must be a scalar, not an array of %zu elements", key,
             (size_t)mxGetNumberOfElements(v));
    bad_input(msg);
  }
  if (mxIsComplex(v)) {
    snprintf(msg, sizeof msg, "option '%s': the value must be real, not complex", key);
    bad_input(msg);
  }
  if (mxIsLogical(v)) {
    const mxLogical *b = mxGetLogicals(v);
    snprintf(buf, len, "%s", b[0] ? "true" : "false");
  } else if (mxIsInt64(v)) {
    int64_t x;
    memcpy(&x, mxGetData(v), sizeof x);
    snprintf(buf, len, "%lld", (long long)x);
  } else if (mxIsUint64(v)) {
    uint64_t x;
    memcpy(&x, mxGetData(v), sizeof x);
    snprintf(buf, len, "%llu", (unsigned long long)x);
  } else {
    /* double, single and the narrower integers convert to double exactly */
    double x = mxGetScalar(v);
    if (isnan(x))
      snprintf(buf, len, "nan"); /* not "-nan": the sign of a NaN is no information */
    else if (isinf(x))
      snprintf(buf, len, "%s", x > 0 ? "inf" : "-inf");
    else
      snprintf(buf, len, "%.17g", x);
  }
  *out = buf;
}

/* A valid, unique field name for CLI name `name` into f (FIELD_MAX + 1 bytes); `names`
 * are the n field names made so far. */
static void field_name(const char *name, char **names, size_t n, char *f) {
  char base[FIELD_MAX + 1];
  size_t j = 0;
  if (!((name[0] >= 'A' && name[0] <= 'Z') || (name[0] >= 'a' && name[0] <= 'z')))
    base[j++] = 'x';
  for (const char *p = name; *p && j < FIELD_MAX; p++) {
    char c = *p;
    int ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    base[j++] = ok ? c : '_';
  }
  base[j] = '\0';
  memcpy(f, base, j + 1);
  for (unsigned k = 2;; k++) {
    int taken = 0;
    for (size_t i = 0; i < n && !taken; i++)
      taken = strcmp(names[i], f) == 0;
    if (!taken)
      return;
    char suffix[16];
    int sl = snprintf(suffix, sizeof suffix, "_%u", k);
    size_t keep = j + (size_t)sl > FIELD_MAX ? FIELD_MAX - (size_t)sl : j;
    memcpy(f, base, keep);
    memcpy(f + keep, suffix, (size_t)sl + 1);
  }
}

static mxArray *commands_cell(void) {
  const char *const *c = hd_bind_commands();
  size_t n = 0;
  while (c[n] != NULL)
    n++;
  mxArray *cell = mxCreateCellMatrix(1, (mwSize)n);
  for (size_t i = 0; i < n; i++)
    mxSetCell(cell, (mwIndex)i, mxCreateString(c[i]));
  return cell;
}

/* The struct r (and meta) from a filled result. */
static void make_outputs(const char *command, const hd_bind_result *res, int nlhs,
                         mxArray *plhs[]) {
  size_t nf = res->ncols + res->nscalars;
  char **fields = mxCalloc(nf > 0 ? nf : 1, sizeof *fields);
  const char **clinames = mxCalloc(nf > 0 ? nf : 1, sizeof *clinames);
  for (size_t i = 0; i < nf; i++) {
    const char *nm = i < res->ncols ? res->cols[i].name : res->scalars[i - res->ncols].name;
    clinames[i] = nm != NULL ? nm : "";
    fields[i] = mxMalloc(FIELD_MAX + 1);
    field_name(clinames[i], fields, i, fields[i]);
  }
  mxArray *r = mxCreateStructMatrix(1, 1, (int)nf, (const char **)fields);
  for (size_t c = 0; c < res->ncols; c++) {
    const hd_bind_column *col = &res->cols[c];
    mxArray *v;
    if (col->num != NULL || col->text == NULL) {
      v = mxCreateDoubleMatrix((mwSize)res->nrows, 1, mxREAL);
      double *pr = mxGetPr(v);
      for (size_t i = 0; i < res->nrows; i++)
        pr[i] = col->num != NULL ? col->num[i] : NAN;
    } else {
      v = mxCreateCellMatrix((mwSize)res->nrows, 1);
      for (size_t i = 0; i < res->nrows; i++)
        mxSetCell(v, (mwIndex)i, mxCreateString(col->text[i] != NULL ? col->text[i] : ""));
    }
    mxSetFieldByNumber(r, 0, (int)c, v);
  }
  for (size_t s = 0; s < res->nscalars; s++) {
    const hd_bind_scalar *sc = &res->scalars[s];
    mxArray *v = sc->text != NULL ? mxCreateString(sc->text) : mxCreateDoubleScalar(sc->num);
    mxSetFieldByNumber(r, 0, (int)(res->ncols + s), v);
  }
  plhs[0] = r;
  if (nlhs > 1) {
    static const char *mf[] = {"command", "names", "ncolumns", "nrows", "warning"};
    mxArray *meta = mxCreateStructMatrix(1, 1, 5, mf);
    mxArray *names = mxCreateCellMatrix(1, (mwSize)nf);
    for (size_t i = 0; i < nf; i++)
      mxSetCell(names, (mwIndex)i, mxCreateString(clinames[i]));
    mxSetFieldByNumber(meta, 0, 0, mxCreateString(command));
    mxSetFieldByNumber(meta, 0, 1, names);
    mxSetFieldByNumber(meta, 0, 2, mxCreateDoubleScalar((double)res->ncols));
    mxSetFieldByNumber(meta, 0, 3, mxCreateDoubleScalar((double)res->nrows));
    mxSetFieldByNumber(meta, 0, 4, mxCreateString(res->warning != NULL ? res->warning : ""));
    plhs[1] = meta;
  }
}

/* A copy (mxMalloc) of the library's warnings, or NULL. */
static char *copy_warnings(const hd_bind_result *res) {
  if (res->warning == NULL || res->warning[0] == '\0')
    return NULL;
  size_t wl = strlen(res->warning) + 1;
  char *w = mxMalloc(wl);
  memcpy(w, res->warning, wl);
  return w;
}

/* One warning per line of the library's warnings. Called when the library's result is
 * freed already: a warning may be turned into an error (warning('error',
 * 'humpdyn:warning')), which leaves this function by a jump. */
static void emit_warnings(const char *w) {
  if (w == NULL)
    return;
  const char *p = w;
  while (*p) {
    const char *e = strchr(p, '\n');
    size_t l = e != NULL ? (size_t)(e - p) : strlen(p);
    /* a leading "warning: " goes: Octave writes "warning: humpdyn: " itself, MATLAB
     * "Warning: " (meta.warning keeps the library's lines verbatim) */
    const char *m = p;
    if (l >= 9 && strncmp(m, "humpdyn: ", 9) == 0)
      m += 9;
    if (l - (size_t)(m - p) >= 9 && strncmp(m, "warning: ", 9) == 0)
      m += 9;
    if (l > (size_t)(m - p))
      mexWarnMsgIdAndTxt(ID_WARNING, "%.*s", (int)(l - (size_t)(m - p)), m);
    p += l;
    if (*p == '\n')
      p++;
  }
}

void mexFunction(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  char msg[1024];
  int has_nul = 0;
  if (nrhs < 1)
    bad_input("no command given: r = humpdyn(COMMAND, NAME, VALUE, ...); "
              "humpdyn('commands') lists the commands");
  char *command = row_string(prhs[0], &has_nul);
  if (command == NULL || has_nul || command[0] == '\0')
    bad_input("the first argument must be the command name, a char row vector "
              "(humpdyn('commands') lists them)");
  if (strcmp(command, "version") == 0 || strcmp(command, "commands") == 0) {
    if (nrhs > 1) {
      snprintf(msg, sizeof msg, "'%s' takes no further arguments", command);
      bad_input(msg);
    }
    if (nlhs > 1)
      bad_input("too many output arguments (at most 1 here)");
    plhs[0] = command[0] == 'v' ? mxCreateString(HD_VERSION_STRING) : commands_cell();
    return;
  }
  if (nlhs > 2)
    bad_input("too many output arguments (r, meta at most)");
  if ((nrhs - 1) % 2 != 0) {
    char *k = row_string(prhs[nrhs - 1], &has_nul);
    if (k != NULL && !has_nul && k[0] != '\0')
      snprintf(msg, sizeof msg, "options come in NAME, VALUE pairs: option '%s' has no value", k);
    else
      snprintf(msg, sizeof msg, "options come in NAME, VALUE pairs: argument %d has no value",
               nrhs);
    bad_input(msg);
  }
  size_t nkv = (size_t)(nrhs - 1) / 2;
  hd_bind_kv *kv = mxCalloc(nkv > 0 ? nkv : 1, sizeof *kv);
  /* numeric values' text: up to 24 bytes each (e.g. -1.2345678901234567e-308) */
  char(*numbuf)[32] = mxCalloc(nkv > 0 ? nkv : 1, sizeof *numbuf);
  for (size_t i = 0; i < nkv; i++) {
    const mxArray *k = prhs[1 + 2 * i];
    char *key = row_string(k, &has_nul);
    if (key == NULL || has_nul || key[0] == '\0') {
      snprintf(msg, sizeof msg,
               "argument %zu must be an option name, a non-empty char row vector "
               "such as 'speed' or 'vehicle.ms'",
               2 + 2 * i);
      bad_input(msg);
    }
    char *val = NULL;
    value_text(prhs[2 + 2 * i], key, numbuf[i], sizeof numbuf[i], &val);
    kv[i].key = key;
    kv[i].value = val;
  }

  hd_bind_result res;
  hd_bind_result_init(&res);
  char err[1024];
  err[0] = '\0';
  int rc = hd_bind_run(command, kv, nkv, &res, err, sizeof err);
  if (rc != HD_BIND_OK) {
    /* the warnings that came before the error, then the error; the library's memory is
     * freed before either can jump out of this function */
    char *warn = copy_warnings(&res);
    hd_bind_result_free(&res);
    emit_warnings(warn);
    /* Octave puts "humpdyn: " (the function's name) in front of the message itself,
     * MATLAB says "Error using humpdyn": the library's own prefix would come twice */
    const char *m = err;
    if (strncmp(m, "humpdyn: ", 9) == 0)
      m += 9;
    snprintf(msg, sizeof msg, "%s", m[0] != '\0' ? m : "the run failed");
    mexErrMsgIdAndTxt(rc == HD_BIND_BADINPUT ? ID_BADINPUT : ID_FAILED, "%s", msg);
  }
  make_outputs(command, &res, nlhs, plhs);
  char *warn = copy_warnings(&res);
  hd_bind_result_free(&res);
  emit_warnings(warn);
}
