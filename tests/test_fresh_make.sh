#!/usr/bin/env bash
# test_fresh_make.sh - the README's first command on a machine without the
# -dev packages: a copy of the tree is built where pkg-config and dpkg-query
# find nothing until `apt-get install` has run (stand-ins on PATH that
# record the install and then pass to the real tools).  The first `make run`
# must install once, link and simulate; a second must neither install nor
# fail; `make clean` must install nothing.  The compiled objects of BUILD
# are copied with their times, so only sys.o, the links and one test
# program are made (a few seconds).
#   test_fresh_make.sh BUILD_DIR   (e.g. build/omp; its objects are reused)
set -u
top=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-build/omp}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0
ok()  { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL test_fresh_make: $*" >&2; }

# the tree as a fresh clone has it (tracked and new files), plus the objects
copy=$tmp/cranesim
mkdir -p "$copy"
(cd "$top" && git ls-files -co --exclude-standard -z 2>/dev/null | xargs -0 cp -p --parents -t "$copy" 2>/dev/null) ||
  (cd "$top" && tar cf - --exclude=./build --exclude=./results --exclude=./cranesim . | tar xf - -C "$copy")
[ -f "$copy/Makefile" ] && ok || bad "could not copy the tree"
sub=${build#build/}
mkdir -p "$copy/build/$sub"
cp -p "$top/$build"/libcranesim.a "$copy/build/$sub/" 2>/dev/null
for l in $(sed -n 's/^LAYERS *= *//p' "$top/Makefile"); do  # the objects, one folder a layer
  [ -d "$top/$build/$l" ] && cp -pr "$top/$build/$l" "$copy/build/$sub/"
done

# a bare machine: nothing is installed until apt-get install has run
fake=$tmp/bin; mkdir -p "$fake"
real_pc=$(command -v pkg-config); real_dq=$(command -v dpkg-query)
cat > "$fake/apt-get" <<EOS
#!/bin/sh
echo "apt-get \$*" >> "$tmp/apt.log"
case "\$1" in install) touch "$tmp/installed" ;; esac
exit 0
EOS
cat > "$fake/pkg-config" <<EOS
#!/bin/sh
[ -f "$tmp/installed" ] || { echo "Package \$* was not found in the pkg-config search path" >&2; exit 1; }
exec "$real_pc" "\$@"
EOS
cat > "$fake/dpkg-query" <<EOS
#!/bin/sh
[ -f "$tmp/installed" ] || { echo "dpkg-query: no packages found" >&2; exit 1; }
exec "$real_dq" "\$@"
EOS
chmod +x "$fake"/*
flags=""
case $sub in *serial*) flags="$flags OPENMP=0" ;; esac
case $sub in *-san*) flags="$flags SAN=1" ;; esac
mk() { PATH="$fake:$PATH" make -C "$copy" --no-print-directory $flags "$@"; }

# make clean on a bare machine installs nothing
mk clean -n > "$tmp/clean.log" 2>&1 && ok || bad "make clean -n failed: $(tail -3 "$tmp/clean.log")"
[ ! -f "$tmp/apt.log" ] && ok || bad "make clean called apt-get: $(cat "$tmp/apt.log")"

# the first make run: installs, links, simulates
if mk run > "$tmp/run1.log" 2>&1; then ok; else bad "the first make run failed: $(grep -m3 -E 'error|undefined' "$tmp/run1.log")"; fi
grep -q "installing:" "$tmp/run1.log" && ok || bad "the first make run did not install the packages"
[ "$(grep -c ' install ' "$tmp/apt.log" 2>/dev/null)" = 1 ] && ok || bad "apt-get install ran $(grep -c ' install ' "$tmp/apt.log" 2>/dev/null) times"
[ -s "$copy/results/default/metrics.csv" ] && ok || bad "the first make run wrote no results/default/metrics.csv"
# a second one: nothing installed again, the same result
if mk run > "$tmp/run2.log" 2>&1; then ok; else bad "the second make run failed: $(tail -3 "$tmp/run2.log")"; fi
[ "$(grep -c ' install ' "$tmp/apt.log")" = 1 ] && ok || bad "the second make run installed again"
# a test program links the same way (the first make test)
t=build/$sub/tests/test_linalg
if mk "$t" > "$tmp/test.log" 2>&1 && "$copy/$t" > /dev/null 2>&1; then ok; else
  bad "a test program did not build on the fresh machine: $(grep -m3 -E 'error|undefined' "$tmp/test.log")"; fi

# make install and make uninstall, as a packager runs them
root=$tmp/root
if mk install PREFIX=/usr/local DESTDIR="$root" > "$tmp/install.log" 2>&1; then ok; else bad "make install failed: $(tail -3 "$tmp/install.log")"; fi
inst=$root/usr/local
[ -x "$inst/bin/cranesim" ] && "$inst/bin/cranesim" --version | grep -q "^cranesim [0-9]" && ok || bad "no working $inst/bin/cranesim"
man=$inst/share/man/man1/cranesim.1
# the man page is the --help text: every command line of the usage is in it
if [ -s "$man" ]; then
  sed -e 's/\\f[BIR]//g' -e 's/\\-/-/g' "$man" > "$tmp/man.txt"
  miss=$("$inst/bin/cranesim" --help | grep -E '^  cranesim ' | awk '{print $2}' | while read -r c; do
    grep -qF -- "cranesim $c" "$tmp/man.txt" || echo "$c"; done)
  [ -z "$miss" ] && ok || bad "the man page lacks the commands: $miss"
  grep -q '^\.TH CRANESIM "1"' "$man" && ok || bad "the man page has no .TH CRANESIM 1 header"
else bad "make install wrote no man page $man"; fi
[ -f "$inst/share/cranesim/studies/fit_rig_chirp.ini" ] && [ -f "$inst/share/cranesim/studies/data/rig_chirp.csv" ] && ok ||
  bad "the shipped studies and data are not under share/cranesim"
"$inst/bin/cranesim" check "$inst/share/cranesim/studies/fit_rig_chirp.ini" > "$tmp/check.log" 2>&1 && ok ||
  bad "an installed study does not check: $(tail -2 "$tmp/check.log")"
if mk uninstall PREFIX=/usr/local DESTDIR="$root" > "$tmp/uninstall.log" 2>&1; then ok; else bad "make uninstall failed"; fi
left=$(find "$root" -type f | sed "s#^$root##")
[ -z "$left" ] && ok || bad "make uninstall left: $left"

echo "test_fresh_make: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
