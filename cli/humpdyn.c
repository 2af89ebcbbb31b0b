/*
 * humpdyn.c - the humpdyn command line: dispatch to one command, --help, --version.
 *
 *   humpdyn COMMAND [OPTIONS]
 *   humpdyn --help | humpdyn COMMAND --help | humpdyn --version
 *
 * The contract (command names, options, CSV columns, exit codes) is INTERFACE.md.
 */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "humpdyn/humpdyn.h"
#include "options.h"

#define RUN_GROUPS (CLI_G_PARAM | CLI_G_OUT | CLI_G_JSON | CLI_G_PLOT | CLI_G_QUIET)

static const cli_command commands[] = {
    {"info", "parameters and derived quantities (f, T, phi, delta_s, delta_u)",
     "Print the parameters used and the derived quantities: excitation frequency f and\n"
     "period T, duty cycle phi, road period L, the road in SI, the static deflections\n"
     "delta_s and delta_u, and which road quantity was derived from the others.",
     "key,value", CLI_G_PARAM | CLI_G_OUT | CLI_G_JSON | CLI_G_QUIET, 0, NULL, cmd_info},
    {"simulate", "time history over transient + record",
     "Integrate from the paper's initial condition [-delta_s, 0, -delta_u, 0] over\n"
     "transient + record excitation periods and write the state, the road height and the\n"
     "body acceleration every T / samples-per-period, from t = 0 to the end inclusive:\n"
     "(transient + record) * samples-per-period + 1 rows. A sample on a hump edge is the\n"
     "left limit (before the edge's jump).",
     "t,x_s,v_s,x_u,v_u,x_r,a_s", RUN_GROUPS | CLI_G_SAMPLES, 50, "x_s against t", cmd_simulate},
    {"poincare", "stroboscopic samples of the recorded periods",
     "Sample the state once per excitation period at t_k = (transient + k + phase) T,\n"
     "k = 0 .. record-1, after the transient (left limits at hump edges).",
     "k,t,x_s,v_s,x_u,v_u", RUN_GROUPS, 0, "the Poincare section, v_s against x_s", cmd_poincare},
    {"phase", "the recorded window, densely, for a phase portrait",
     "Write the state over the recorded window, every T / samples-per-period from the\n"
     "start of the record to its end inclusive (record * samples-per-period + 1 rows),\n"
     "from the solver's dense output.",
     "t,x_s,v_s,x_u,v_u", RUN_GROUPS | CLI_G_SAMPLES, 200, "the phase portrait, v_s against x_s",
     cmd_phase},
    {"psp", "peak-to-peak of x_s per recorded period",
     "For each recorded period k, PSP_k = max x_s - min x_s over [t_k, t_k+1), taken from\n"
     "the integrated solution (extrema located on the dense output), not from samples.",
     "k,psp", RUN_GROUPS, 0, "PSP_k against k", cmd_psp},
};

#define NCOMMANDS (sizeof commands / sizeof commands[0])

void cli_error(const char *fmt, ...) {
  va_list ap;
  fputs("humpdyn: error: ", stderr);
  va_start(ap, fmt);
  vfprintf(stderr, fmt, ap);
  va_end(ap);
  fputc('\n', stderr);
}

static void print_help(FILE *fp) {
  fprintf(fp, "usage: humpdyn COMMAND [OPTIONS]\n"
              "       humpdyn --help | humpdyn COMMAND --help | humpdyn --version\n\n"
              "Nonlinear dynamics of a 2-DOF quarter car driven over rows of speed humps.\n\n"
              "Commands:\n");
  for (size_t i = 0; i < NCOMMANDS; i++)
    fprintf(fp, "  %-10s  %s\n", commands[i].name, commands[i].summary);
  fprintf(fp, "\nData goes to --out FILE (CSV; '-' or none: stdout); --json FILE writes a\n"
              "summary; --plot FILE a figure (.png .svg .pdf). 'humpdyn COMMAND --help'\n"
              "lists a command's options. Exit status: 0 done, 1 failure while running,\n"
              "2 bad usage or input.\n");
}

static const cli_command *find_command(const char *name) {
  for (size_t i = 0; i < NCOMMANDS; i++)
    if (strcmp(commands[i].name, name) == 0)
      return &commands[i];
  return NULL;
}

int main(int argc, char **argv) {
  const cli_command *cmd;
  if (argc < 2) {
    cli_error("no command given (try 'humpdyn --help')");
    return CLI_EXIT_USAGE;
  }
  if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
      strcmp(argv[1], "help") == 0) {
    print_help(stdout);
    return fflush(stdout) == 0 ? CLI_EXIT_OK : CLI_EXIT_FAIL;
  }
  if (strcmp(argv[1], "--version") == 0) {
    printf("humpdyn %s\n", hd_version());
    return fflush(stdout) == 0 ? CLI_EXIT_OK : CLI_EXIT_FAIL;
  }
  cmd = find_command(argv[1]);
  if (!cmd) {
    if (argv[1][0] == '-')
      cli_error("unknown option '%s' before the command (try 'humpdyn --help')", argv[1]);
    else
      cli_error("unknown command '%s' (try 'humpdyn --help')", argv[1]);
    return CLI_EXIT_USAGE;
  }
  return cmd->main(cmd, argc - 1, argv + 1);
}
