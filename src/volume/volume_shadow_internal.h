/* The volume shadow's internals, shared by its API (volume_shadow.c) and
 * its lit-shader feature (volume_shadow_shader.c). Not installed. */
#ifndef DMGL_VOLUME_SHADOW_INTERNAL_H
#define DMGL_VOLUME_SHADOW_INTERNAL_H

#include "core/context_internal.h"
#include "volume/volume_internal.h"

struct dg_volume_shadow {
    dg_context *ctx;
    dg_volume_shadow_desc desc; /* defaults resolved */
    GLuint tex;                 /* size x size RGBA8: four transmittance layers */
    uint8_t *texels;            /* the same on the CPU (dg_volume_shadow_transmittance) */
    dg_mat4 world_to_map;       /* world -> (s, t, depth / D, 1) */
    bool ready;                 /* updated at least once */
};

/* Per context: the volume shadow dg_set_volume_shadow made active. */
typedef struct dgi_volume_shadow_slot {
    dg_volume_shadow *active;
} dgi_volume_shadow_slot;

dgi_volume_shadow_slot *dgi_volume_shadow_slot_get(dg_context *ctx);
dg_volume_shadow *dgi_volume_shadow_active(const dg_context *ctx);

#endif
