/* cs_files.h - files as cranesim reads and writes them.
 *
 * Inputs are read whole into memory: a regular file (a symbolic link to
 * one is followed) of at most the stated size, else an error that names the
 * path: a folder, a device such as /dev/zero, a FIFO or an oversized file is
 * never read.
 *
 * Outputs replace a regular file atomically: they are written to PATH.tmp,
 * flushed to the disk and renamed, so that neither a reader, a crash nor a
 * power cut leaves half a file under the final name.  A FIFO or character
 * device at PATH (/dev/stdout, say) is written straight through instead, a
 * symbolic link is followed to its target, and anything else there (a
 * folder, a socket, a block device, a dangling link) is refused.
 *
 * A folder that a run writes has one writer at a time: cs_lock_take() holds
 * an advisory lock on DIR/.lock (the operating system drops it when the
 * process dies, so a killed run never leaves it stuck); cs_lock_reserve()
 * keeps a reserve file, DIR/.reserve, of the size the run's last words need
 * (at most a quarter of the free space), whose space cs_lock_free_reserve()
 * gives back just before them (its manifest), so that the manifest can be
 * written even when the disk has filled up. */
#ifndef CS_FILES_H
#define CS_FILES_H

#include <stddef.h>
#include <stdio.h>

#include "cs_status.h"

/* size limits of the inputs, bytes */
#define CS_LIMIT_INI   ((size_t)1 << 20)   /* model and study files: 1 MiB */
#define CS_LIMIT_TABLE ((size_t)64 << 20)  /* drive tables: 64 MiB */
#define CS_LIMIT_DATA  ((size_t)1 << 30)   /* measured data: 1 GiB */

/* read path whole into *text (NUL-terminated, free() it) and its length
 * into *len; `what` names the input in messages ("the model file") */
csStatus cs_file_read(const char *path, size_t limit, const char *what,
                      char **text, size_t *len, csError *err);

/* an output being written: fprintf to f, then cs_out_commit() */
typedef struct {
  FILE *f;                   /* the stream to write */
  char path[1024];           /* where the file lands */
  char tmp[1040];            /* its temporary name; "" when written through */
  int errnum;                /* errno of the first failed write (set by the
                                writer that saw it), 0 when none */
  char *buf;                 /* the stream's buffer, CS_OUT_BUFFER bytes
                                (NULL: stdio's own) */
} csOut;

#define CS_OUT_BUFFER ((size_t)64 << 10) /* bytes */

/* open path for writing (see above); CS_ERR_IO with the reason otherwise */
csStatus cs_out_open(csOut *o, const char *path, csError *err);
/* the same for the file `name` in folder dir */
csStatus cs_out_open_in(csOut *o, const char *dir, const char *name, csError *err);
/* finish: flush, sync, close and rename into place; on any failure the
 * temporary file is removed and err names the path and the system's reason */
csStatus cs_out_commit(csOut *o, csError *err);
/* two outputs that belong together (a table as CSV and as markdown):
 * both open, or neither; and both committed (the first failure reported) */
csStatus cs_out_open2(csOut *a, csOut *b, const char *dir, const char *name_a,
                      const char *name_b, csError *err);
csStatus cs_out_commit2(csOut *a, csOut *b, csError *err);
/* give up: close and remove the temporary file */
void cs_out_abort(csOut *o);

/* write a whole file at once (atomically, as above) */
csStatus cs_out_write(const char *path, const char *text, size_t len,
                      csError *err);

/* create a folder and its parents (mkdir -p) */
csStatus cs_mkdir_p(const char *path, csError *err);

/* a text cell of a CSV file: in double quotes, with the quotes and line
 * breaks of s written as single quotes */
void cs_csv_text(FILE *f, const char *s);

/* the lock of a folder with one writer */
typedef struct {
  int fd;                    /* -1 when not held */
  char dir[1024];
} csLock;

/* take the lock of dir (which must exist); CS_ERR_BUSY with the process id
 * of the holder when another process has it */
csStatus cs_lock_take(csLock *l, const char *dir, csError *err);
/* a reserve of about `bytes` (whole 4 KiB blocks, at most a quarter of
 * the free space, none on a full disk); returns the bytes reserved */
size_t cs_lock_reserve(csLock *l, size_t bytes);
/* delete the reserve file: call it right before the run's last write */
void cs_lock_free_reserve(csLock *l);
/* drop the lock (and the reserve) */
void cs_lock_release(csLock *l);

#endif
