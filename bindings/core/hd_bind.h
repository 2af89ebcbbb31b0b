/**
 * @file hd_bind.h
 * @brief The one entry point that the language bindings (Python, Octave/MATLAB) call:
 *        run one humpdyn command in process, from option/key strings, into a table.
 *
 * A binding turns its caller's keyword arguments into (key, value) string pairs, calls
 * hd_bind_run, and converts the result into its own arrays. Keys are spelt as the CLI's
 * options without the leading "--" ("speed", "samples-per-period"; '_' is accepted for
 * '-': "samples_per_period") or as config keys "SECTION.KEY" ("vehicle.ms"); values are
 * the text the CLI would take ("58.6", "dop853", "true" for a flag), in the CLI's units
 * (km/h, mm, percent). Checking, defaults and scaling are the CLI's, through the same
 * settings table, so a binding gives the CLI's numbers bit for bit and the CLI's error
 * messages.
 *
 * Results mirror the CLI's CSV output of the same command: a table with the CLI's column
 * names in the CLI's order (numbers as doubles, text columns such as `motion` as strings),
 * and, for the commands whose CLI output is key,value rows (info, comfort at one point,
 * classify, lyapunov), scalars with the CLI's key names (numbers or text).
 *
 * Thread safety: hd_bind_run keeps no global state and may run in several threads at
 * once (a binding releases its interpreter lock around it).
 *
 * Ownership: hd_bind_result_init before use; hd_bind_result_free releases everything it
 * holds (also after a failed run); both are safe on a zeroed struct.
 */
#ifndef HUMPDYN_BIND_H
#define HUMPDYN_BIND_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Return values of hd_bind_run (the CLI's exit statuses). */
enum {
  HD_BIND_OK = 0,      /**< ran; the result is filled */
  HD_BIND_FAILED = 1,  /**< the run itself failed (e.g. out of memory); err says why */
  HD_BIND_BADINPUT = 2 /**< bad command, key or value; err is the CLI's one-line message */
};

/** One option: key as described above, value as text. */
typedef struct hd_bind_kv {
  const char *key;
  const char *value;
} hd_bind_kv;

/** One column of a result table: numbers, or text (e.g. motion), never both. */
typedef struct hd_bind_column {
  char *name;    /**< the CLI's CSV column name */
  double *num;   /**< nrows numbers (NaN where the CLI writes an empty field), or NULL */
  char **text;   /**< nrows strings ("" where the CLI writes an empty field), or NULL */
} hd_bind_column;

/** One scalar result (a key,value row of the CLI). */
typedef struct hd_bind_scalar {
  char *name;  /**< the CLI's key */
  double num;  /**< the number (NaN where the CLI writes an empty value) ... */
  char *text;  /**< ... or NULL when it is a number; the text otherwise */
} hd_bind_scalar;

typedef struct hd_bind_result {
  size_t nrows, ncols;
  hd_bind_column *cols; /**< ncols columns of nrows rows */
  size_t nscalars;
  hd_bind_scalar *scalars;
  char *warning; /**< warnings the CLI would print on stderr (NULL if none), one per line */
} hd_bind_result;

void hd_bind_result_init(hd_bind_result *r);
void hd_bind_result_free(hd_bind_result *r);

/**
 * Run `command` ("simulate", "poincare", "phase", "psp", "comfort", "classify",
 * "lyapunov", "bifurcation", "map", "info") with the options kv[0..nkv-1].
 * Options that only concern files or the terminal (out, json, plot, summary, resume,
 * quiet, config excepted) are refused with HD_BIND_BADINPUT.
 * On failure err holds one line (no trailing newline), the CLI's message.
 */
int hd_bind_run(const char *command, const hd_bind_kv *kv, size_t nkv, hd_bind_result *out,
                char *err, size_t errlen);

/** The commands hd_bind_run accepts, NULL-terminated. */
const char *const *hd_bind_commands(void);

#ifdef __cplusplus
}
#endif
#endif
