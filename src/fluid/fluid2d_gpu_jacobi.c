/* fluid2d GPU engine: the generated part of its GLSL, the Jacobi pass that
 * runs F sweeps in one draw. The fixed GLSL is in src/fluid/shaders/
 * (f2_passes.glsl holds every other pass; f2_jacobi_head.glsl opens this
 * one). What stays generated must be: the pass unrolls the sweeps over the
 * diamond of cells within distance F, one named variable per cell and
 * sweep, and writes the wall tests as literals from integers. */
#include "fluid/fluid2d_gpu.h"

#include "dgi_shaders.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- pressure: F Jacobi sweeps in one pass ----------------------------------
 * A full-screen pass costs about as much as its arithmetic on llvmpipe (and
 * a pass per sweep is most of a step), so one fragment runs F sweeps: its
 * cell after F sweeps depends on the cells within Manhattan distance F,
 * fetched once; sweep s updates the cells within distance F - s in
 * registers. The arithmetic per cell is the single sweep's, in the same
 * order, so F fused sweeps give the same numbers as F passes (on float
 * storage; on half storage the intermediate sweeps keep full precision).
 * The divergence is recomputed from the velocities fetched anyway, so it
 * needs no texture and no pass. Walls and solids are ghosts holding the
 * updated cell's own value; non-fluid cells hold 0. */

typedef struct gen {
    char *s;
    size_t n, cap;
    bool failed;
} gen;

static void put(gen *g, const char *fmt, ...) {
    if (g->failed) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int k = vsnprintf(g->s ? g->s + g->n : NULL, g->s ? g->cap - g->n : 0, fmt, ap);
        va_end(ap);
        if (k < 0) {
            g->failed = true;
            return;
        }
        if (g->s && g->n + (size_t)k < g->cap) {
            g->n += (size_t)k;
            return;
        }
        size_t cap = g->cap ? g->cap * 2 : 4096;
        while (cap < g->n + (size_t)k + 1) cap *= 2;
        char *t = dgi_realloc(g->s, g->cap, cap);
        if (!t) {
            g->failed = true;
            return;
        }
        g->s = t;
        g->cap = cap;
    }
}

static int iabs_(int x) { return x < 0 ? -x : x; }

/* 0.5 - k as a GLSL literal, from integers only (a printf %f would follow
 * the application's locale, and a decimal comma breaks the shader). */
static void half_minus(int k, char out[16]) {
    if (k <= 0) snprintf(out, 16, "%d.5", -k);
    else snprintf(out, 16, "-%d.5", k - 1);
}

/* Names of offset (x, y): o = x + 8 (offsets stay within +-DGI_F2_MAX_FUSED). */
#define OX(x) ((x) + 8)

char *dgi_f2_jacobi_source(int fused) {
    if (fused < 1 || fused > DGI_F2_MAX_FUSED) return NULL;
    const int F = fused;
    gen g = {0};
    put(&g, "%s", dgi_shader_f2_jacobi_head_glsl);
    /* texels and kinds of the diamond of radius F */
    for (int y = -F; y <= F; ++y)
        for (int x = -F; x <= F; ++x) {
            if (iabs_(x) + iabs_(y) > F) continue;
            put(&g, "  vec4 T%d_%d = VPt(c + vec2(%d.0, %d.0));\n", OX(x), OX(y), x, y);
            /* kind (0 fluid, 1 ghost, 2 open) where the cell is updated, else only whether it is a ghost */
            put(&g, "  float k%d_%d = %s(c + vec2(%d.0, %d.0));\n", OX(x), OX(y),
                iabs_(x) + iabs_(y) < F ? "kind_at" : "ghost_at", x, y);
            put(&g, "  float q0_%d_%d = T%d_%d.z;\n", OX(x), OX(y), OX(x), OX(y));
        }
    /* divergence of the cells that are updated (distance <= F - 1) */
    for (int y = -(F - 1); y <= F - 1; ++y)
        for (int x = -(F - 1); x <= F - 1; ++x) {
            if (iabs_(x) + iabs_(y) > F - 1) continue;
            /* the left / bottom face of the grid's first column / row is a
             * closed wall (IN_L / IN_B: 0.0, or an inflow's speed): cell
             * c + x is past it when c.x > 0.5 - x */
            char bx[16], by[16];
            half_minus(x, bx);
            half_minus(y, by);
            put(&g,
                "  float d%d_%d = (T%d_%d.x - (c.x > %s ? T%d_%d.x : IN_L)) + "
                "(T%d_%d.y - (c.y > %s ? T%d_%d.y : IN_B));\n",
                OX(x), OX(y), OX(x), OX(y), bx, OX(x - 1), OX(y), OX(x), OX(y), by, OX(x), OX(y - 1));
        }
    for (int s = 1; s <= F; ++s) {
        int r = F - s;
        for (int y = -r; y <= r; ++y)
            for (int x = -r; x <= r; ++x) {
                if (iabs_(x) + iabs_(y) > r) continue;
                const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
                char nb[4][96];
                for (int k = 0; k < 4; ++k)
                    snprintf(nb[k], sizeof nb[k], "(k%d_%d == 1.0 ? q%d_%d_%d : q%d_%d_%d)", OX(nx[k]), OX(ny[k]),
                             s - 1, OX(x), OX(y), s - 1, OX(nx[k]), OX(ny[k]));
                put(&g, "  float q%d_%d_%d = k%d_%d == 0.0 ? ((%s + %s) + (%s + %s) - d%d_%d) * 0.25 : 0.0;\n", s,
                    OX(x), OX(y), OX(x), OX(y), nb[0], nb[1], nb[2], nb[3], OX(x), OX(y));
            }
    }
    put(&g, "  store(vec4(T8_8.x, T8_8.y, q%d_8_8, T8_8.w));\n}\n#endif\n", F);
    if (g.failed) {
        dgi_free(g.s);
        return NULL;
    }
    return g.s;
}
