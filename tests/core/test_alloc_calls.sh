#!/bin/sh
# Every allocation in src/ goes through dgi_malloc/dgi_calloc/dgi_realloc/
# dgi_free (the dg_set_allocator hook). Fails when a C file under src/ calls
# malloc, calloc, realloc, free, strdup or strndup itself, outside the
# allow-list below (each entry: file, how many lines with such calls, why). Comments
# and string literals are skipped. First it checks itself on a sample that
# holds one call of each kind and the lookalikes that must pass.
# usage: test_alloc_calls.sh SRC_DIR
src=${1:?usage: test_alloc_calls.sh SRC_DIR}

# file                lines  why
allow='
core/hooks.c           4     the hook itself: malloc/calloc/realloc/free when no allocator is set
core/gl_count.c        1     a per-thread GL call counter block kept until the process exits (never freed, so it must not come from an allocator the application may change or remove)
'

# Prints "line: text" for each plain allocation call in the C file $1.
calls() {
    awk '
    {
        line = $0; out = ""
        while (length(line) > 0) {
            if (in_comment) {
                i = index(line, "*/")
                if (i == 0) { line = ""; break }
                line = substr(line, i + 2); in_comment = 0; continue
            }
            c = substr(line, 1, 1); d = substr(line, 1, 2)
            if (d == "/*") { in_comment = 1; line = substr(line, 3); continue }
            if (d == "//") break
            if (c == "\"" || c == "\047") { # skip a string or character literal
                q = c; j = 2
                while (j <= length(line) && substr(line, j, 1) != q) j += (substr(line, j, 1) == "\\") ? 2 : 1
                out = out q q; line = substr(line, j + 1); continue
            }
            out = out c; line = substr(line, 2)
        }
        if (out ~ /(^|[^A-Za-z0-9_.>])(malloc|calloc|realloc|free|strdup|strndup)[ \t]*\(/) print FNR ": " $0
    }' "$1"
}

# Self-check: the sample has four plain calls; the rest must not count.
sample=${TMPDIR:-/tmp}/dmgl_alloc_calls_$$.c
cat > "$sample" <<'SAMPLE'
void *a = malloc(4);
p = realloc(p, 8); free(p);
char *s = strdup("x");
void *b = dgi_malloc(4); dgi_free(b); /* free(b) in a comment */
alloc->free(p, user); a.free(p, user);
// calloc(1, 2) in a line comment
const char *t = "malloc(3) in a string";
/* a block comment
   over lines: calloc(1, 1)
*/ int freely(int x);
SAMPLE
found=$(calls "$sample" | wc -l)
rm -f "$sample"
if [ "$found" -ne 3 ]; then
    echo "self-check: found $found lines with plain allocation calls in the sample, expected 3"
    exit 1
fi

status=0
for f in $(cd "$src" && find . -name '*.c' -o -name '*.h' | sed 's|^\./||' | sort); do
    n=$(calls "$src/$f" | wc -l)
    [ "$n" -eq 0 ] && continue
    allowed=$(printf '%s\n' "$allow" | awk -v f="$f" '$1 == f { print $2 }')
    if [ -n "$allowed" ] && [ "$n" -le "$allowed" ]; then
        echo "allowed: src/$f ($n of $allowed)"
        continue
    fi
    echo "src/$f: $n line(s) with plain allocation calls (use dgi_malloc/dgi_calloc/dgi_realloc/dgi_free, src/core/internal.h):"
    calls "$src/$f"
    status=1
done
[ $status -eq 0 ] && echo "no plain allocation calls in $src outside the allow-list"
exit $status
