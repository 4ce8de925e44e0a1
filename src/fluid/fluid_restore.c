/* Simulations after a context loss (docs/guide/errors.md, "Context loss").
 * A GPU engine's fields live in GL textures, which went with the context:
 * restore makes the engine again on the new context (programs, textures,
 * static obstacles from the host copy) and fills its fields from the last
 * dg_fluid*_snapshot, or leaves them zero. A CPU engine keeps its fields on
 * the CPU; its display texture comes back by itself (a dg_texture). */
#include "fluid/fluid_restore.h"
#include "fluid/fluid2d_internal.h"
#include "fluid/fluid3d_internal.h"
#include "fluid/fluid2d_color.h"

#include <string.h>

/* The stored fields, in snapshot order, and their floats per cell. */
static const dg_fluid2d_field k_f2_fields[] = {DG_FLUID2D_VELOCITY_FACES, DG_FLUID2D_PRESSURE, DG_FLUID2D_DYE,
                                               DG_FLUID2D_TEMPERATURE, DG_FLUID2D_FUEL};
static const dg_fluid3d_field k_f3_fields[] = {DG_FLUID3D_VELOCITY_FACES, DG_FLUID3D_PRESSURE, DG_FLUID3D_DENSITY,
                                               DG_FLUID3D_TEMPERATURE, DG_FLUID3D_FUEL};
#define F2_FIELDS ((int)(sizeof k_f2_fields / sizeof k_f2_fields[0]))
#define F3_FIELDS ((int)(sizeof k_f3_fields / sizeof k_f3_fields[0]))
#define F2_FLOATS_PER_CELL 8 /* 2 + 1 + 3 + 1 + 1 */
#define F3_FLOATS_PER_CELL 7 /* 3 + 1 + 1 + 1 + 1 */

dg_result dg_fluid2d_snapshot(dg_fluid2d *f) {
    static const char *fn = "dg_fluid2d_snapshot";
    DGI_CHECK_ARG(f, fn, "fluid is NULL");
    if (f->engine_kind != DG_FLUID2D_ENGINE_GPU) return DG_OK; /* its fields are on the CPU */
    DGI_CHECK_ALIVE(f->ctx, fn);
    size_t cells = (size_t)f->w * (size_t)f->h;
    if (!f->snapshot) f->snapshot = dgi_malloc(cells * F2_FLOATS_PER_CELL * sizeof(float));
    if (!f->snapshot) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory (%zu bytes)", fn, cells * 32);
    float *p = f->snapshot;
    for (int k = 0; k < F2_FIELDS; ++k) {
        dg_result r = f->ops->read(f, k_f2_fields[k], p);
        if (r != DG_OK) {
            dgi_free(f->snapshot); /* half a snapshot would restore a state that never was */
            f->snapshot = NULL;
            return r;
        }
        p += cells * (size_t)dg_fluid2d_field_components(k_f2_fields[k]);
    }
    return DG_OK;
}

dg_result dgi_fluid2d_restore(void *object, dgi_restore_stage stage) {
    dg_fluid2d *f = object;
    if (stage == DGI_RESTORE_FORGET) dgi_f2_light_forget(f->light); /* either engine: remade at the next lit render */
    if (f->engine_kind != DG_FLUID2D_ENGINE_GPU) return DG_OK;
    if (stage == DGI_RESTORE_FORGET) {
        /* nothing is current: the engine's deletes reach no context */
        if (f->ops) f->ops->destroy(f);
        f->ops = NULL;
        return DG_OK;
    }
    if (stage != DGI_RESTORE_OBJECTS) return DG_OK;
    dg_result r = dgi_fluid2d_gpu_init(f);
    if (r != DG_OK) return r; /* f->ops stays NULL: its calls then fail (dg_fluid2d.c checks) */
    if (f->static_solid) r = f->ops->obstacles_changed(f);
    const float *p = f->snapshot;
    size_t cells = (size_t)f->w * (size_t)f->h;
    for (int k = 0; p && k < F2_FIELDS && r == DG_OK; ++k) {
        r = f->ops->write(f, k_f2_fields[k], p);
        p += cells * (size_t)dg_fluid2d_field_components(k_f2_fields[k]);
    }
    return r;
}

dg_result dg_fluid3d_snapshot(dg_fluid3d *f) {
    static const char *fn = "dg_fluid3d_snapshot";
    DGI_CHECK_ARG(f, fn, "fluid is NULL");
    if (f->engine != DG_FLUID3D_ENGINE_GPU) return DG_OK;
    DGI_CHECK_ALIVE(f->ctx, fn);
    if (!f->snapshot) f->snapshot = dgi_malloc(f->cells * F3_FLOATS_PER_CELL * sizeof(float));
    if (!f->snapshot) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory (%zu bytes)", fn, f->cells * 28);
    float *p = f->snapshot;
    for (int k = 0; k < F3_FIELDS; ++k) {
        dg_result r = f->ops->read(f, k_f3_fields[k], p);
        if (r != DG_OK) {
            dgi_free(f->snapshot);
            f->snapshot = NULL;
            return r;
        }
        p += f->cells * (size_t)dg_fluid3d_field_components(k_f3_fields[k]);
    }
    return DG_OK;
}

dg_result dgi_fluid3d_restore(void *object, dgi_restore_stage stage) {
    dg_fluid3d *f = object;
    if (f->engine != DG_FLUID3D_ENGINE_GPU) return DG_OK;
    if (stage == DGI_RESTORE_FORGET) {
        if (f->ops && f->impl) f->ops->destroy(f);
        f->impl = NULL;
        return DG_OK;
    }
    if (stage != DGI_RESTORE_OBJECTS) return DG_OK;
    dg_result r = dgi_fluid3d_gpu_create(f);
    if (r != DG_OK) {
        if (f->impl) f->ops->destroy(f);
        f->impl = NULL;
        return r;
    }
    f->obstacles_dirty = true; /* uploaded again from the host copy at the next step */
    f->mesh_in_engine = false;
    const float *p = f->snapshot;
    for (int k = 0; p && k < F3_FIELDS && r == DG_OK; ++k) {
        r = f->ops->write(f, k_f3_fields[k], p);
        p += f->cells * (size_t)dg_fluid3d_field_components(k_f3_fields[k]);
    }
    return r;
}
