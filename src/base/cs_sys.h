/* cs_sys.h - what cranesim asks of the machine it runs on: the wall clock,
 * the thread count, the host name, the date and the commit it was built
 * from. */
#ifndef CS_SYS_H
#define CS_SYS_H

#include <stddef.h>

/* seconds on a monotonic clock (for wall times) */
double cs_wall_clock(void);

/* threads to use: `requested` when > 0, else every core OpenMP offers (1 in
 * a build without OpenMP) */
int cs_thread_count(int requested);

/* the current time in UTC, "2026-12-15T10:28:42Z" */
void cs_utc_now(char *buf, size_t size);

/* this machine's name ("unknown" when the system does not say) */
void cs_hostname(char *buf, size_t size);

/* the commit this program was built from ("unknown" outside git) */
const char *cs_build_commit(void);

#endif
