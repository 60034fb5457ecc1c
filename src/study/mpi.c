/* mpi.c - every MPI call of cranesim: ranks, scratch folders, the go
 * signal, the case server of sweeps, the gathering of optimisation starts,
 * and the one wire format that carries files to rank 0.  Without MPI the
 * same calls describe one rank and do nothing.  MPI calls are serialised
 * (MPI_THREAD_SERIALIZED). */
#include "cs_mpi.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#ifdef CS_MPI
#include <mpi.h>
#endif
#ifdef _OPENMP
#include <omp.h>
#endif

#include "cs_files.h"

int cs_mpi_init(int *argc, char ***argv) {
#ifdef CS_MPI
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS ||
      provided < MPI_THREAD_SERIALIZED) {
    fprintf(stderr, "cranesim: error: MPI could not start with MPI_THREAD_SERIALIZED\n");
    return -1;
  }
  if (cs_mpi_rank() > 0 && (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr))) return -1;
#else
  (void)argc, (void)argv;
#endif
  return 0;
}

void cs_mpi_finalize(void) {
#ifdef CS_MPI
  MPI_Finalize();
#endif
}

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

void cs_mpi_scratch_remove(const char *dir) {
  if (!dir || !strstr(dir, "cranesim-rank-")) return; /* only a folder of ours */
  char sub[2][1100];
  snprintf(sub[0], sizeof sub[0], "%s/cases", dir);
  snprintf(sub[1], sizeof sub[1], "%s", dir);
  for (int k = 0; k < 2; k++) {
    DIR *d = opendir(sub[k]);
    if (!d) continue;
    struct dirent *e;
    while ((e = readdir(d))) {
      if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..") || !strcmp(e->d_name, "cases")) continue;
      char p[2400];
      snprintf(p, sizeof p, "%.1100s/%.255s", sub[k], e->d_name);
      unlink(p);
    }
    closedir(d);
    rmdir(sub[k]);
  }
}

int cs_mpi_go(int go) {
#ifdef CS_MPI
  if (cs_mpi_size() > 1) MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
  return go;
}

#ifdef CS_MPI

/* ---- the wire format: a header, then (name length, name, size, bytes) per file */

typedef struct {
  char *p;
  size_t n, cap;
} csBuf;

static int buf_put(csBuf *b, const void *data, size_t n) {
  if (b->n + n > b->cap) {
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->n + n) cap *= 2;
    char *q = realloc(b->p, cap);
    if (!q) return -1;
    b->p = q;
    b->cap = cap;
  }
  memcpy(b->p + b->n, data, n);
  b->n += n;
  return 0;
}

/* append file `name` of dir (nothing when it does not exist), then delete it */
static int pack_file(csBuf *b, const char *dir, const char *name) {
  char path[1100], *data;
  size_t len;
  snprintf(path, sizeof path, "%s/%s", dir, name);
  struct stat sb;
  if (stat(path, &sb) != 0) return 0;
  if (cs_file_read(path, (size_t)1 << 31, "a result file", &data, &len, NULL) != CS_OK) return -1;
  remove(path);
  int nl = (int)strlen(name);
  long ln = (long)len;
  int rc = buf_put(b, &nl, sizeof nl) | buf_put(b, name, (size_t)nl) | buf_put(b, &ln, sizeof ln) |
           buf_put(b, data, len);
  free(data);
  return rc;
}

/* send a header and the files of dir to rank 0 */
static int send_files(int tag, const void *head, size_t nhead, const char *dir, char names[][128], int nnames) {
  csBuf b = {0};
  int bad = buf_put(&b, head, nhead);
  for (int i = 0; i < nnames; i++)
    if (pack_file(&b, dir, names[i]) != 0) bad = 1;
  if (bad) b.n = 0; /* an empty message: nothing to store */
  MPI_Send(b.p ? b.p : "", (int)b.n, MPI_BYTE, 0, tag, MPI_COMM_WORLD);
  free(b.p);
  return bad ? -1 : 0;
}

/* store the files of a message in dir; its header into head.  -1 when the
 * message is empty or a file could not be stored */
static int store_files(const char *p, size_t n, void *head, size_t nhead, const char *dir) {
  if (n < nhead) return -1;
  memcpy(head, p, nhead);
  size_t at = nhead;
  while (at + sizeof(int) <= n) {
    int nl;
    long len;
    char name[256], path[1100];
    memcpy(&nl, p + at, sizeof nl);
    at += sizeof nl;
    if (nl <= 0 || nl >= (int)sizeof name || at + (size_t)nl + sizeof len > n) return -1;
    memcpy(name, p + at, (size_t)nl);
    name[nl] = 0;
    at += (size_t)nl;
    memcpy(&len, p + at, sizeof len);
    at += sizeof len;
    if (len < 0 || at + (size_t)len > n || strstr(name, "..")) return -1;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (cs_out_write(path, p + at, (size_t)len, NULL) != CS_OK) return -1;
    at += (size_t)len;
  }
  return 0;
}

/* receive a whole message of tag from source */
static char *recv_message(int source, int tag, int *n) {
  MPI_Status ms;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &ms);
  MPI_Get_count(&ms, MPI_BYTE, n);
  char *msg = malloc((size_t)*n + 1);
  MPI_Recv(msg ? msg : (char[1]){0}, msg ? *n : 0, MPI_BYTE, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return msg;
}

/* the file names of case k */
static int case_files(const csCaseWork *w, int k, char names[][128], int max) {
  int n = 0;
  for (; w->files[n] && n < max; n++) snprintf(names[n], sizeof names[n], w->files[n], k);
  return n;
}

/* ---- a sweep's cases ------------------------------------------------------------ */

enum { TAG_REQUEST = 11, TAG_WORK = 12, TAG_RESULT = 13, TAG_START = 20 };

static int cancelled(const csCaseWork *w) { return w->cancel && *w->cancel; }

/* what a rank sends back with a case's files */
typedef struct {
  int k, r;                  /* the case and its result (csCaseFn's) */
  char why[400];             /* why it was not stored */
} case_head;

/* rank 0's server thread: hand out cases until every remote thread has
 * been told to stop and every case it took has come back */
static void serve(const csCaseWork *w, const int *pending, int np, int *next, int remote, const char *dir) {
  int stopped = 0, outstanding = 0;
  while (stopped < remote || outstanding > 0) {
    int flag = 0;
    MPI_Status ms;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &ms);
    if (!flag) {
      struct timespec nap = {0, 500000}; /* 0.5 ms: no busy wait */
      nanosleep(&nap, NULL);
      continue;
    }
    if (ms.MPI_TAG == TAG_REQUEST) {
      int quit = 0, k = -1;
      MPI_Recv(&quit, 1, MPI_INT, ms.MPI_SOURCE, TAG_REQUEST, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (!quit && !cancelled(w)) {
#pragma omp critical(cs_queue)
        if (*next < np) k = pending[(*next)++];
      }
      if (k >= 0) outstanding++;
      else stopped++;
      MPI_Send(&k, 1, MPI_INT, ms.MPI_SOURCE, TAG_WORK, MPI_COMM_WORLD);
    } else if (ms.MPI_TAG == TAG_RESULT) {
      int n = 0;
      case_head head = {-1, CS_CASE_LOST, ""};
      char *msg = recv_message(ms.MPI_SOURCE, TAG_RESULT, &n);
      int stored = msg && store_files(msg, (size_t)n, &head, sizeof head, dir) == 0;
      int r = stored ? head.r : head.r == CS_CASE_INTERRUPTED ? head.r : CS_CASE_LOST;
      head.why[sizeof head.why - 1] = '\0';
      if (!stored && r == CS_CASE_LOST && !head.why[0])
        snprintf(head.why, sizeof head.why, "rank %d: its files could not be stored in %.200s", ms.MPI_SOURCE, dir);
      free(msg);
      outstanding--;
#pragma omp critical(cs_progress)
      w->done(w->ctx, r, head.why);
    }
  }
}

void cs_mpi_serve_cases(const csCaseWork *w, const int *pending, int np, int threads, const char *dir) {
  int nranks = cs_mpi_size(), remote = 0, next = 0;
  int *counts = malloc(sizeof(int) * (size_t)nranks);
  MPI_Gather(&threads, 1, MPI_INT, counts, 1, MPI_INT, 0, MPI_COMM_WORLD);
  for (int r = 1; counts && r < nranks; r++) remote += counts[r];
  free(counts);
#pragma omp parallel num_threads(threads + 1)
  {
#ifdef _OPENMP
    int server = omp_get_thread_num() == 0;
#else
    int server = 1;
#endif
    if (server) {
      serve(w, pending, np, &next, remote, dir);
    } else {
      for (;;) {
        int k = -1;
#pragma omp critical(cs_queue)
        if (next < np && !cancelled(w)) k = pending[next++];
        if (k < 0) break;
        char why[400] = "";
        int r = w->run(w->ctx, k, dir, why, sizeof why);
#pragma omp critical(cs_progress)
        w->done(w->ctx, r, why);
      }
    }
  }
}

csStatus cs_mpi_work_cases(const csCaseWork *w, int threads, csError *err) {
  MPI_Gather(&threads, 1, MPI_INT, NULL, 1, MPI_INT, 0, MPI_COMM_WORLD);
  char scratch[512], cases[600];
  int ok = cs_mpi_scratch(scratch, sizeof scratch) == 0;
  snprintf(cases, sizeof cases, "%s/cases", scratch);
  if (ok) ok = mkdir(cases, 0777) == 0;
#pragma omp parallel num_threads(threads)
  for (;;) {
    int k = -1, quit = !ok || cancelled(w);
#pragma omp critical(cs_mpi)
    {
      MPI_Send(&quit, 1, MPI_INT, 0, TAG_REQUEST, MPI_COMM_WORLD);
      MPI_Recv(&k, 1, MPI_INT, 0, TAG_WORK, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    }
    if (k < 0) break;
    case_head head = {k, 0, ""};
    head.r = w->run(w->ctx, k, scratch, head.why, sizeof head.why);
    if (head.why[0]) { /* say which rank */
      char t[sizeof head.why];
      snprintf(t, sizeof t, "rank %d: %s", cs_mpi_rank(), head.why);
      memcpy(head.why, t, sizeof t);
    }
    char names[8][128];
    int n = head.r >= 0 ? case_files(w, k, names, 8) : 0;
#pragma omp critical(cs_mpi)
    send_files(TAG_RESULT, &head, sizeof head, scratch, names, n);
  }
  if (ok) cs_mpi_scratch_remove(scratch); /* the files of a case that was not sent, too */
  if (!ok) return cs_error_set(err, CS_ERR_IO, "TMPDIR", "rank %d: no scratch folder in %s", cs_mpi_rank(), scratch);
  return CS_OK;
}

/* ---- jobs computed on every rank --------------------------------------------------- */

void cs_mpi_share_jobs(void *base, const size_t *off, const size_t *len, int n) {
  int ranks = cs_mpi_size();
  for (int i = 0; i < n; i++)
    MPI_Bcast((char *)base + off[i], (int)len[i], MPI_BYTE, i % ranks, MPI_COMM_WORLD);
}

/* ---- an optimisation's starts ------------------------------------------------------ */

int cs_mpi_gather_starts(void *recs, size_t size, int starts, int serial, const char *dir, const char *part) {
  int lost = 0, rank = cs_mpi_rank(), nranks = cs_mpi_size();
  for (int k = 0; k < starts; k++) {
    int owner = serial ? 0 : k % nranks;
    if (owner == 0) continue;
    char name[1][128];
    snprintf(name[0], sizeof name[0], part, k);
    void *rec = (char *)recs + (size_t)k * size;
    if (rank == owner) {
      send_files(TAG_START, rec, size, dir, name, 1); /* in order of k */
    } else if (rank == 0) {
      int n = 0;
      char *msg = recv_message(owner, TAG_START, &n);
      if (!msg || store_files(msg, (size_t)n, rec, size, dir) != 0) lost++;
      free(msg);
    }
  }
  return lost;
}

#else /* one rank: nothing to serve, work or gather */

void cs_mpi_serve_cases(const csCaseWork *w, const int *pending, int np, int threads, const char *dir) {
  (void)w, (void)pending, (void)np, (void)threads, (void)dir;
}

csStatus cs_mpi_work_cases(const csCaseWork *w, int threads, csError *err) {
  (void)w, (void)threads, (void)err;
  return CS_OK;
}

int cs_mpi_gather_starts(void *recs, size_t size, int starts, int serial, const char *dir, const char *part) {
  (void)recs, (void)size, (void)starts, (void)serial, (void)dir, (void)part;
  return 0;
}

void cs_mpi_share_jobs(void *base, const size_t *off, const size_t *len, int n) {
  (void)base, (void)off, (void)len, (void)n;
}

#endif
