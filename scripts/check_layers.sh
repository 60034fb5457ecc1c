#!/usr/bin/env bash
# check_layers.sh [ROOT] - the layers stay layers.  Reads the layers, lowest
# first, from ROOT/Makefile's `LAYERS =` line (base engine numerics io study
# fit cli) and checks every #include "..." of ROOT/src/*/ and
# ROOT/include/cranesim/:
#   - a file includes no header of a higher layer than its own;
#   - a public header (include/cranesim/) includes only public headers, so
#     the API compiles from that folder alone;
#   - every header it names exists, and no two headers share a name;
#   - every folder of src/ is a layer, and src/ has no loose .c or .h.
# A file's layer is its folder.  A public header's layer is the folder of
# the .c with its name (cs_model.h: src/engine/model.c), or, for a header
# with no .c of its own, the word after "layer:" in its first comment.
# Prints each violation as FILE: MESSAGE and exits 1 when there is one.
set -u
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
layers=$(sed -n 's/^LAYERS *= *//p' "$root/Makefile")
[ -n "$layers" ] || { echo "check_layers.sh: no LAYERS = line in $root/Makefile" >&2; exit 2; }
declare -A rank where public
i=0
for l in $layers; do rank[$l]=$i; i=$((i + 1)); done
bad=0
fail() { echo "$1: $2"; bad=1; }

for d in "$root"/src/*/; do
  l=$(basename "$d")
  [ -n "${rank[$l]+x}" ] || fail "src/$l" "a folder that is not a layer (LAYERS in the Makefile)"
done
for f in "$root"/src/*.c "$root"/src/*.h; do
  [ -e "$f" ] && fail "src/$(basename "$f")" "outside every layer: move it into one of src/{${layers// /,}}"
done

# where each header lives, and its layer
for f in "$root"/src/*/*.h "$root"/include/cranesim/*.h; do
  [ -e "$f" ] || continue
  h=$(basename "$f")
  rel=${f#"$root"/}
  if [ -n "${where[$h]+x}" ]; then fail "$rel" "a second header named $h (also ${where[$h]})"; continue; fi
  where[$h]=$rel
done
layer_of() { # relative path -> its layer
  local rel=$1 h stem c
  case $rel in
    src/*) rel=${rel#src/}; echo "${rel%%/*}"; return;;
  esac
  h=$(basename "$rel"); stem=${h#cs_}; stem=${stem%.h}
  for c in "$root"/src/*/"$stem".c; do
    [ -e "$c" ] && { c=${c#"$root"/src/}; echo "${c%%/*}"; return; }
  done
  sed -n '1,/\*\//s/.*layer: *\([a-z]*\).*/\1/p' "$root/$rel" | head -n 1
}
for h in "${!where[@]}"; do
  case ${where[$h]} in include/*) public[$h]=1;; esac
done

for f in "$root"/src/*/*.c "$root"/src/*/*.h "$root"/include/cranesim/*.h; do
  [ -e "$f" ] || continue
  rel=${f#"$root"/}
  me=$(layer_of "$rel")
  if [ -z "$me" ] || [ -z "${rank[$me]+x}" ]; then
    fail "$rel" "no layer: a public header with no .c of its name says 'layer: NAME' in its first comment"
    continue
  fi
  while IFS= read -r inc; do
    [ -n "$inc" ] || continue
    if [ -z "${where[$inc]+x}" ]; then fail "$rel" "includes \"$inc\", which is no header of src/*/ or include/cranesim/"; continue; fi
    them=$(layer_of "${where[$inc]}")
    if [ -n "$them" ] && [ -n "${rank[$them]+x}" ] && [ "${rank[$them]}" -gt "${rank[$me]}" ]; then
      fail "$rel" "layer $me includes \"$inc\" of the higher layer $them"
    fi
    case $rel in
      include/*) [ -n "${public[$inc]+x}" ] || fail "$rel" "a public header includes the private \"$inc\" (${where[$inc]})";;
    esac
  done < <(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$f")
done
exit $bad
