/* sys.c - clock, threads, host, date and build commit. */
#include "cs_sys.h"

#include <stdio.h>
#include <time.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#ifndef CS_GIT
#define CS_GIT "unknown"
#endif

double cs_wall_clock(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int cs_thread_count(int requested) {
#ifdef _OPENMP
  return requested > 0 ? requested : omp_get_max_threads();
#else
  (void)requested;
  return 1;
#endif
}

void cs_utc_now(char *buf, size_t size) {
  time_t t = time(NULL);
  struct tm tm;
  if (!gmtime_r(&t, &tm) || strftime(buf, size, "%Y-%m-%dT%H:%M:%SZ", &tm) == 0)
    snprintf(buf, size, "unknown");
}

void cs_hostname(char *buf, size_t size) {
  if (size == 0) return;
  if (gethostname(buf, size - 1) != 0) snprintf(buf, size, "unknown");
  buf[size - 1] = '\0';
}

const char *cs_build_commit(void) { return CS_GIT; }
