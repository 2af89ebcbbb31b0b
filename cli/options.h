/*
 * options.h - the command-line options common to the humpdyn commands.
 *
 * One table (options.c) lists every option: its name, value placeholder, the settings
 * key it sets (if any), the group it belongs to and its help. A command accepts the
 * groups of its cli_command entry; `humpdyn CMD --help` prints exactly those options:
 * its own with their help and defaults (from the settings key table), the
 * common ones by name. `humpdyn help config` lists the keys once.
 *
 * Precedence: defaults (with the command's own) < --config files (in order) < --set
 * (in order) < explicit options (in order).
 */
#ifndef HUMPDYN_CLI_OPTIONS_H
#define HUMPDYN_CLI_OPTIONS_H

#include <stddef.h>
#include <stdio.h>

#include "cli.h"
#include "humpdyn/io.h"

/** Limits on repeated options (exit 2 beyond them). */
#define CLI_MAX_SETS 256
#define CLI_MAX_CONFIGS 64

/** Largest --out a command writes without --force, bytes, and the same in words. */
#define CLI_MAX_OUT_BYTES (2.0 * 1024 * 1024 * 1024)
#define CLI_MAX_OUT_TEXT "2 GiB"

/**
 * Parse argv[1..argc-1] (argv[0] is the command name) into @p s.
 * @param help  set to 1 when --help / -h was given: nothing is applied then, and the
 *              caller prints the help.
 * @return CLI_CONTINUE (parsed, or help asked), or CLI_EXIT_USAGE with a one-line
 *         message in @p err (unknown option, missing value, bad value, bad config file).
 */
int cli_parse_options(const cli_command *cmd, int argc, char **argv, hd_settings *s, int *help,
                      char *err, size_t errlen);

/** The defaults a command starts from (before any config file or option). */
void cli_command_defaults(const cli_command *cmd, hd_settings *s);

/** Print `humpdyn CMD --help` to @p fp. */
void cli_print_command_help(const cli_command *cmd, FILE *fp);

/**
 * The settings key of the common-parameter option "--NAME" (NAME without the dashes, e.g.
 * "width" -> road.width_mm), with its section in @p section; NULL if NAME is not one
 * (sweep, output and flag options are not). For --compare specs.
 */
const char *cli_param_option_key(const char *name, const char **section);

/** Levenshtein distance of two short strings (capped at 64 characters). */
size_t cli_edit_distance(const char *a, const char *b);

/* ---- the option table, read by the man pages and shell completion (docgen.c) ------ */

/** One entry of the option table. */
typedef struct cli_option_info {
  const char *name;    /* "--speed" */
  const char *metavar; /* "KMH", "rk4|dopri5|dop853"; NULL: a flag */
  const char *section; /* settings key it sets ("run"), NULL if none */
  const char *key;     /* "speed_kmh", NULL if none */
  unsigned group;      /* CLI_G_* it belongs to (0: every command) */
  const char *help;    /* its own help, or its key's (without range and default) */
  int repeatable;      /* may be given more than once (--config, --set, --compare) */
} cli_option_info;

/** Number of entries of the option table. */
size_t cli_option_count(void);

/** Entry @p i (0 .. cli_option_count()-1) into @p info; -1 if out of range. */
int cli_option_get(size_t i, cli_option_info *info);

/** 1 if command @p cmd accepts option @p i. */
int cli_option_accepted(const cli_command *cmd, size_t i);

/** cli_option_help_text, cli_key_help_text: nothing of the machine (the core count). */
#define CLI_TEXT_PORTABLE 1u

/** The help of option @p i as `humpdyn CMD --help` prints it after the name and metavar:
 * help and the command's default (no range: that is in `humpdyn help config`). @p flags:
 * 0 or CLI_TEXT_PORTABLE. */
void cli_option_help_text(const cli_command *cmd, size_t i, unsigned flags, char *buf, size_t len);

/** The help of config key @p k: help, range, the default of command @p cmd. */
void cli_key_help_text(const cli_command *cmd, const hd_key *k, unsigned flags, char *buf,
                       size_t len);

/** 1 if command @p cmd accepts option @p i and its page (`humpdyn CMD --help`) lists it
 * with its help under "Options:": an option of a few commands, or one whose text (the
 * default) differs there from most commands'. The others are named, without their help,
 * under "Common options:" (their keys' help is in `humpdyn help config`). */
int cli_option_own(const cli_command *cmd, size_t i);

/** The option that sets config key @p k ("--speed"), or NULL. */
const char *cli_key_option(const hd_key *k);

/** The text of key @p k in `humpdyn help config` after SECTION.KEY: "--OPTION META: " when
 * an option sets it, then help, range and the default of most commands. */
void cli_config_key_text(const hd_key *k, unsigned flags, char *buf, size_t len);

/** Texts of the help (without a final newline unless said): the precedence line; the exit
 * status line; the paragraph of `humpdyn help config` before the keys (each line ending in
 * a newline); the last line of `humpdyn CMD --help`. */
extern const char cli_precedence_text[];
extern const char cli_exit_status_text[];
extern const char cli_config_intro_text[];
extern const char cli_config_pointer_text[];

#endif
