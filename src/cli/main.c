/* main.c - the cranesim command line: main(), the signals, the table of
 * commands and the one mapping of an error to the exit status.  The files
 * of the command line: cli.h. */
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

/* SIGINT and SIGTERM set this; every long command stops soon after, with
 * the valid part of its output written and marked interrupted */
volatile sig_atomic_t cli_interrupted = 0;

static void on_signal(int sig) {
  (void)sig;
  cli_interrupted = 1;
}

int cli_exit_of(const csError *e, int other) {
  if (e->code == CS_ERR_IO) return EXIT_IO;
  if (e->code == CS_ERR_CANCELLED) return EXIT_INTERRUPTED;
  if (other != EXIT_BY_CODE) return other;
  if (e->code == CS_ERR_DIVERGED || e->code == CS_ERR_FRICTION || e->code == CS_ERR_TOLERANCE ||
      e->code == CS_ERR_NOT_SPD || e->code == CS_ERR_EQUILIBRIUM)
    return EXIT_RUN_FAILED;
  return EXIT_BAD_INPUT;
}

static int dispatch(int argc, char **argv) {
  static const struct {
    const char *name;
    int (*fn)(int, char **);
  } cmds[] = {{"simulate", cli_cmd_simulate}, {"params", cli_cmd_params},   {"friction", cli_cmd_friction},
              {"check", cli_cmd_check},       {"report", cli_cmd_report},   {"synth", cli_cmd_synth},
              {"run", cli_cmd_run},           {"metrics", cli_cmd_metrics}, {"columns", cli_cmd_columns}};
  if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "help") == 0 || strcmp(argv[1], "-h") == 0) {
    cli_usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? EXIT_BAD_INPUT : 0;
  }
  if (strcmp(argv[1], "--version") == 0) {
    printf("cranesim %s\n", CS_VERSION);
    return 0;
  }
  for (size_t i = 0; i < sizeof cmds / sizeof *cmds; i++)
    if (strcmp(argv[1], cmds[i].name) == 0) return cmds[i].fn(argc - 1, argv + 1);
  fprintf(stderr, "cranesim: error: unknown command '%s'\n\n", argv[1]);
  cli_usage(stderr);
  return EXIT_BAD_INPUT;
}

/* under mpirun every rank runs main(); the batch driver spreads a sweep's
 * cases over them (and a fit or tune its starts), and only rank 0 writes
 * and prints.  Other commands run on rank 0 alone. */
int main(int argc, char **argv) {
  if (cs_mpi_init(&argc, &argv) != 0) return EXIT_BAD_INPUT;
  /* sigaction, not signal(): under _POSIX_C_SOURCE signal() is System V's,
   * which resets the handler, so a second Ctrl-C would kill with no cleanup */
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  int rank = cs_mpi_rank();
  int rc = rank == 0 || (argc >= 2 && strcmp(argv[1], "run") == 0) ? dispatch(argc, argv) : 0;
  cs_mpi_finalize();
  return rank > 0 ? 0 : rc;
}
