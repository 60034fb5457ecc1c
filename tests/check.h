/* check.h - a tiny test harness: CHECK(cond, fmt, ...) records a pass or a
 * failure with a message; check_done() prints "N passed, N failed". */
#ifndef CHECK_H
#define CHECK_H

#include <stdio.h>

extern int check_passed, check_failed;

#define CHECK(cond, ...)                                             \
  do {                                                               \
    if (cond) {                                                      \
      check_passed++;                                                \
    } else {                                                         \
      check_failed++;                                                \
      fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);           \
      fprintf(stderr, __VA_ARGS__);                                  \
      fputc('\n', stderr);                                           \
    }                                                                \
  } while (0)

/* print a figure the test measured (kept in the log) */
#define NOTE(...)                        \
  do {                                   \
    fprintf(stdout, "  note: ");         \
    fprintf(stdout, __VA_ARGS__);        \
    fputc('\n', stdout);                 \
  } while (0)

int check_done(const char *name);

#endif
