/* check.c - counters and the closing line of a test binary. */
#include "check.h"

int check_passed = 0, check_failed = 0;

int check_done(const char *name) {
  printf("%s: %d passed, %d failed\n", name, check_passed, check_failed);
  return check_failed ? 1 : 0;
}
