#!/usr/bin/env bash
# GL call counting covers every GL call the library makes: src/ includes the
# GL headers only through core/gl.h (which remaps every GL name to its
# counting wrapper), every GL function src/ calls has a wrapper, every one
# it fetches with eglGetProcAddress is wrapped, and the generated wrappers
# match the generator.
set -uo pipefail
src="$1"
cd "$src" || exit 1
fail=0 total=0
check() {
  total=$((total+1))
  if eval "$2"; then echo "  ok   $1"; else echo "  FAIL $1"; fail=$((fail+1)); fi
}
gen=src/core/gl_count_gen.h
direct=$(grep -rlE '#include *<(GLES|GLES2|GLES3|EGL)/' src | grep -v '^src/core/gl.h$' || true)
check "GL headers only through core/gl.h (others: ${direct:-none})" '[ -z "$direct" ]'
missing=""
# calls in the code, comments left out (cc -fpreprocessed strips them without expanding anything)
code_calls() {
  for f in $(find src -name '*.c' -o -name '*.h'); do
    ${CC:-cc} -fpreprocessed -dD -E -P "$f" 2> /dev/null || cat "$f"
  done | grep -oE '\bgl[A-Z][A-Za-z0-9]*\s*\(' | sed 's/[ (]//g' | sort -u
}
for f in $(code_calls); do
  grep -q "DGI_GLC_F_$f,\$" "$gen" || missing="$missing $f"
done
check "every GL function called has a wrapper (missing:${missing:- none})" '[ -z "$missing" ]'
unwrapped=""
for f in $(grep -rhoE 'eglGetProcAddress\("gl[A-Za-z0-9]*"\)' src | sed 's/.*("//; s/")//' | sort -u); do
  grep -q "\"$f\"" tools/bench/gen_gl_count.py || unwrapped="$unwrapped $f"
done
check "every GL function fetched by eglGetProcAddress is wrapped (not:${unwrapped:- none})" '[ -z "$unwrapped" ]'
if [ -f /usr/include/GLES3/gl3.h ] && [ -f /usr/include/GLES/glext.h ] && command -v python3 > /dev/null; then
  tmp=$(mktemp -d)
  python3 tools/bench/gen_gl_count.py "$tmp" 2> /dev/null
  check "generated wrappers up to date (python3 tools/bench/gen_gl_count.py)" \
    'cmp -s "$tmp/gl_count_gen.h" src/core/gl_count_gen.h && cmp -s "$tmp/gl_count_gen.c" src/core/gl_count_gen.c'
  rm -rf "$tmp"
fi
echo "gl_count_coverage: $((total - fail)) passed, $fail failed"
[ "$fail" -eq 0 ]
