/* Blackbody colour (blackbody.h): Planck's law through the CIE 1931
 * matching functions (Wyman, Sloan & Shirley 2013 multi-lobe fit) to
 * linear sRGB. */
#include "fluid/blackbody.h"

#include "dmgl/fluid2d.h"

#include <math.h>

/* The fit's piecewise Gaussian: width s1 left of the mean, s2 right of it. */
static double lobe(double nm, double mean, double s1, double s2) {
    double t = (nm - mean) / (nm < mean ? s1 : s2);
    return exp(-0.5 * t * t);
}

void dgi_blackbody_xyz(double kelvin, double xyz[3]) {
    const double c2 = 1.4387769e-2; /* h c / k, m K */
    xyz[0] = xyz[1] = xyz[2] = 0.0;
    if (!(kelvin > 0.0)) return;
    for (int nm = 360; nm <= 830; ++nm) {
        double l = nm * 1e-9;
        /* Planck's spectral radiance without the constant 2 h c^2 (it
         * cancels in every normalised use) */
        double b = 1.0 / (l * l * l * l * l * expm1(c2 / (l * kelvin)));
        double x = 1.056 * lobe(nm, 599.8, 37.9, 31.0) + 0.362 * lobe(nm, 442.0, 16.0, 26.7) -
                   0.065 * lobe(nm, 501.1, 20.4, 26.2);
        double y = 0.821 * lobe(nm, 568.8, 46.9, 40.5) + 0.286 * lobe(nm, 530.9, 16.3, 31.1);
        double z = 1.217 * lobe(nm, 437.0, 11.8, 36.0) + 0.681 * lobe(nm, 459.0, 26.0, 13.8);
        xyz[0] += b * x;
        xyz[1] += b * y;
        xyz[2] += b * z;
    }
}

void dgi_blackbody_rgb(double kelvin, float rgb[3]) {
    double c[3];
    dgi_blackbody_xyz(kelvin, c);
    /* XYZ -> linear sRGB, D65 white (IEC 61966-2-1) */
    double r = 3.2406 * c[0] - 1.5372 * c[1] - 0.4986 * c[2];
    double g = -0.9689 * c[0] + 1.8758 * c[1] + 0.0415 * c[2];
    double b = 0.0557 * c[0] - 0.2040 * c[1] + 1.0570 * c[2];
    r = r > 0.0 ? r : 0.0;
    g = g > 0.0 ? g : 0.0;
    b = b > 0.0 ? b : 0.0;
    double m = fmax(r, fmax(g, b));
    if (!(m > 0.0)) {
        rgb[0] = rgb[1] = rgb[2] = 0.0f;
        return;
    }
    rgb[0] = (float)(r / m);
    rgb[1] = (float)(g / m);
    rgb[2] = (float)(b / m);
}

dg_vec3 dg_blackbody_rgb(float kelvin) {
    float c[3] = {0.0f, 0.0f, 0.0f};
    if (kelvin > 0.0f && kelvin <= 1e6f) dgi_blackbody_rgb(kelvin, c);
    return dg_v3(c[0], c[1], c[2]);
}
