#!/bin/sh
# test_glsl_validate: every program the library builds on ES 2 and ES 3,
# composed as the library composes it (DMGL_SHADER_DUMP), compiled by
# glslangValidator as GLSL ES 1.00 and 3.00, so a WebGL 1 violation (a
# non-constant loop bound, texture() in 1.00, an int/float mix, a line
# continuation) fails here before any browser runs.
#   ES 3.00: every source. ES 1.00: vertex, and fragment with mediump and
#   highp, with and without derivatives, for every program built on an ES 2
#   context (one built only on ES 3, e.g. with 3D textures, never meets a
#   1.00 compiler).
# usage: test_glsl_validate.sh GLSL_PROGRAMS GALLERY SCENE...
set -u
programs=$1
gallery=$2
shift 2
if ! command -v glslangValidator >/dev/null 2>&1; then
    echo "FAIL: glslangValidator not found: install glslang-tools (apt-get install glslang-tools, or scripts/deps.sh)"
    exit 1
fi
dump=$(mktemp -d "${TMPDIR:-/tmp}/dmgl-glsl.XXXXXX")
trap 'rm -rf "$dump"' EXIT
status=0
for p in es2 es3; do
    DMGL_SHADER_DUMP=$dump "$programs" --profile $p || { echo "FAIL: $programs --profile $p"; status=1; }
done
# The other programs: the gallery scenes that build them (effects, fluids,
# volumes), one small frame each.
scenes=""
for s in "$@"; do scenes="$scenes --scene $s"; done
# shellcheck disable=SC2086
DMGL_SHADER_DUMP=$dump DMGL_LOG=off "$gallery" --out "$dump/gallery" --profile es2 --profile es3 --size 32x24 \
    --frames 1 --no-video $scenes >"$dump/gallery.log" 2>&1 || { cat "$dump/gallery.log"; echo "FAIL: gallery"; status=1; }

# Every kind of program must be there, or the coverage silently shrank.
for name in lit_shader textured_quad planar_shadow shadow_map_depth envmap_background billboard_shader \
            fluid2d_ fluid3d_ volume_ray_march; do
    if ! ls "$dump" | grep -q "^$name"; then
        echo "FAIL: no $name program was built (coverage)"
        status=1
    fi
done
# Once per text: the same source built on both contexts differs only in the
# name's on_es2 / on_es3 (the hash is of the text).
ls "$dump" | grep -E '\.(vert|frag)$' | grep -E '\.es300\.|\.es100[a-z_]*\.on_es2\.' |
    awk -F. '!seen[$2 "." $4 "." $5]++' >"$dump/list"
total=$(wc -l <"$dump/list")
[ "$total" -gt 0 ] || { echo "FAIL: nothing dumped"; exit 1; }
# GLSL ES 1.00 as WebGL 1 enforces it: the Appendix A limits (loops of the
# form "for (int i = c; i < constant; i += constant)", constant or
# loop-index array indexing) are off in glslang's default resources.
glslangValidator -c | sed -E 's/^(nonInductiveForLoops|whileLoops|doWhileLoops|generalUniformIndexing|generalAttributeMatrixVectorIndexing|generalVaryingIndexing|generalSamplerIndexing|generalVariableIndexing|generalConstantMatrixVectorIndexing) 1/\1 0/' >"$dump/es100.conf"
# glslang reads Appendix A's loop grammar literally (loop_index++ only);
# WebGL (ANGLE's ValidateLimitations) also takes ++loop_index, which the
# shaders use: rewrite "; ++i)" to "; i++)" in the 1.00 copies (the same loop).
for f in $(grep '\.es100' "$dump/list"); do
    sed -i -E 's/; *(\+\+|--)([A-Za-z_][A-Za-z0-9_]*) *\)/; \2\1)/g' "$dump/$f"
done
# Two validators at a time (the CI machine has 2 cores); the stage comes from
# the extension, the language from the #version line.
failed=$(cd "$dump" && xargs -P 2 -I{} sh -c 'case "{}" in *.es100*) c=es100.conf ;; *) c= ;; esac
    glslangValidator "{}" $c >"{}.log" 2>&1 || echo "{}"' <list)
nfail=0
shown=""
for f in $failed; do
    nfail=$((nfail + 1))
    prog=${f%%.*}
    case " $shown " in *" $prog "*) continue ;; esac # the first failure of each program
    shown="$shown $prog"
    echo "FAIL: $f does not compile ($(echo "$failed" | grep -c "^$prog\.") sources of $prog fail):"
    grep -E 'ERROR' "$dump/$f.log" | head -3
done
echo "$total sources compiled by glslangValidator, $nfail failed"
[ $nfail -eq 0 ] || status=1
exit $status
