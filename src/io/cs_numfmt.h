/* cs_numfmt.h - numbers as text, fast: the bytes of printf("%.10g"),
 * about ten times sooner.
 *
 * The time series is 2,000 rows of 40-odd numbers; printf's exact decimal
 * conversion was most of the cost of writing it.  cs_fmt_g10() scales the
 * number to 10 significant digits in long double (one or two roundings of
 * a 64-bit mantissa) and formats them as %g does; where the number lies so
 * close to a halfway point between two 10-digit decimals that those
 * roundings could decide differently from printf (or is a NaN, an
 * infinity, or beyond 1e-45 .. 1e63), it asks snprintf.  The output is therefore
 * byte-identical to "%.10g" (tests/test_timeseries.c checks millions). */
#ifndef CS_NUMFMT_H
#define CS_NUMFMT_H

enum { CS_FMT_G10_MAX = 24 }; /* bytes a number needs, with the '\0' */

/* x as "%.10g" into buf (CS_FMT_G10_MAX bytes); returns the length */
int cs_fmt_g10(double x, char *buf);

#endif
