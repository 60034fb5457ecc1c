/* test_files.c - inputs and outputs as files.c promises them: regular
 * files within their limit only (a folder, /dev/zero, a FIFO and an
 * oversized file refused with the path), atomic replacement of a regular
 * file, a FIFO written through, a symbolic link followed and kept, a
 * folder in the way refused, and one writer per folder (a lock that a
 * second holder sees and that dies with its process). */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "check.h"
#include "cs_files.h"

static char root[] = "/tmp/cs_test_filesXXXXXX";

static void put(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  fputs(text, f);
  fclose(f);
}

static int is_regular(const char *path) {
  struct stat sb;
  return lstat(path, &sb) == 0 && S_ISREG(sb.st_mode);
}

/* inputs: what is read, what is refused */
static void inputs(void) {
  char path[600], *text;
  size_t len;
  csError err;
  snprintf(path, sizeof path, "%s/in.txt", root);
  put(path, "hello\n");
  CHECK(cs_file_read(path, 100, "the test file", &text, &len, &err) == CS_OK && len == 6 &&
        strcmp(text, "hello\n") == 0, "a regular file is read whole");
  free(text);
  CHECK(cs_file_read(path, 5, "the test file", &text, &len, &err) == CS_ERR_IO && strstr(err.msg, "more than") &&
        strcmp(err.file, path) == 0, "a file over its limit is refused: %s", err.msg);
  CHECK(cs_file_read(root, 100, "the model file", &text, &len, &err) == CS_ERR_IO && strstr(err.msg, "a folder"),
        "a folder is refused: %s", err.msg);
  CHECK(cs_file_read("/dev/zero", 100, "the data file", &text, &len, &err) == CS_ERR_IO &&
        strstr(err.msg, "character device") && strcmp(err.file, "/dev/zero") == 0, "/dev/zero is refused: %s", err.msg);
  snprintf(path, sizeof path, "%s/fifo", root);
  CHECK(mkfifo(path, 0600) == 0, "a FIFO");
  CHECK(cs_file_read(path, 100, "the study file", &text, &len, &err) == CS_ERR_IO && strstr(err.msg, "FIFO"),
        "a FIFO is refused at once (no reader blocks): %s", err.msg);
  CHECK(cs_file_read("/no/such/file", 100, "the file", &text, &len, &err) == CS_ERR_IO &&
        strstr(err.msg, "No such file"), "a missing file names the system's reason: %s", err.msg);
  NOTE("%s", err.msg);
}

/* outputs: atomic, through FIFOs, along links, never over a folder */
static void outputs(void) {
  char path[600], tmp[700];
  csError err;
  csOut o;
  snprintf(path, sizeof path, "%s/out.csv", root);
  put(path, "old\n");
  CHECK(cs_out_open(&o, path, &err) == CS_OK, "open");
  fprintf(o.f, "new\n");
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(path, "r");
  char line[64] = "";
  CHECK(f && fgets(line, sizeof line, f) && strcmp(line, "old\n") == 0 && access(tmp, F_OK) == 0,
        "while written, the old file stays whole under its name and the new one is PATH.tmp");
  if (f) fclose(f);
  CHECK(cs_out_commit(&o, &err) == CS_OK && access(tmp, F_OK) != 0, "committed, no .tmp left");
  f = fopen(path, "r");
  CHECK(f && fgets(line, sizeof line, f) && strcmp(line, "new\n") == 0, "the new content is in place");
  if (f) fclose(f);

  /* abort leaves the old file and no .tmp */
  CHECK(cs_out_open(&o, path, &err) == CS_OK, "open again");
  fprintf(o.f, "half");
  cs_out_abort(&o);
  f = fopen(path, "r");
  CHECK(f && fgets(line, sizeof line, f) && strcmp(line, "new\n") == 0 && access(tmp, F_OK) != 0,
        "an aborted output changes nothing");
  if (f) fclose(f);

  /* a long output: buffered (CS_OUT_BUFFER bytes reach the disk in one
   * write), and whole and in order across the buffer's boundaries */
  {
    size_t n = 3 * CS_OUT_BUFFER + 123;
    CHECK(cs_out_open(&o, path, &err) == CS_OK && o.buf, "open with its own buffer");
    for (size_t i = 0; i < CS_OUT_BUFFER - 1; i++) fputc('a' + (int)(i % 26), o.f);
    struct stat sb;
    CHECK(stat(tmp, &sb) == 0 && sb.st_size == 0, "less than a buffer written: nothing sent yet (%lld bytes)",
          (long long)sb.st_size);
    for (size_t i = CS_OUT_BUFFER - 1; i < n; i++) fputc('a' + (int)(i % 26), o.f);
    CHECK(cs_out_commit(&o, &err) == CS_OK && !o.buf, "commit frees the buffer");
    f = fopen(path, "r");
    size_t k = 0, bad = 0;
    for (int c; f && (c = fgetc(f)) != EOF; k++) bad += c != 'a' + (int)(k % 26);
    CHECK(f && k == n && bad == 0, "%zu of %zu bytes back, %zu out of place", k, n, bad);
    if (f) fclose(f);
    put(path, "new\n");
  }

  /* a symbolic link: its target is replaced, the link stays a link */
  char target[600], link[600];
  snprintf(target, sizeof target, "%s/target.csv", root);
  snprintf(link, sizeof link, "%s/link.csv", root);
  put(target, "t\n");
  CHECK(symlink(target, link) == 0, "symlink");
  CHECK(cs_out_write(link, "via link\n", 9, &err) == CS_OK, "write along a link: %s", err.msg);
  struct stat sb;
  CHECK(lstat(link, &sb) == 0 && S_ISLNK(sb.st_mode), "the link is still a link");
  f = fopen(target, "r");
  CHECK(f && fgets(line, sizeof line, f) && strcmp(line, "via link\n") == 0 && is_regular(target),
        "its target holds the new content");
  if (f) fclose(f);
  snprintf(link, sizeof link, "%s/dangling.csv", root);
  CHECK(symlink("/no/such/place/x.csv", link) == 0, "a dangling link");
  CHECK(cs_out_write(link, "x", 1, &err) == CS_ERR_IO && strstr(err.msg, "link"), "a dangling link is refused: %s",
        err.msg);

  /* a folder in the way is refused, and stays a folder */
  char dir[600];
  snprintf(dir, sizeof dir, "%s/adir", root);
  mkdir(dir, 0777);
  CHECK(cs_out_write(dir, "x", 1, &err) == CS_ERR_IO && strstr(err.msg, "folder"), "a folder is refused: %s", err.msg);
  CHECK(stat(dir, &sb) == 0 && S_ISDIR(sb.st_mode), "the folder is untouched");

  /* a FIFO is written through, not replaced by a file */
  char fifo[600];
  snprintf(fifo, sizeof fifo, "%s/outfifo", root);
  CHECK(mkfifo(fifo, 0600) == 0, "an output FIFO");
  pid_t pid = fork();
  if (pid == 0) { /* the reader */
    int fd = open(fifo, O_RDONLY);
    char buf[64];
    ssize_t n = read(fd, buf, sizeof buf);
    _exit(n == 8 && memcmp(buf, "through\n", 8) == 0 ? 0 : 1);
  }
  CHECK(cs_out_write(fifo, "through\n", 8, &err) == CS_OK, "write into a FIFO: %s", err.msg);
  int status = 0;
  waitpid(pid, &status, 0);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0, "the reader got the bytes");
  CHECK(lstat(fifo, &sb) == 0 && S_ISFIFO(sb.st_mode), "the FIFO is still a FIFO");
  CHECK(cs_out_write("/dev/null", "x", 1, &err) == CS_OK, "a character device is written through");
  CHECK(lstat("/dev/null", &sb) == 0 && S_ISCHR(sb.st_mode), "/dev/null is still a device");

  /* a write that fails names the path and the reason: /dev/full */
  if (access("/dev/full", W_OK) == 0) {
    CHECK(cs_out_write("/dev/full", "x", 1, &err) == CS_ERR_IO && strstr(err.msg, "No space left") &&
          strcmp(err.file, "/dev/full") == 0, "a full device: %s", err.msg);
    NOTE("%s: %s", err.file, err.msg);
  }
}

/* one writer per folder */
static void locks(void) {
  csLock a, b;
  csError err;
  char rp[700];
  CHECK(cs_lock_take(&a, root, &err) == CS_OK, "the first writer takes the lock");
  snprintf(rp, sizeof rp, "%s/.reserve", root);
  size_t got = cs_lock_reserve(&a, 10000);
  struct stat sb;
  CHECK(got == 8192 && stat(rp, &sb) == 0 && sb.st_size == 8192, "a reserve of whole blocks, as asked: %zu", got);
  /* (never more than a quarter of the free space: test_cli's 40 KB disk) */
  pid_t pid = fork();
  if (pid == 0) { /* a second process is refused, with the holder's id */
    csLock c;
    csError e2;
    char want[32];
    snprintf(want, sizeof want, "process %ld", (long)getppid());
    _exit(cs_lock_take(&c, root, &e2) == CS_ERR_BUSY && strstr(e2.msg, want) ? 0 : 1);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0, "a second process gets CS_ERR_BUSY naming the holder");
  cs_lock_free_reserve(&a);
  CHECK(access(rp, F_OK) != 0, "the reserve is given back before the last word");
  cs_lock_release(&a);
  CHECK(cs_lock_take(&b, root, &err) == CS_OK, "released: the lock can be taken again");
  cs_lock_release(&b);
  /* a killed holder leaves nothing stuck */
  pid = fork();
  if (pid == 0) {
    csLock c;
    csError e2;
    if (cs_lock_take(&c, root, &e2) != CS_OK) _exit(1);
    pause();
    _exit(0);
  }
  struct timespec nap = {0, 200000000};
  nanosleep(&nap, NULL);
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  CHECK(cs_lock_take(&b, root, &err) == CS_OK, "after the holder was killed the lock is free: %s", err.msg);
  cs_lock_release(&b);
}

int main(void) {
  CHECK(mkdtemp(root) != NULL, "temp dir");
  inputs();
  outputs();
  locks();
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf %s", root);
  CHECK(system(cmd) == 0, "cleanup");
  return check_done("test_files");
}
