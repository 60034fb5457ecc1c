/* cs_stats.h - small statistics of results: rank correlation. */
#ifndef CS_STATS_H
#define CS_STATS_H

/* Spearman's rank correlation of x and y (n values, ties averaged); NaN
 * when one side is constant */
double cs_spearman(const double *x, const double *y, int n);

#endif
