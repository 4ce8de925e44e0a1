# Volume rendering tests: CPU renderers (cpu) and the GL renderers per profile.
dmgl_test(test_volume_cpu SOURCES test_volume_cpu.c)
dmgl_test(test_volume_gl SOURCES test_volume_gl.c PROFILES ${DMGL_ALL_PROFILES})
# Two-layer closed-form composite on every renderer (CPU shear-warp and ray
# cast: cpu; ES 1.1 shear-warp: es1; ray marching: es2, es3) and ray
# marching against the converged CPU ray cast.
dmgl_test(test_volume_oracle SOURCES test_volume_oracle.c)
dmgl_test(test_volume_oracle_gl SOURCES test_volume_oracle.c PROFILES ${DMGL_ALL_PROFILES})
# The CPU shear-warp's kept encoding: equal to a fresh encode, re-encoded on
# each change it depends on, once per principal axis otherwise.
dmgl_test(test_volume_encode_cache SOURCES test_volume_encode_cache.c)
# The 3D look against closed forms: blackbody fire slab with the tone curve,
# self-shadowing under a dense slab, the box's edge faded, es1's dither at a
# shear (CPU ray cast: cpu; ray march: es2, es3; ES 1.1 shear-warp: es1).
dmgl_test(test_volume_light SOURCES test_volume_light.c)
dmgl_test(test_volume_light_gl SOURCES test_volume_light.c PROFILES ${DMGL_ALL_PROFILES})
