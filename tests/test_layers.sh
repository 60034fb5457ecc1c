#!/usr/bin/env bash
# test_layers.sh - the layers stay layers (scripts/check_layers.sh):
#   - the tree as it is passes;
#   - copies with one violation each fail, naming it: a lower layer that
#     includes a higher one's header, a public header that includes a
#     private one, a header name used twice, a folder that is no layer, a
#     loose source file;
#   - every public header compiles alone from include/cranesim, and
#     tests/test_api.c uses nothing else of the project.
set -u
top=$(cd "$(dirname "$0")/.." && pwd)
check=$top/scripts/check_layers.sh
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0
ok()  { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL test_layers: $*" >&2; }

out=$("$check" "$top" 2>&1) && ok || bad "the tree breaks its layers: $out"

# copy NAME: a fresh copy of the Makefile, src and include in $tmp/NAME
copy() { rm -rf "$tmp/$1"; mkdir -p "$tmp/$1"; cp -r "$top/Makefile" "$top/src" "$top/include" "$tmp/$1/"; }
# broken NAME PATTERN: the copy fails, with PATTERN in what it says
broken() {
  local out rc
  out=$("$check" "$tmp/$1" 2>&1); rc=$?
  if [ "$rc" -ne 1 ]; then bad "$1: exit $rc, not 1 ($out)"; return; fi
  echo "$out" | grep -q -- "$2" && ok || bad "$1: '$2' not in: $out"
}
copy up;      echo '#include "cs_optim.h"' >> "$tmp/up/src/engine/model.c"
broken up     'src/engine/model.c: layer engine includes "cs_optim.h" of the higher layer fit'
copy up2;     echo '#include "cs_fit.h"' >> "$tmp/up2/src/numerics/sim.c"
broken up2    'src/numerics/sim.c: layer numerics includes "cs_fit.h" of the higher layer fit'
copy api;     echo '#include "cs_kin.h"' >> "$tmp/api/include/cranesim/cs_sim.h"
broken api    'include/cranesim/cs_sim.h: a public header includes the private "cs_kin.h"'
copy apiup;   echo '#include "cs_study.h"' >> "$tmp/apiup/include/cranesim/cs_results.h"
broken apiup  'include/cranesim/cs_results.h: layer io includes "cs_study.h" of the higher layer study'
copy twice;   cp "$tmp/twice/src/engine/cs_kin.h" "$tmp/twice/src/fit/cs_kin.h"
broken twice  'a second header named cs_kin.h'
copy folder;  mkdir "$tmp/folder/src/misc"; touch "$tmp/folder/src/misc/x.c"
broken folder 'src/misc: a folder that is not a layer'
copy loose;   touch "$tmp/loose/src/loose.c"
broken loose  'src/loose.c: outside every layer'
copy none;    echo '#include "cs_nowhere.h"' >> "$tmp/none/src/io/csv.c"
broken none   'includes "cs_nowhere.h", which is no header'
copy tag;     printf '/* cs_extra.h - no .c of its name, no layer word */\n' > "$tmp/tag/include/cranesim/cs_extra.h"
broken tag    'include/cranesim/cs_extra.h: no layer'

# the public API compiles from include/cranesim alone
n=0
for h in "$top"/include/cranesim/*.h; do
  n=$((n + 1))
  if printf '#include "%s"\n' "$(basename "$h")" |
     ${CC:-cc} -std=c11 -D_POSIX_C_SOURCE=200809L -Wall -Wextra -Werror -fsyntax-only -I"$top/include/cranesim" -x c - 2> "$tmp/cc.err"; then
    ok
  else
    bad "$(basename "$h") does not compile alone: $(head -n 3 "$tmp/cc.err")"
  fi
done
[ "$n" -gt 10 ] && ok || bad "only $n public headers in include/cranesim"
# and the umbrella header holds every one of them
for h in "$top"/include/cranesim/cs_*.h; do
  grep -q "#include \"$(basename "$h")\"" "$top/include/cranesim/cranesim.h" && ok ||
    bad "include/cranesim/cranesim.h does not include $(basename "$h")"
done

# tests/test_api.c embeds cranesim through the public API alone
inc=$(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$top/tests/test_api.c" | sort | tr '\n' ' ')
[ "$inc" = "check.h cranesim.h " ] && ok || bad "tests/test_api.c includes $inc(only cranesim.h and check.h)"

echo "test_layers: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
