/**
 * @file hd_bind.h
 * @brief The one entry point that the language bindings (Python, Octave/MATLAB) call:
 *        run one humpdyn command in process, from option/key strings, into a table.
 *
 * A binding turns its caller's keyword arguments into (key, value) string pairs, calls
 * hd_bind_run, and converts the result into its own arrays. Keys are spelt as the CLI's
 * options without the leading "--" ("speed", "samples-per-period"; '_' is accepted for
 * '-': "samples_per_period") or as config keys "SECTION.KEY" ("vehicle.ms"; these keep
 * their '_': "road.height_mm"); values are the text the CLI would take ("58.6", "dop853"),
 * in the CLI's units (km/h, mm, percent).
 *
 * How it runs (bindings/core/hd_bind.c): the pairs become the CLI's argv, in this order,
 *   "--NAME=VALUE" for an option (NAME with '_' turned into '-'),
 *   "--set=SECTION.KEY=VALUE" for a key with a '.',
 *   "--spectrum" for spectrum=true (spectrum=false: nothing; any other value: the CLI's
 *   "--spectrum takes no value" error),
 * then "--quiet"; and the command's own main (cli/commands/cmd_*.c) runs with it, unchanged: the
 * CLI's parsing, per-command defaults (record 500 for classify, lyapunov, regions, map),
 * checks and limits, messages, engine choice (sweeps batched by default, as the CLI) and
 * CSV writer. What it writes to --out goes to a memory stream and is read back with
 * strtod: the CLI writes every number so that it reads back exactly ("%.17g"; parameter
 * values the shortest exact form), so the result holds the CLI's doubles bit for bit.
 *
 * Options:
 *  - "config" (an INI file, read as --config) is allowed; so is every option the CLI's
 *    command accepts, "compare" (repeatable: give the pair again) included.
 *  - "summary" (bifurcation only): "true" makes the result the CLI's --summary table,
 *    one row per point: value,motion,period,lyapunov,psp_mean,vs_rms [,direction]
 *    [,config], instead of the samples table (the run is the CLI's run with --summary, so
 *    the motion is classified as the CLI does); "false" or absent: the samples table
 *    value,k,x_s,v_s,x_u,v_u [,direction] [,config]. Other values: HD_BIND_BADINPUT.
 *  - refused with HD_BIND_BADINPUT (they name files or the terminal): out, json, plot,
 *    resume, quiet, force, help, out-dir. Without "force", the CLI's own size limits apply
 *    (an output over 2 GiB of CSV, or memory over the machine's, is refused with its
 *    message).
 *  - commands: hd_bind_commands(): info simulate poincare phase psp comfort classify
 *    lyapunov bifurcation map regions. paper and design (they write files of their own)
 *    are refused with HD_BIND_BADINPUT; an unknown name gets the CLI's message.
 *
 * Results mirror the CLI's CSV output of the same command:
 *  - a table (cols, nrows) with the CLI's column names in the CLI's order. A column is
 *    text when it is one of key, motion, direction, reason, derived, refined_motion,
 *    converged, settled, lambda_agree, or when one of its fields is not a number; else
 *    numbers (NaN where the CLI writes an empty field);
 *  - or, where the CLI writes key,value rows (info, comfort at one point, classify,
 *    lyapunov), scalars in the CLI's order with its key names: num when the value is a
 *    number (text NULL); text otherwise. Booleans are text, as the CLI writes them:
 *    "true", "false" ("" where there is none: converged, settled, lambda_agree). An
 *    empty value is text "" for the text keys above (reason, refined_motion, ...), else
 *    num = NaN with text NULL. info's settings keys (SECTION.KEY) that hold words
 *    ("dop853", "width") are text, the others numbers.
 *  - warning: the lines other than the error that the CLI writes on stderr, each without
 *    its "humpdyn: " prefix ("warning: 2 of 3 points diverged ..."), joined by '\n' with
 *    no trailing newline; NULL when there were none. Kept after a failed run too.
 *  - err (on failure): the CLI's error line without "humpdyn: error: " (e.g. "--speed:
 *    'nan' is not a finite number"), worded as for --out FILE where that matters (a run
 *    that fails says "no output written"); the binding's own messages (refused options,
 *    NULL arguments) are one line too.
 *
 * Threads: hd_bind_run may run in several threads at once (a binding releases its
 * interpreter lock around it). What it redirects is per calling thread (_Thread_local
 * streams; the "C" locale through uselocale, so the CSV is the CLI's whatever the host's
 * LC_NUMERIC). The run itself uses run.threads OpenMP threads (default: the online
 * cores, as the CLI); results are the same bits for any thread count. Global state of the
 * CLI code: the signal flag of cli/runner/run.c (never set here: sigaction is a no-op in this
 * library, so no handler is installed in the host and SIGINT does not stop a run; a
 * Ctrl-C is seen by the host after hd_bind_run returns) and the journal string table of
 * src/io/journal.c (used only by --resume, which is refused). A message that CLI code
 * writes from inside an OpenMP worker thread (not the calling thread) would go to the
 * real stderr; the commands write theirs from the calling thread.
 *
 * Memory: the run's CSV text is held in memory, then converted (about 22 bytes per
 * number for the text, 8 for the result), so a big simulate peaks at about 5 times its
 * result.
 *
 * Ownership: hd_bind_result_init before use; hd_bind_result_free releases everything it
 * holds (also after a failed run); both are safe on a zeroed struct. hd_bind_run frees
 * what @p out held before.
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
 * "lyapunov", "bifurcation", "map", "regions", "info") with the options kv[0..nkv-1]
 * (as described above). Options that only concern files or the terminal (out, json,
 * plot, resume, quiet, force, help, out-dir) are refused with HD_BIND_BADINPUT; config
 * FILE is allowed; summary=true|false selects bifurcation's table.
 * On failure err (may be NULL) holds one line (no trailing newline), the CLI's message
 * without "humpdyn: error: "; @p out then holds nothing but possibly warning.
 * @return HD_BIND_OK, HD_BIND_FAILED (the CLI's exit status 1, or another non-zero one),
 *         HD_BIND_BADINPUT (its exit status 2, or the binding's own checks).
 */
int hd_bind_run(const char *command, const hd_bind_kv *kv, size_t nkv, hd_bind_result *out,
                char *err, size_t errlen);

/** The commands hd_bind_run accepts, NULL-terminated. */
const char *const *hd_bind_commands(void);

#ifdef __cplusplus
}
#endif
#endif
