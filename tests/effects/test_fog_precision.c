/* Mobile GPUs run mediump as fp16 (max 65504); llvmpipe runs it as fp32 and
 * cannot show the classic failure (three.js #14736: exp2 fog computed as
 * density^2 * d^2 overflows for d > 256). This test evaluates, in emulated
 * fp16 arithmetic (every operation rounded to half), both the naive
 * formulation and the one DMGL's shader uses, and checks that DMGL's stays
 * within 2/255 of the exact factor out to d = 10,000 while the naive one
 * breaks. Radial distance uses m * length(p / m) for the same reason. */
#include "dgtest.h"

#include <math.h>

uint16_t dgi_float_to_half(float f);
float dgi_half_to_float(uint16_t h);

static float h(float x) { return dgi_half_to_float(dgi_float_to_half(x)); }
static float hmul(float a, float b) { return h(h(a) * h(b)); }
static float hexp(float x) { return h(expf(h(x))); }

/* DMGL: x = density * d, f = exp(-x * x) */
static float dmgl_exp2(float density, float d) {
    float x = hmul(density, d);
    return hexp(-hmul(x, x));
}
/* naive: f = exp(-density^2 * d^2) with d^2 formed first */
static float naive_exp2(float density, float d) {
    float d2 = hmul(d, d);
    return hexp(-hmul(hmul(density, density), d2));
}
static float dmgl_radial(float x, float y, float z) {
    float m = fmaxf(fmaxf(fabsf(x), fabsf(y)), fabsf(z));
    float a = h(x / m), b = h(y / m), c = h(z / m);
    return hmul(m, h(sqrtf(h(hmul(a, a) + hmul(b, b)) + hmul(c, c))));
}
static float naive_radial(float x, float y, float z) {
    return h(sqrtf(h(h(hmul(x, x) + hmul(y, y)) + hmul(z, z))));
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    int naive_broken = 0;
    for (float d = 1.0f; d <= 10000.0f; d *= 1.5f) {
        float density = 0.5f / d; /* keeps the exact factor well inside (0, 1) */
        float exact = expf(-(density * d) * (density * d));
        DGT_CHECK_MSG(fabsf(dmgl_exp2(density, d) - exact) <= 2.0f / 255.0f, "exp2 at d=%.0f: %.5f vs %.5f", d,
                      dmgl_exp2(density, d), exact);
        if (fabsf(naive_exp2(density, d) - exact) > 2.0f / 255.0f) naive_broken++;
    }
    DGT_CHECK_MSG(naive_broken > 0, "the naive formula should fail in fp16 (else this test proves nothing)");
    int radial_naive_broken = 0;
    for (float s = 10.0f; s <= 20000.0f; s *= 2.0f) {
        float exact = sqrtf(3.0f) * s;
        float got = dmgl_radial(s, s, s);
        DGT_CHECK_MSG(fabsf(got - exact) <= exact * 2e-3f, "radial at %.0f: %.1f vs %.1f", s, got, exact);
        if (!(fabsf(naive_radial(s, s, s) - exact) <= exact * 2e-3f)) radial_naive_broken++;
    }
    DGT_CHECK(radial_naive_broken > 0);
    return dgt_end();
}
