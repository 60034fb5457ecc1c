/* bench_wall.c - the whole-process wall time of a command, as a user sees
 * it: spawned N times (output to /dev/null), the best and the mean.
 *   bench_wall N COMMAND [ARGS...]  ->  "best 65.0 ms, mean 67.1 ms over 10" */
#define _GNU_SOURCE
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <time.h>
#include <fcntl.h>
extern char **environ;
int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: bench_wall N COMMAND [ARGS...]\n");
    return 2;
  }
  int n = atoi(argv[1]);
  double best = 1e9, sum = 0;
  for (int i = 0; i < n; i++) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    pid_t pid;
    if (posix_spawn(&pid, argv[2], &fa, NULL, argv + 2, environ)) { perror("spawn"); return 1; }
    int st;
    waitpid(pid, &st, 0);
    clock_gettime(CLOCK_MONOTONIC, &b);
    double t = (b.tv_sec - a.tv_sec) * 1e3 + (b.tv_nsec - a.tv_nsec) * 1e-6;
    if (t < best) best = t;
    sum += t;
  }
  printf("best %.1f ms, mean %.1f ms over %d\n", best, sum / n, n);
  return 0;
}
