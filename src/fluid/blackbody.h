/* Blackbody colour: Planck's law integrated against the CIE 1931 2-degree
 * colour matching functions, in the multi-lobe analytic fit of Wyman,
 * Sloan and Shirley, "Simple Analytic Approximations to the CIE XYZ Color
 * Matching Functions", JCGT 2(2), 2013. */
#ifndef DGI_BLACKBODY_H
#define DGI_BLACKBODY_H

/* CIE XYZ of a blackbody at kelvin (spectral radiance integrated over
 * 360..830 nm in 1 nm steps; arbitrary common scale). */
void dgi_blackbody_xyz(double kelvin, double xyz[3]);
/* Linear sRGB (D65) chromaticity: negative components (outside the sRGB
 * gamut, below about 1900 K for blue) clipped to 0, then scaled so the
 * largest component is 1. */
void dgi_blackbody_rgb(double kelvin, float rgb[3]);

#endif
