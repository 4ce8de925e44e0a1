#!/usr/bin/env bash
# Mutation check: plant each small plausible bug of scripts/mutants.txt, one
# at a time, in a scratch copy of the tree, rebuild, run the tests named for
# it, and report whether they catch it. Not part of ctest (minutes per
# mutant on two cores).
#
#   bash scripts/mutants.sh [--head] [--only REGEX] [--list FILE] [--check]
#
#   --head        copy the committed tree (git archive HEAD) instead of the
#                 working tree (for when the working tree is mid-edit)
#   --only REGEX  run only the mutants whose description matches REGEX
#   --list FILE   another mutant list (default scripts/mutants.txt)
#   --check       only check that every search text is found exactly once
#
# Each mutant is located by CONTENT, not by path: its search text must occur
# exactly once in the files under src/ (*.c *.h *.glsl *.frag *.vert); zero
# or several matches is an error of the list (reported, and the script
# fails), so the list follows files that move. The scratch copy and its
# build directory live in $MUTANTS_DIR (default /tmp/dmgl-mutants-$USER) and
# are reused between runs (incremental builds). Exit status: 0 when every
# mutant was caught, 1 when one survived or the list needs updating.
set -u
ROOT=$(cd "$(dirname "$0")/.." && pwd)
LIST="$ROOT/scripts/mutants.txt"
ONLY=""
HEAD=0
CHECK=0
while [ $# -gt 0 ]; do
    case "$1" in
    --head) HEAD=1 ;;
    --only) ONLY="$2"; shift ;;
    --list) LIST="$2"; shift ;;
    --check) CHECK=1 ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "mutants.sh: unknown argument $1" >&2; exit 2 ;;
    esac
    shift
done
WORK=${MUTANTS_DIR:-/tmp/dmgl-mutants-${USER:-$(id -u)}}
TREE="$WORK/tree"
BUILD="$WORK/build"
[ "$HEAD" = 1 ] && TREE="$WORK/tree-head" && BUILD="$WORK/build-head" # HEAD's file times differ
LOG="$WORK/log"
JOBS=${MUTANTS_JOBS:-2}
mkdir -p "$TREE" "$BUILD" "$LOG"

# 1. The scratch copy (build directories, .git and outputs left out). A
#    --check run only reads: it looks in the tree itself (or a HEAD export
#    of its own), never in the scratch copy a running check may be using.
copy_tree() { # destination
    rm -rf "$1" && mkdir -p "$1"
    if [ "$HEAD" = 1 ]; then
        git -C "$ROOT" archive HEAD | tar -x -C "$1"
    else
        # keeps the files' times, so the build stays incremental
        tar -C "$ROOT" --exclude='./build*' --exclude='./.git' --exclude='./out' --exclude='./test-out' -cf - . |
            tar -C "$1" -xf -
    fi
}
if [ "$CHECK" = 1 ]; then
    if [ "$HEAD" = 1 ]; then
        TREE="$WORK/check-tree"
        copy_tree "$TREE"
    else
        TREE="$ROOT"
    fi
else
    copy_tree "$TREE"
fi

# The list parser and the content-located edits.
HELPER="$WORK/mutants_helper.py"
cat > "$HELPER" <<'PY'
import os, re, sys

def parse(path):
    muts, cur = [], {}
    for raw in open(path, encoding="utf-8"):
        line = raw.rstrip("\n")
        if line.startswith("#"):
            continue
        if not line.strip():
            if cur:
                muts.append(cur)
            cur = {}
            continue
        key, _, val = line.partition(":")
        val = val[1:] if val.startswith(" ") else val
        cur[key.strip()] = val.replace("\\n", "\n")
    if cur:
        muts.append(cur)
    for i, m in enumerate(muts):
        for k in ("what", "find", "replace", "tests"):
            if k not in m:
                sys.exit("mutant %d (%s): no '%s:' line" % (i + 1, m.get("what", "?"), k))
    return muts

EXTS = (".c", ".h", ".glsl", ".frag", ".vert")

def locate(tree, text):
    hits = []
    for d, _, files in os.walk(os.path.join(tree, "src")):
        for f in sorted(files):
            if f.endswith(EXTS):
                p = os.path.join(d, f)
                n = open(p, encoding="utf-8", errors="replace").read().count(text)
                if n:
                    hits.append((os.path.relpath(p, tree), n))
    return hits

cmd, lst = sys.argv[1], sys.argv[2]
muts = parse(lst)
if cmd == "count":
    print(len(muts))
elif cmd == "field":
    print(muts[int(sys.argv[3])][sys.argv[4]])
elif cmd == "locate":
    # prints the one file holding the search text, or an error line
    m, tree = muts[int(sys.argv[3])], sys.argv[4]
    hits = locate(tree, m["find"])
    total = sum(n for _, n in hits)
    if total == 1:
        print(hits[0][0])
    else:
        print("ERROR: %d matches%s" % (total, (" in " + ", ".join("%s (%d)" % h for h in hits)) if hits else ""))
elif cmd == "apply":
    m, path = muts[int(sys.argv[3])], sys.argv[4]
    s = open(path, encoding="utf-8").read()
    assert s.count(m["find"]) == 1
    open(path, "w", encoding="utf-8").write(s.replace(m["find"], m["replace"]))
PY

# a copy of the list: editing it while a run goes on changes nothing
SOURCE_LIST="$LIST"
if [ "$CHECK" = 0 ]; then
    cp "$LIST" "$WORK/list.txt" || exit 1
    LIST="$WORK/list.txt"
fi
COUNT=$(python3 "$HELPER" count "$LIST") || exit 1
echo "mutants.sh: $COUNT mutants in $SOURCE_LIST, tree $TREE ($([ $HEAD = 1 ] && echo HEAD || echo working tree))"

# 2. Locate every mutant first: a stale list fails before any build.
list_errors=0
declare -a FILES
for ((i = 0; i < COUNT; i++)); do
    what=$(python3 "$HELPER" field "$LIST" $i what)
    if [ -n "$ONLY" ] && ! echo "$what" | grep -Eq "$ONLY"; then FILES[$i]=""; continue; fi
    f=$(python3 "$HELPER" locate "$LIST" $i "$TREE")
    if [ "${f#ERROR}" != "$f" ]; then
        echo "LIST ERROR  #$((i + 1)) $what: search text $f (update scripts/mutants.txt)"
        list_errors=$((list_errors + 1))
        FILES[$i]=""
    else
        FILES[$i]="$f"
    fi
done

if [ "$CHECK" = 1 ]; then
    echo "mutants.sh: $list_errors list errors"
    [ "$list_errors" = 0 ]
    exit
fi

# 3. Build once and check that the named tests pass on the real code.
echo "mutants.sh: building the unmutated tree in $BUILD"
if [ ! -f "$BUILD/build.ninja" ]; then
    cmake -S "$TREE" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > "$LOG/configure.txt" 2>&1 ||
        { echo "mutants.sh: configure failed, see $LOG/configure.txt"; exit 1; }
fi
all_tests=""
for ((i = 0; i < COUNT; i++)); do
    [ -n "${FILES[$i]}" ] || continue
    t=$(python3 "$HELPER" field "$LIST" $i tests)
    all_tests="${all_tests:+$all_tests|}$t"
done
# the executables of the named tests only (names without the .esN suffix)
test_targets() { ctest --test-dir "$BUILD" -N -R "$1" | sed -n 's/^ *Test *#[0-9]*: *\([^ ]*\).*/\1/p' | sed 's/\.es[123]$//' | sort -u; }
base_targets=$(test_targets "${all_tests:-^$}")
cmake --build "$BUILD" -j"$JOBS" --target $base_targets > "$LOG/build-base.txt" 2>&1 ||
    { echo "mutants.sh: the unmutated tree does not build, see $LOG/build-base.txt"; tail -20 "$LOG/build-base.txt"; exit 1; }
if [ -n "$all_tests" ]; then
    if ! ctest --test-dir "$BUILD" -R "$all_tests" -j"$JOBS" --timeout 300 > "$LOG/baseline.txt" 2>&1; then
        echo "mutants.sh: the named tests fail on the unmutated tree, see $LOG/baseline.txt"
        grep -E "Failed|\*\*\*" "$LOG/baseline.txt" | head -20
        exit 1
    fi
    echo "mutants.sh: baseline passes ($(grep -c "Passed" "$LOG/baseline.txt") tests)"
fi

# 4. One mutant at a time.
caught=0
survived=0
for ((i = 0; i < COUNT; i++)); do
    f="${FILES[$i]}"
    [ -n "$f" ] || continue
    what=$(python3 "$HELPER" field "$LIST" $i what)
    tests=$(python3 "$HELPER" field "$LIST" $i tests)
    cp "$TREE/$f" "$WORK/original"
    python3 "$HELPER" apply "$LIST" $i "$TREE/$f"
    targets=$(test_targets "$tests")
    t0=$(date +%s)
    if [ -z "$targets" ]; then
        result="LIST ERROR (no test matches '$tests')"
        list_errors=$((list_errors + 1))
    elif ! cmake --build "$BUILD" -j"$JOBS" --target $targets > "$LOG/build-$((i + 1)).txt" 2>&1; then
        result="LIST ERROR (does not build, see $LOG/build-$((i + 1)).txt)"
        list_errors=$((list_errors + 1))
    elif ctest --test-dir "$BUILD" -R "$tests" -j"$JOBS" --timeout 300 > "$LOG/test-$((i + 1)).txt" 2>&1; then
        result="SURVIVED"
        survived=$((survived + 1))
    else
        failed=$(grep -E "^\s*[0-9]+ - " "$LOG/test-$((i + 1)).txt" | sed 's/^[[:space:]]*[0-9]* - //; s/ (.*//' | tr '\n' ' ')
        result="caught by $failed"
        caught=$((caught + 1))
    fi
    cp "$WORK/original" "$TREE/$f"
    printf '#%-2d %s [%s, %ds]\n    %s\n' $((i + 1)) "$what" "$f" $(($(date +%s) - t0)) "$result"
done

echo "mutants: $caught caught, $survived survived${list_errors:+, $list_errors list errors}"
[ "$survived" = 0 ] && [ "$list_errors" = 0 ]
