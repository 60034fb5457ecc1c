/* cs_mpi.h - where this process stands among MPI ranks (make MPI=1).
 * Without MPI, or before MPI_Init, there is one rank: 0 of 1. */
#ifndef CS_MPI_H
#define CS_MPI_H

#include <stddef.h>

int cs_mpi_rank(void);  /* 0 .. cs_mpi_size() - 1 */
int cs_mpi_size(void);

/* create a private scratch folder under $TMPDIR (or /tmp) for a rank's
 * files and put its path in dir; 0 on success */
int cs_mpi_scratch(char *dir, size_t size);

#endif
