/* files.c - whole-file inputs with limits, atomic outputs, folders, the
 * lock of a results folder. */
#define _DEFAULT_SOURCE /* flock, realpath */
#include "cs_files.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

/* ---- inputs ------------------------------------------------------------- */

static csStatus io_error(csError *err, const char *path, const char *fmt, const char *why) {
  cs_error_set(err, CS_ERR_IO, "", fmt, why);
  if (err) snprintf(err->file, sizeof err->file, "%s", path);
  return CS_ERR_IO;
}

/* what kind of thing sb is, for messages */
static const char *kind_of(const struct stat *sb) {
  if (S_ISDIR(sb->st_mode)) return "a folder";
  if (S_ISFIFO(sb->st_mode)) return "a FIFO";
  if (S_ISCHR(sb->st_mode)) return "a character device";
  if (S_ISBLK(sb->st_mode)) return "a block device";
  if (S_ISSOCK(sb->st_mode)) return "a socket";
  return "not a regular file";
}

csStatus cs_file_read(const char *path, size_t limit, const char *what,
                      char **text, size_t *len, csError *err) {
  *text = NULL;
  *len = 0;
  char msg[200];
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC); /* a FIFO must not block */
  if (fd < 0) {
    snprintf(msg, sizeof msg, "cannot open %s: %%s", what);
    return io_error(err, path, msg, strerror(errno));
  }
  struct stat sb;
  if (fstat(fd, &sb) != 0) {
    int e = errno;
    close(fd);
    return io_error(err, path, "cannot read it: %s", strerror(e));
  }
  if (!S_ISREG(sb.st_mode)) {
    close(fd);
    snprintf(msg, sizeof msg, "%s must be a regular file, and this is %%s", what);
    return io_error(err, path, msg, kind_of(&sb));
  }
  if ((unsigned long long)sb.st_size > (unsigned long long)limit) {
    close(fd);
    cs_error_set(err, CS_ERR_IO, "", "%s is %lld bytes, more than the %zu bytes allowed", what,
                 (long long)sb.st_size, limit);
    if (err) snprintf(err->file, sizeof err->file, "%s", path);
    return CS_ERR_IO;
  }
  size_t n = (size_t)sb.st_size, got = 0;
  char *buf = malloc(n + 1);
  if (!buf) {
    close(fd);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory reading %s", path);
  }
  /* read what is there, at most the limit (the file may grow meanwhile) */
  while (got < n) {
    ssize_t r = read(fd, buf + got, n - got);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      int e = errno;
      free(buf);
      close(fd);
      return io_error(err, path, "cannot read it: %s", strerror(e));
    }
    if (r == 0) break;
    got += (size_t)r;
  }
  close(fd);
  buf[got] = '\0';
  *text = buf;
  *len = got;
  return CS_OK;
}

/* ---- outputs ------------------------------------------------------------ */

csStatus cs_out_open(csOut *o, const char *path, csError *err) {
  memset(o, 0, sizeof *o);
  if (strlen(path) >= sizeof o->path - 8)
    return io_error(err, path, "%s", "the path is too long");
  snprintf(o->path, sizeof o->path, "%s", path);
  struct stat sb;
  int direct = 0;
  if (lstat(path, &sb) == 0 && S_ISLNK(sb.st_mode)) {
    /* a link: write where it points, keeping the link */
    char real[PATH_MAX];
    if (!realpath(path, real) || stat(real, &sb) != 0)
      return io_error(err, path, "%s", "is a symbolic link to nothing: remove it or write elsewhere");
    if (strlen(real) >= sizeof o->path - 8)
      return io_error(err, path, "%s", "the link's target path is too long");
    memcpy(o->path, real, strlen(real) + 1); /* it fits: checked above */
  }
  if (stat(o->path, &sb) == 0) {
    if (S_ISFIFO(sb.st_mode) || S_ISCHR(sb.st_mode)) direct = 1;
    else if (!S_ISREG(sb.st_mode))
      return io_error(err, path, "cannot write it: it is %s, not a file", kind_of(&sb));
  }
  if (direct) {
    o->f = fopen(o->path, "w");
    if (!o->f) return io_error(err, path, "cannot write it: %s", strerror(errno));
    return CS_OK;
  }
  snprintf(o->tmp, sizeof o->tmp, "%s.tmp", o->path);
  o->f = fopen(o->tmp, "w");
  if (!o->f) {
    int e = errno;
    o->tmp[0] = '\0';
    return io_error(err, path, "cannot write it: %s", strerror(e));
  }
  /* a larger buffer than stdio's 4 KiB: fewer system calls (none without) */
  if ((o->buf = malloc(CS_OUT_BUFFER)) && setvbuf(o->f, o->buf, _IOFBF, CS_OUT_BUFFER) != 0) {
    free(o->buf);
    o->buf = NULL;
  }
  return CS_OK;
}

csStatus cs_out_open_in(csOut *o, const char *dir, const char *name, csError *err) {
  char path[1024];
  snprintf(path, sizeof path, "%.900s/%s", dir, name);
  return cs_out_open(o, path, err);
}

/* make the rename itself durable: sync the folder that holds path */
static void sync_parent(const char *path) {
  char dir[1024];
  const char *slash = strrchr(path, '/');
  if (slash == path) snprintf(dir, sizeof dir, "/");
  else if (slash) snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
  else snprintf(dir, sizeof dir, ".");
  int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    fsync(fd);
    close(fd);
  }
}

csStatus cs_out_commit(csOut *o, csError *err) {
  if (!o->f) return io_error(err, o->path, "%s", "was not opened");
  int e = 0;
  if (fflush(o->f) != 0) e = errno ? errno : EIO;
  if (!e && ferror(o->f)) e = o->errnum ? o->errnum : EIO;
  if (!e && o->tmp[0] && fsync(fileno(o->f)) != 0) e = errno;
  if (fclose(o->f) != 0 && !e) e = errno ? errno : EIO;
  o->f = NULL;
  free(o->buf);
  o->buf = NULL;
  if (e) {
    if (o->tmp[0]) remove(o->tmp);
    return io_error(err, o->path, "writing it failed: %s", strerror(e));
  }
  if (o->tmp[0]) {
    if (rename(o->tmp, o->path) != 0) {
      e = errno;
      remove(o->tmp);
      return io_error(err, o->path, "cannot put it in place: %s", strerror(e));
    }
    sync_parent(o->path);
  }
  return CS_OK;
}

csStatus cs_out_open2(csOut *a, csOut *b, const char *dir, const char *name_a,
                      const char *name_b, csError *err) {
  csStatus s = cs_out_open_in(a, dir, name_a, err);
  if (s == CS_OK && (s = cs_out_open_in(b, dir, name_b, err)) != CS_OK) cs_out_abort(a);
  return s;
}

csStatus cs_out_commit2(csOut *a, csOut *b, csError *err) {
  csStatus s = cs_out_commit(a, err);
  csStatus s2 = cs_out_commit(b, s == CS_OK ? err : NULL);
  return s != CS_OK ? s : s2;
}

void cs_out_abort(csOut *o) {
  if (o->f) fclose(o->f);
  o->f = NULL;
  free(o->buf);
  o->buf = NULL;
  if (o->tmp[0]) remove(o->tmp);
  o->tmp[0] = '\0';
}

csStatus cs_out_write(const char *path, const char *text, size_t len, csError *err) {
  csOut o;
  csStatus s = cs_out_open(&o, path, err);
  if (s != CS_OK) return s;
  if (len) fwrite(text, 1, len, o.f);
  return cs_out_commit(&o, err);
}

csStatus cs_mkdir_p(const char *path, csError *err) {
  char buf[1024];
  if (!path[0]) return io_error(err, path, "%s", "an empty folder name");
  if (strlen(path) >= sizeof buf) return io_error(err, path, "%s", "the path is too long");
  snprintf(buf, sizeof buf, "%s", path);
  for (char *p = buf + 1;; p++) {
    if (*p == '/' || *p == '\0') {
      char c = *p;
      *p = '\0';
      struct stat sb;
      if (mkdir(buf, 0777) != 0 && errno != EEXIST) {
        int e = errno;
        return io_error(err, buf, "cannot create the folder: %s", strerror(e));
      }
      if (stat(buf, &sb) == 0 && !S_ISDIR(sb.st_mode))
        return io_error(err, buf, "cannot create the folder: %s", "a file of that name is in the way");
      *p = c;
      if (c == '\0') break;
    }
  }
  return CS_OK;
}

void cs_csv_text(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; s++) fputc(*s == '"' || *s == '\n' ? '\'' : *s, f);
  fputc('"', f);
}

/* ---- the lock of a results folder ----------------------------------------- */

static void reserve_path(const csLock *l, char *buf, size_t n) {
  snprintf(buf, n, "%s/.reserve", l->dir);
}

csStatus cs_lock_take(csLock *l, const char *dir, csError *err) {
  memset(l, 0, sizeof *l);
  l->fd = -1;
  snprintf(l->dir, sizeof l->dir, "%s", dir);
  char path[1024];
  snprintf(path, sizeof path, "%.1000s/.lock", dir);
  int fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) return io_error(err, path, "cannot create the lock file: %s", strerror(errno));
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    int e = errno;
    char pid[32] = "";
    ssize_t n = pread(fd, pid, sizeof pid - 1, 0);
    pid[n > 0 ? n : 0] = '\0';
    pid[strcspn(pid, "\n")] = '\0';
    close(fd);
    if (e != EWOULDBLOCK) return io_error(err, path, "cannot lock it: %s", strerror(e));
    cs_error_set(err, CS_ERR_BUSY, "--out",
                 "%s is being written by another cranesim run (process %s): wait for it "
                 "to end, or write elsewhere with --out DIR", dir, pid[0] ? pid : "?");
    return CS_ERR_BUSY;
  }
  char pid[32];
  int n = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
  if (ftruncate(fd, 0) != 0 || pwrite(fd, pid, (size_t)n, 0) != n) {
    /* the lock holds all the same; only the process id is not on record */
  }
  l->fd = fd;
  return CS_OK;
}

size_t cs_lock_reserve(csLock *l, size_t bytes) {
  if (l->fd < 0 || bytes == 0) return 0;
  /* never more than a quarter of the free space: a reserve that fills a
   * small disk leaves no room for what it was kept for */
  struct statvfs vs;
  if (fstatvfs(l->fd, &vs) == 0) {
    unsigned long long avail = (unsigned long long)vs.f_bavail * vs.f_frsize;
    if (bytes > avail / 4) bytes = (size_t)(avail / 4);
  }
  bytes = bytes / 4096 * 4096;
  if (bytes == 0) return 0;
  char rp[1100];
  reserve_path(l, rp, sizeof rp);
  int rf = open(rp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  size_t got = 0;
  if (rf >= 0) { /* best effort (on a disk that is full already there is none) */
    static const char zeros[4096];
    while (got < bytes && write(rf, zeros, sizeof zeros) == (ssize_t)sizeof zeros) got += sizeof zeros;
    if (fsync(rf) != 0) got = 0;
    close(rf);
  }
  return got;
}


void cs_lock_free_reserve(csLock *l) {
  if (l->fd < 0) return;
  char rp[1100];
  reserve_path(l, rp, sizeof rp);
  unlink(rp);
}

void cs_lock_release(csLock *l) {
  if (l->fd < 0) return;
  cs_lock_free_reserve(l);
  flock(l->fd, LOCK_UN);
  close(l->fd);
  l->fd = -1;
}
