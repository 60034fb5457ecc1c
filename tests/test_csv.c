/* test_csv.c - the CSV reader on data as people have them (byte-order
 * mark, comments, CRLF, blanks, quoted names, missing cells) and on data
 * it must refuse, each with its line and column. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "cs_csv.h"

static csStatus parse(const char *text, int allow_missing, int header_optional, csTable *t, csError *err) {
  csCsvOptions o = {header_optional, allow_missing, 0, 1, "the data file"};
  return cs_csv_parse(text, strlen(text), "x.csv", &o, t, err);
}

/* a bad text: refused with this line and a message containing want */
static void refused(const char *text, int allow_missing, int line, const char *want) {
  csTable t;
  csError err;
  cs_error_clear(&err);
  csStatus s = parse(text, allow_missing, 0, &t, &err);
  char msg[1200];
  cs_error_format(&err, msg, sizeof msg);
  CHECK(s == CS_ERR_PARSE && err.line == line && strstr(msg, want) && strstr(msg, "x.csv"),
        "refused at line %d with '%s': got %s (line %d)", line, want, msg, err.line);
  NOTE("%s", msg);
}

int main(void) {
  csTable t;
  csError err;

  /* as people have them */
  const char *text = "\xEF\xBB\xBF# a rig record\r\n# written by hand\r\n\r\n\"t\", v ,F,extra\r\n"
                     "0, 1e-3, 1.5, 9\r\n0.001,2e-3,1.25,9\r\n# a comment between rows\r\n0.003,,1.0,9\r\n"
                     "0.004,nan,0.5,9\r\n";
  CHECK(parse(text, 1, 0, &t, &err) == CS_OK, "a real-world file: %s", err.msg);
  CHECK(t.ncols == 4 && t.nrows == 4 && strcmp(t.name[0], "t") == 0 && strcmp(t.name[1], "v") == 0 &&
        cs_table_col(&t, "F") == 2 && cs_table_col(&t, "extra") == 3 && cs_table_col(&t, "x") == -1,
        "columns by name: %d x %d", t.nrows, t.ncols);
  CHECK(cs_table_at(&t, 1, 0) == 0.001 && cs_table_at(&t, 1, 2) == 1.25 && t.line[1] == 6 && t.line[2] == 8,
        "values and their lines (%d, %d)", t.line[1], t.line[2]);
  CHECK(isnan(cs_table_at(&t, 2, 1)) && isnan(cs_table_at(&t, 3, 1)) && t.missing[1] == 2 && t.missing[2] == 0,
        "empty and nan cells are missing, counted per column (%d)", t.missing[1]);
  cs_table_free(&t);

  /* a table without a header (drive tables) */
  csCsvOptions o = {1, 0, 2, 2, "the drive table"};
  CHECK(cs_csv_parse("0, 0\n1, 2\n", 9, "tab.csv", &o, &t, &err) == CS_OK && t.nrows == 2 && t.name[0][0] == '\0',
        "no header: all rows are data");
  cs_table_free(&t);
  CHECK(cs_csv_parse("t,q\n0,1\n", 8, "tab.csv", &o, &t, &err) == CS_ERR_PARSE && strstr(err.msg, "at least 2"),
        "too few rows: %s", err.msg);

  /* refused, each with its line and column */
  refused("t,v\n0,1\n1,\n", 0, 3, "column 2 (v): '' is not a number");
  refused("t,v\n0,1\n1,nan\n", 0, 3, "'nan' is not a number");
  refused("t,v\n0,1\n1,2,\n", 1, 3, "3 fields, the header 2");
  refused("t,v\n0,1,\n", 1, 2, "3 fields");
  refused("t,v\n0,-1e308-1\n", 1, 2, "column 2 (v): '-1e308-1' is not a finite number");
  refused("t,v\n0,1e999\n", 1, 2, "'1e999' is not a finite number");
  refused("t,v\n0,inf\n", 1, 2, "'inf' is not a finite number");
  refused("t,v\n0, 1 2\n", 1, 2, "'1 2' is not a finite number");
  refused("t,t\n0,1\n", 1, 1, "column 't' appears twice");
  refused("t,,v\n0,1,2\n", 1, 1, "empty column name");
  refused("t,v\n0,1\n1\n", 1, 3, "1 field, the header 2");
  csCsvOptions one = {0, 0, 0, 1, "the data file"};
  CHECK(cs_csv_parse("t,v\n0\0,1\n", 9, "z.csv", &one, &t, &err) == CS_ERR_PARSE && strstr(err.msg, "NUL"),
        "a NUL byte: %s", err.msg);
  return check_done("test_csv");
}
