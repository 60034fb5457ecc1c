/* cs_mpi.h - cranesim across MPI ranks (make MPI=1): every MPI call of the
 * program is behind this header.  Without MPI, or before MPI_Init, there is
 * one rank, 0 of 1, and the calls below do nothing.
 *
 * Rank 0 owns the results folder.  A file produced on another rank reaches
 * it in one wire format: a message of a fixed header and named files, which
 * rank 0 stores atomically in its folder. */
#ifndef CS_MPI_H
#define CS_MPI_H

#include <stddef.h>

#include "cs_status.h"

/* start MPI (threads serialised) in an MPI build run by mpirun; on every
 * rank but 0, stdout and stderr go to /dev/null.  0 on success, -1 when MPI
 * cannot start (the message is printed: nothing else can report it) */
int cs_mpi_init(int *argc, char ***argv);
void cs_mpi_finalize(void);

int cs_mpi_rank(void);  /* 0 .. cs_mpi_size() - 1 */
int cs_mpi_size(void);

/* create a private scratch folder under $TMPDIR (or /tmp) for a rank's
 * files and put its path in dir; 0 on success */
int cs_mpi_scratch(char *dir, size_t size);
/* remove a scratch folder of cs_mpi_scratch() and whatever is left in it
 * (the files of a case or start that was not sent, its cases/ folder) */
void cs_mpi_scratch_remove(const char *dir);

/* rank 0 tells every rank whether to go on: returns go as rank 0 gave it */
int cs_mpi_go(int go);

/* ---- a sweep's cases over the ranks -------------------------------------------
 * Rank 0 keeps the queue of pending cases.  One extra thread of rank 0
 * serves the other ranks, whose threads each ask for the next case (one at a
 * time), run it into a scratch folder and send its files back; rank 0's
 * other threads take cases from the same queue. */

/* run case k into folder dir (its files under dir): 0 done, 1 failed (a
 * result all the same), -1 not stored (why into why[n]), -2 interrupted
 * (SIGINT or SIGTERM on the rank that ran it) */
typedef int (*csCaseFn)(void *ctx, int k, const char *dir, char *why, size_t n);
/* a case has ended with result r, why it was not stored (serialised) */
typedef void (*csCaseDoneFn)(void *ctx, int r, const char *why);
enum { CS_CASE_LOST = -1, CS_CASE_INTERRUPTED = -2 };

typedef struct {
  csCaseFn run;
  csCaseDoneFn done;
  void *ctx;
  const char *const *files;  /* the case's files: printf patterns of k,
                                relative to the folder, NULL-terminated */
  const volatile int *cancel;
} csCaseWork;

/* rank 0: the np cases of pending over every rank, `threads` threads here */
void cs_mpi_serve_cases(const csCaseWork *w, const int *pending, int np, int threads,
                        const char *dir);
/* any other rank: run the cases rank 0 hands out on `threads` threads */
csStatus cs_mpi_work_cases(const csCaseWork *w, int threads, csError *err);

/* ---- jobs computed on every rank ----------------------------------------------------
 * Job i of n ran on rank i mod ranks; its bytes (len[i] at base + off[i])
 * go from there to every rank, so that all ranks hold all results. */
void cs_mpi_share_jobs(void *base, const size_t *off, const size_t *len, int n);

/* ---- an optimisation's starts -----------------------------------------------------
 * Start k ran on rank k mod ranks (all on rank 0 when serial).  Its record
 * (size bytes at recs + k size) and its history file (the printf pattern
 * part of k, in dir) go to rank 0, into recs and rank 0's dir.  Returns the
 * number of starts whose history could not be stored. */
int cs_mpi_gather_starts(void *recs, size_t size, int starts, int serial, const char *dir,
                         const char *part);

#endif
