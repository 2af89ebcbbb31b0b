/*
 * harness_args.c - fuzz_args: a command line through the CLI's own parsing and
 * validation (cli_check_only: options, --config files, --set, road, model, solver, size
 * limits), without opening an output file or running an integration.
 *
 * Input: one word per line (the input's final newline starts no empty word); the first
 * word is the command. A word may hold any byte but a newline, and the two characters
 * "\n" stand for a newline (options with a newline in
 * their value must still give a one-line error). A first word that is not a command goes
 * to the CLI's main (help, version, unknown command).
 *
 * Properties: the exit code is 0 or 2 (1 only for a failure of the machine: out of
 * memory); the CLI's stderr (captured) is empty on success and exactly one line
 * starting "humpdyn: error: " otherwise.
 */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../cli/cli.h"
#include "../cli/runner/run.h"
#include "harness.h"

/* The CLI's main, renamed when cli/humpdyn.c is compiled for the harness. */
int humpdyn_cli_main(int argc, char **argv);

#define MAX_WORDS 4096

/* Split into words at newlines, decoding the two characters "\n" as a newline. The
 * newline that ends the input ends its last word (it starts no empty word after it; "\n\n"
 * at the end gives an empty last word). */
static size_t split(const uint8_t *data, size_t size, char *buf, char **words) {
  size_t n = 0, j = 0;
  if (size > 0 && data[size - 1] == '\n')
    size--;
  words[n++] = buf;
  for (size_t i = 0; i < size; i++) {
    if (data[i] == '\n') {
      buf[j++] = '\0';
      if (n == MAX_WORDS)
        return n;
      words[n++] = buf + j;
    } else if (data[i] == '\\' && i + 1 < size && data[i + 1] == 'n') {
      buf[j++] = '\n';
      i++;
    } else {
      buf[j++] = (char)data[i];
    }
  }
  buf[j] = '\0';
  return n;
}

/* The captured stderr: empty when rc is 0, else one line "humpdyn: error: ...". */
static void check_stderr(int rc, const char *text, size_t len, int help) {
  const char *prefix = "humpdyn: error: ";
  if (rc == 0) {
    if (len != 0)
      hd_fuzz_fail("exit 0 with text on stderr", text);
    return;
  }
  if (help)
    return;
  if (len < strlen(prefix) || strncmp(text, prefix, strlen(prefix)) != 0)
    hd_fuzz_fail("an error that does not start 'humpdyn: error: '", text);
  if (strnlen(text, len) != len)
    hd_fuzz_fail("an error line with a NUL byte", text);
  if (text[len - 1] != '\n' || memchr(text, '\n', len - 1))
    hd_fuzz_fail("an error that is not exactly one line", text);
}

int hd_fuzz_args(const uint8_t *data, size_t size) {
  char *buf = malloc(size + 1);
  char **argv = malloc((MAX_WORDS + 2) * sizeof *argv);
  char *err_text = NULL;
  size_t err_len = 0, nw;
  FILE *saved_err = stderr, *saved_out = stdout, *cap, *null_out;
  const cli_command *cmd;
  int rc, help = 0;
  if (!buf || !argv)
    hd_fuzz_fail("out of memory", NULL);
  argv[0] = (char *)"humpdyn";
  nw = size ? split(data, size, buf, argv + 1) : 0;
  argv[nw + 1] = NULL;
  for (size_t i = 1; i <= nw; i++)
    help |= strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0 ||
            (i == 1 && (strcmp(argv[i], "help") == 0 || strcmp(argv[i], "--version") == 0));

  cap = open_memstream(&err_text, &err_len);
  null_out = fopen("/dev/null", "w");
  if (!cap || !null_out)
    hd_fuzz_fail("cannot capture stderr", NULL);
  stderr = cap;
  stdout = null_out;
  cmd = nw >= 1 ? cli_find_command(argv[1]) : NULL;
  if (cmd)
    rc = cli_check_only(cmd, (int)nw, argv + 1);
  else
    rc = humpdyn_cli_main((int)nw + 1, argv);
  stderr = saved_err;
  stdout = saved_out;
  fclose(null_out);
  if (fclose(cap) != 0)
    hd_fuzz_fail("cannot capture stderr", NULL);

  if (rc != 0 && rc != 2)
    hd_fuzz_fail("exit code other than 0 or 2 for a check without a run", err_text);
  check_stderr(rc, err_text, err_len, help);
  free(err_text);
  free(argv);
  free(buf);
  return 0;
}
