/* report_html.c - report.html of a results folder: report.md rendered as
 * one self-contained page (its figures inline as PNG data, no external
 * reference), every table sortable by a click on its header, and the whole
 * summary.csv as a table of its own (angles in degrees).  The page opened
 * with #sort=TABLE:COLUMN[:desc] (TABLE: a table's id, COLUMN its number
 * from 0) comes sorted; tests use that to see the script work. */
#include "cs_report.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_csv.h"
#include "cs_files.h"
#include "cs_math.h"
#include "cs_metrics.h"
#include "cs_params.h"

static void esc(FILE *o, const char *s, size_t n) {
  for (size_t i = 0; i < n && s[i]; i++) {
    char c = s[i];
    if (c == '&') fputs("&amp;", o);
    else if (c == '<') fputs("&lt;", o);
    else if (c == '>') fputs("&gt;", o);
    else if (c == '"') fputs("&quot;", o);
    else fputc(c, o);
  }
}

/* inline markdown: `code`, **bold**, [text](link) as its text, \| as | */
static void inline_md(FILE *o, const char *s, size_t n) {
  for (size_t i = 0; i < n && s[i];) {
    if (s[i] == '\\' && i + 1 < n && s[i + 1] == '|') {
      fputc('|', o);
      i += 2;
    } else if (s[i] == '`') {
      const char *e = memchr(s + i + 1, '`', n - i - 1);
      if (!e) { esc(o, s + i, 1); i++; continue; }
      fputs("<code>", o);
      esc(o, s + i + 1, (size_t)(e - s - i - 1));
      fputs("</code>", o);
      i = (size_t)(e - s) + 1;
    } else if (s[i] == '[' && !(i > 0 && s[i - 1] == '!')) {
      const char *close = memchr(s + i, ']', n - i);
      if (close && (size_t)(close - s) + 1 < n && close[1] == '(' && memchr(close, ')', n - (size_t)(close - s))) {
        inline_md(o, s + i + 1, (size_t)(close - s - i - 1)); /* the text, no link out */
        i = (size_t)((const char *)memchr(close, ')', n - (size_t)(close - s)) - s) + 1;
      } else {
        esc(o, s + i, 1);
        i++;
      }
    } else {
      esc(o, s + i, 1);
      i++;
    }
  }
}

static const char B64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/* the image at dir/rel as a data: URL (0: cannot read it) */
static int put_image(FILE *o, const char *dir, const char *rel, const char *alt) {
  char path[1200];
  snprintf(path, sizeof path, "%s/%s", dir, rel);
  char *data;
  size_t len;
  csError err;
  if (strstr(rel, "://") || cs_file_read(path, CS_LIMIT_TABLE, "a figure", &data, &len, &err) != CS_OK) return 0;
  const unsigned char *b = (const unsigned char *)data;
  fputs("<figure><img alt=\"", o);
  esc(o, alt, strlen(alt));
  fputs("\" src=\"data:image/png;base64,", o);
  for (size_t i = 0; i < len; i += 3) {
    unsigned v = (unsigned)b[i] << 16 | (i + 1 < len ? (unsigned)b[i + 1] << 8 : 0) | (i + 2 < len ? b[i + 2] : 0);
    fputc(B64[v >> 18 & 63], o);
    fputc(B64[v >> 12 & 63], o);
    fputc(i + 1 < len ? B64[v >> 6 & 63] : '=', o);
    fputc(i + 2 < len ? B64[v & 63] : '=', o);
  }
  fputs("\"><figcaption>", o);
  esc(o, alt, strlen(alt));
  fputs("</figcaption></figure>\n", o);
  free(data);
  return 1;
}

/* the cells of a markdown table row (split at unescaped '|') */
static void table_row(FILE *o, const char *line, const char *tag) {
  const char *p = line + 1;
  fputs("<tr>", o);
  while (*p && *p != '\n') {
    const char *e = p;
    while (*e && *e != '\n' && !(*e == '|' && e[-1] != '\\')) e++;
    if (*e != '|') break;
    const char *a = p, *z = e;
    while (a < z && *a == ' ') a++;
    while (z > a && z[-1] == ' ') z--;
    fprintf(o, "<%s>", tag);
    inline_md(o, a, (size_t)(z - a));
    fprintf(o, "</%s>", tag);
    p = e + 1;
  }
  fputs("</tr>\n", o);
}

static const char SCRIPT[] =
    "<script>\n"
    "function cellValue(tr, c) { var t = tr.children[c] ? tr.children[c].textContent.trim() : '';\n"
    "  var v = parseFloat(t); return isNaN(v) || !/^[-+]?[0-9.]/.test(t) ? t : v; }\n"
    "function sortTable(table, c, desc) {\n"
    "  var body = table.tBodies[0], rows = Array.prototype.slice.call(body.rows);\n"
    "  rows.sort(function (a, b) { var x = cellValue(a, c), y = cellValue(b, c);\n"
    "    var r = (typeof x === 'number' && typeof y === 'number') ? x - y\n"
    "          : (typeof x === 'number') ? -1 : (typeof y === 'number') ? 1 : String(x).localeCompare(String(y));\n"
    "    return desc ? -r : r; });\n"
    "  rows.forEach(function (r) { body.appendChild(r); });\n"
    "  table.setAttribute('data-sorted', c + (desc ? ':desc' : ':asc'));\n"
    "}\n"
    "document.querySelectorAll('table.sortable').forEach(function (table) {\n"
    "  var head = table.tHead ? table.tHead.rows[0] : null; if (!head) return;\n"
    "  Array.prototype.forEach.call(head.cells, function (th, c) {\n"
    "    th.title = 'click to sort'; th.style.cursor = 'pointer';\n"
    "    th.addEventListener('click', function () {\n"
    "      sortTable(table, c, table.getAttribute('data-sorted') === c + ':asc'); }); });\n"
    "  table.setAttribute('data-sortable', 'ready');\n"
    "});\n"
    "var m = /#sort=([A-Za-z0-9_-]+):([0-9]+)(:desc)?/.exec(location.hash);\n"
    "if (m && document.getElementById(m[1])) sortTable(document.getElementById(m[1]), +m[2], !!m[3]);\n"
    "</script>\n";

static const char STYLE[] =
    "<style>body{font-family:sans-serif;max-width:1400px;margin:1em auto;padding:0 1em;line-height:1.4}"
    "table{border-collapse:collapse;margin:0.5em 0;font-size:0.9em}td,th{border:1px solid #ccc;padding:2px 6px;"
    "text-align:right}th{background:#eee}td:first-child,th:first-child{text-align:left}"
    "figure{margin:1em 0}img{max-width:100%}code{background:#f4f4f4}</style>\n";

/* the whole summary.csv, angles in degrees */
static void full_summary(FILE *o, const char *dir) {
  char path[800];
  snprintf(path, sizeof path, "%s/summary.csv", dir);
  char *text;
  size_t len;
  csError err;
  if (cs_file_read(path, CS_LIMIT_TABLE, "summary.csv", &text, &len, &err) != CS_OK) return;
  char *save, *line = strtok_r(text, "\n", &save);
  char *head[256], *fld[256];
  int rad[256], nh = line ? cs_csv_split(line, head, 256) : 0;
  fputs("<h2>The whole summary</h2>\n<p>Every column of summary.csv (SI units there; angles here in degrees). "
        "Click a column's header to sort by it.</p>\n<table class=\"sortable\" id=\"summary\"><thead><tr>", o);
  for (int c = 0; c < nh; c++) {
    int mi = cs_metric_find(head[c]);
    const csParamInfo *p = mi < 0 ? cs_param_find(head[c]) : NULL;
    const char *u = mi >= 0 ? cs_metric_info(mi)->unit : p ? p->unit : "";
    rad[c] = strcmp(u, "rad") == 0;
    fputs("<th>", o);
    esc(o, head[c], strlen(head[c]));
    if (u[0] && strcmp(u, "-") != 0) fprintf(o, " [%s]", rad[c] ? "deg" : u);
    fputs("</th>", o);
  }
  fputs("</tr></thead><tbody>\n", o);
  while ((line = strtok_r(NULL, "\n", &save))) {
    int n = cs_csv_split(line, fld, 256);
    fputs("<tr>", o);
    for (int c = 0; c < nh; c++) {
      const char *v = c < n ? fld[c] : "";
      char *e;
      double x = strtod(v, &e);
      fputs("<td>", o);
      if (rad[c] && e != v && !*e) fprintf(o, "%.6g", x * 180.0 / CS_PI);
      else esc(o, v, strlen(v));
      fputs("</td>", o);
    }
    fputs("</tr>\n", o);
  }
  fputs("</tbody></table>\n", o);
  free(text);
}

/* where the markdown being converted is: inside a table (and its row), a
 * paragraph, a list, a code block; the tables so far */
typedef struct { int in_table, in_para, in_list, in_code, ntable, row; } md_state;

/* one line of report.md as HTML, closing and opening blocks as it needs */
static void html_line(FILE *o, const char *dir, char *line, md_state *st) {
  int is_table = line[0] == '|', is_item = strncmp(line, "- ", 2) == 0;
  if (st->in_code) {
    if (strncmp(line, "```", 3) == 0) fputs("</pre>\n", o), st->in_code = 0;
    else esc(o, line, strlen(line)), fputc('\n', o);
    return;
  }
  if (st->in_table && !is_table) fputs("</tbody></table>\n", o), st->in_table = 0;
  if (st->in_list && !is_item) fputs("</ul>\n", o), st->in_list = 0;
  if (st->in_para && (!line[0] || is_table || is_item || line[0] == '#' || line[0] == '!'))
    fputs("</p>\n", o), st->in_para = 0;
  if (strncmp(line, "```", 3) == 0) {
    fputs("<pre>", o);
    st->in_code = 1;
  } else if (line[0] == '#') {
    int h = 0;
    while (line[h] == '#') h++;
    fprintf(o, "<h%d>", h > 6 ? 6 : h);
    inline_md(o, line + h + (line[h] == ' '), strlen(line + h));
    fprintf(o, "</h%d>\n", h > 6 ? 6 : h);
  } else if (is_table) {
    if (!st->in_table) {
      fprintf(o, "<table class=\"sortable\" id=\"table%d\"><thead>", st->ntable++);
      table_row(o, line, "th");
      fputs("</thead><tbody>\n", o);
      st->in_table = 1;
      st->row = 0;
    } else if (st->row++ == 0 && strspn(line, "|-: ") == strlen(line)) {
      /* the alignment st->row */
    } else {
      table_row(o, line, "td");
    }
  } else if (strncmp(line, "![", 2) == 0) {
    char *close = strstr(line, "](");
    char *end = close ? strchr(close, ')') : NULL;
    if (close && end) {
      *close = *end = '\0';
      if (!put_image(o, dir, close + 2, line + 2)) {
        fputs("<p>(figure missing: ", o);
        esc(o, close + 2, strlen(close + 2));
        fputs(")</p>\n", o);
      }
    }
  } else if (is_item) {
    if (!st->in_list) fputs("<ul>\n", o), st->in_list = 1;
    fputs("<li>", o);
    inline_md(o, line + 2, strlen(line + 2));
    fputs("</li>\n", o);
  } else if (line[0]) {
    if (!st->in_para) fputs("<p>", o), st->in_para = 1;
    else fputc(' ', o);
    inline_md(o, line, strlen(line));
  }
}

csStatus cs_report_html_write(const char *dir, csError *err) {
  char path[1100];
  snprintf(path, sizeof path, "%s/report.md", dir);
  char *md;
  size_t len;
  csStatus s = cs_file_read(path, CS_LIMIT_TABLE, "report.md", &md, &len, err);
  if (s != CS_OK) return s;
  csOut out;
  snprintf(path, sizeof path, "%s/report.html", dir);
  if ((s = cs_out_open(&out, path, err)) != CS_OK) {
    free(md);
    return s;
  }
  FILE *o = out.f;
  fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>", o);
  const char *nl = strchr(md, '\n');
  esc(o, md[0] == '#' ? md + 2 : "cranesim report", md[0] == '#' && nl ? (size_t)(nl - md - 2) : 15);
  fputs("</title>\n", o);
  fputs(STYLE, o);
  fputs("</head><body>\n", o);
  md_state mst = {0};
  for (char *p = md; *p;) {
    char *e = strchr(p, '\n');
    size_t n = e ? (size_t)(e - p) : strlen(p);
    char line[20000];
    snprintf(line, sizeof line, "%.*s", (int)(n < sizeof line ? n : sizeof line - 1), p);
    p = e ? e + 1 : p + n;
    html_line(o, dir, line, &mst);
  }
  if (mst.in_table) fputs("</tbody></table>\n", o);
  if (mst.in_list) fputs("</ul>\n", o);
  if (mst.in_para) fputs("</p>\n", o);
  if (mst.in_code) fputs("</pre>\n", o);
  free(md);
  full_summary(o, dir);
  fputs(SCRIPT, o);
  fputs("</body></html>\n", o);
  return cs_out_commit(&out, err);
}
