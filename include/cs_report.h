/* cs_report.h - report.md of a results folder: what was run (from
 * manifest.ini), the tables (metrics, summary, comparison, sensitivity) and
 * the figures found in plots/, readable on its own.  Written at the end of
 * every run and again by scripts/plot.sh after it has made the figures. */
#ifndef CS_REPORT_H
#define CS_REPORT_H

#include "cs_status.h"

csStatus cs_report_write(const char *dir, csError *err);

#endif
