/* cs_status.h - status codes and error details shared by every cranesim call.
 *
 * Every library call that can fail returns a csStatus; CS_OK is zero.  Where a
 * call can say more (which file, line, key), it fills a csError the caller
 * passed in.  Library code never prints and never exits: only main() decides. */
#ifndef CS_STATUS_H
#define CS_STATUS_H

typedef enum {
  CS_OK = 0,
  CS_ERR_ARG,          /* a bad argument from the caller (NULL, size) */
  CS_ERR_NOMEM,        /* allocation failed */
  CS_ERR_IO,           /* a file could not be opened, read or written */
  CS_ERR_PARSE,        /* malformed input text (INI syntax, number) */
  CS_ERR_UNKNOWN_KEY,  /* a parameter name that the registry does not know */
  CS_ERR_BOUNDS,       /* a value outside its registered bounds */
  CS_ERR_INVALID,      /* values that are each fine but inconsistent together */
  CS_ERR_NOT_SPD,      /* mass matrix not symmetric positive definite */
  CS_ERR_FRICTION,     /* the friction/reaction loop did not converge */
  CS_ERR_DIVERGED,     /* the solution left its valid range (step too large) */
  CS_ERR_EQUILIBRIUM,  /* the static equilibrium could not be found */
  CS_ERR_CANCELLED,    /* stopped on request (Ctrl-C) */
  CS_ERR_EXISTS,       /* an output folder exists and may not be overwritten */
  CS_ERR_TOLERANCE,    /* an adaptive integrator could not meet its tolerance */
  CS_ERR_BUSY,         /* another process writes the same results folder */
  CS_ERR_COUNT
} csStatus;

/* details of a failure: what, where (file:line, key) and a sentence */
typedef struct {
  csStatus code;       /* the status that was returned */
  char file[1024];     /* input file, "" when not from a file */
  int line;            /* line in file, 0 when unknown */
  char key[128];       /* parameter or key name, "" when none */
  char msg[512];       /* one human-readable sentence */
} csError;

/* the constant name of a status, e.g. "CS_ERR_BOUNDS" */
const char *cs_status_name(csStatus s);

/* fill err (may be NULL) and return code; fmt is printf-like */
csStatus cs_error_set(csError *err, csStatus code, const char *key,
                      const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* clear err to CS_OK */
void cs_error_clear(csError *err);

/* format "file:line: key: msg" into buf (what main prints) */
void cs_error_format(const csError *err, char *buf, int size);

#endif
