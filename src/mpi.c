/* mpi.c - the rank of this process and its scratch folder. */
#include "cs_mpi.h"

#include <stdio.h>
#include <stdlib.h>
#ifdef CS_MPI
#include <mpi.h>
#endif

int cs_mpi_rank(void) {
  int r = 0;
#ifdef CS_MPI
  int on = 0;
  MPI_Initialized(&on);
  if (on) MPI_Comm_rank(MPI_COMM_WORLD, &r);
#endif
  return r;
}

int cs_mpi_size(void) {
  int n = 1;
#ifdef CS_MPI
  int on = 0;
  MPI_Initialized(&on);
  if (on) MPI_Comm_size(MPI_COMM_WORLD, &n);
#endif
  return n;
}

int cs_mpi_scratch(char *dir, size_t size) {
  const char *tmp = getenv("TMPDIR");
  snprintf(dir, size, "%s/cranesim-rank-XXXXXX", tmp && *tmp ? tmp : "/tmp");
  return mkdtemp(dir) ? 0 : -1;
}
