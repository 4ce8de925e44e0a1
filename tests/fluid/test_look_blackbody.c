/* The blackbody ramp against Planck: chromaticity (x, y) of the computed
 * XYZ at a few temperatures against the CIE 1931 Planckian locus as
 * tabulated (CIE 15:2004 / Wyszecki & Stiles: 1000 K (0.6528, 0.3444),
 * 2000 K (0.5267, 0.4133), 3000 K (0.4369, 0.4041), 4000 K (0.3804,
 * 0.3767), 5000 K (0.3451, 0.3516), 6500 K (0.3135, 0.3236), 10000 K
 * (0.2807, 0.2884)), and the public linear sRGB colour: 1000 K is
 * red-orange (R > G > B), 6500 K near white, the ramp's hue monotone. */
#include "dgtest.h"
#include "dmgl/dmgl.h"
#include "fluid/blackbody.h"

#include <math.h>
#include <stdio.h>

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    static const double locus[][3] = {{1000, 0.6528, 0.3444}, {2000, 0.5267, 0.4133}, {3000, 0.4369, 0.4041},
                                      {4000, 0.3804, 0.3767}, {5000, 0.3451, 0.3516}, {6500, 0.3135, 0.3236},
                                      {10000, 0.2807, 0.2884}};
    double worst = 0.0;
    for (size_t k = 0; k < sizeof locus / sizeof locus[0]; ++k) {
        double c[3];
        dgi_blackbody_xyz(locus[k][0], c);
        double s = c[0] + c[1] + c[2], x = c[0] / s, y = c[1] / s;
        double e = fmax(fabs(x - locus[k][1]), fabs(y - locus[k][2]));
        worst = fmax(worst, e);
        printf("%5.0f K: xy (%.4f, %.4f), CIE (%.4f, %.4f), off by %.4f\n", locus[k][0], x, y, locus[k][1],
               locus[k][2], e);
        /* the analytic fit's error in chromaticity: measured 0.0025 at most
         * from 2000 K up (bound 0.005); 0.0107 at 1000 K, where the fit's
         * long-wavelength tail of x-bar dominates (bound 0.015) */
        DGT_CHECK_MSG(e <= (locus[k][0] < 1500 ? 0.015 : 0.005), "%.0f K: chromaticity (%.4f, %.4f) vs CIE (%.4f, %.4f)", locus[k][0], x, y,
                      locus[k][1], locus[k][2]);
    }
    printf("worst chromaticity error %.4f\n", worst);

    dg_vec3 c1000 = dg_blackbody_rgb(1000.0f), c6500 = dg_blackbody_rgb(6500.0f);
    printf("1000 K rgb (%.3f, %.3f, %.3f), 6500 K rgb (%.3f, %.3f, %.3f)\n", c1000.x, c1000.y, c1000.z, c6500.x,
           c6500.y, c6500.z);
    DGT_CHECK_MSG(c1000.x == 1.0f && c1000.y < 0.5f * c1000.x && c1000.z < c1000.y, "1000 K is not red-orange");
    /* 6500 K: the Planckian white sits 0.005 in y from D65: each component
     * within 0.1 of 1 (measured min 0.945) */
    DGT_CHECK_MSG(fminf(c6500.x, fminf(c6500.y, c6500.z)) >= 0.9f, "6500 K is not near white");
    /* green and blue rise monotonically with temperature (red stays 1 up to
     * about 6500 K) */
    float pg = -1.0f, pb = -1.0f;
    bool mono = true;
    for (float t = 800.0f; t <= 6400.0f; t += 100.0f) {
        dg_vec3 c = dg_blackbody_rgb(t);
        mono = mono && c.x == 1.0f && c.y >= pg && c.z >= pb;
        pg = c.y;
        pb = c.z;
    }
    DGT_CHECK_MSG(mono, "the ramp is not monotone from 800 K to 6400 K");
    dg_vec3 bad = dg_blackbody_rgb(NAN), neg = dg_blackbody_rgb(-5.0f);
    DGT_CHECK(bad.x == 0.0f && bad.y == 0.0f && neg.x == 0.0f && neg.z == 0.0f);
    return dgt_end();
}
