/* DMGL fluids: the boundary kinds of a simulation box, one definition for
 * the fluids (fluid3d's params.inflow and open_faces, fluid2d's
 * params.inflow and open_edges; in 2D a face is an edge and its area the
 * edge's length, and the inflow's density is dye in each of R, G, B).
 *
 * Each face of the box is one of three kinds:
 *   - a closed wall (the default): no flow through it (free slip);
 *   - open (the params' open mask): pressure zero outside, so fluid leaves
 *     with zero-gradient velocity and what enters is ambient air (no
 *     smoke, ambient temperature);
 *   - an inflow: fluid crosses it at a set speed along the inward normal,
 *     carrying the smoke and temperature given here (a wall that moves the
 *     fluid, so the pressure solve treats it as a wall). What flows in must
 *     be able to leave: the box needs an open face, or the inflows must
 *     balance (refused otherwise).
 */
#ifndef DMGL_FLUID_BOUNDARY_H
#define DMGL_FLUID_BOUNDARY_H

#ifdef __cplusplus
extern "C" {
#endif

/** Inflow through one face. All zero: no inflow (the face is a wall, or
 *  open where the open mask says so; a face may not be both). */
typedef struct dg_fluid_inflow {
    float speed;        /**< cells per second into the box (negative: out of it), |speed| <= 1e4 */
    float density;      /**< smoke carried in, >= 0 (0: clean air)                               */
    float temperature;  /**< above ambient (0: ambient air)                                      */
} dg_fluid_inflow;

#ifdef __cplusplus
}
#endif
#endif
