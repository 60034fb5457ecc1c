/* status.c - names of status codes and the csError helpers. */
#include "cs_status.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static const char *const status_names[CS_ERR_COUNT] = {
    "CS_OK",           "CS_ERR_ARG",       "CS_ERR_NOMEM",
    "CS_ERR_IO",       "CS_ERR_PARSE",     "CS_ERR_UNKNOWN_KEY",
    "CS_ERR_BOUNDS",   "CS_ERR_INVALID",   "CS_ERR_NOT_SPD",
    "CS_ERR_FRICTION", "CS_ERR_DIVERGED",  "CS_ERR_EQUILIBRIUM",
    "CS_ERR_CANCELLED", "CS_ERR_EXISTS",    "CS_ERR_TOLERANCE",
    "CS_ERR_BUSY",
};

const char *cs_status_name(csStatus s) {
  if ((int)s < 0 || s >= CS_ERR_COUNT) return "CS_ERR_UNKNOWN_STATUS";
  return status_names[s];
}

void cs_error_clear(csError *err) {
  if (err) memset(err, 0, sizeof *err);
}

csStatus cs_error_set(csError *err, csStatus code, const char *key,
                      const char *fmt, ...) {
  if (!err) return code;
  err->code = code;
  if (key) snprintf(err->key, sizeof err->key, "%s", key);
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err->msg, sizeof err->msg, fmt, ap);
  va_end(ap);
  return code;
}

void cs_error_format(const csError *err, char *buf, int size) {
  int n = 0;
  if (size <= 0) return;
  buf[0] = '\0';
  if (err->file[0]) {
    n += snprintf(buf + n, (size_t)(size - n), "%s:", err->file);
    if (n < size && err->line > 0)
      n += snprintf(buf + n, (size_t)(size - n), "%d:", err->line);
    if (n < size) n += snprintf(buf + n, (size_t)(size - n), " ");
  }
  if (n < size && err->key[0])
    n += snprintf(buf + n, (size_t)(size - n), "%s: ", err->key);
  if (n < size) snprintf(buf + n, (size_t)(size - n), "%s", err->msg);
}
