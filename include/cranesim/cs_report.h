/* cs_report.h - report.md of a results folder: what was run (from
 * manifest.ini), the tables (metrics, summary, comparison, sensitivity) and
 * the figures found in plots/, readable on its own.  Written at the end of
 * every run and again by scripts/plot.sh after it has made the figures,
 * with report.html beside it. */
#ifndef CS_REPORT_H
#define CS_REPORT_H

#include "cs_status.h"

/* report.md, then report.html from it */
csStatus cs_report_write(const char *dir, csError *err);

/* report.html from report.md (report_html.c): one self-contained page,
 * figures inline as PNG data, every table sortable, the whole summary */
csStatus cs_report_html_write(const char *dir, csError *err);

#endif
