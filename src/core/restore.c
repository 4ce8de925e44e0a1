/* Context loss and restore: dg_context_restore brings a lost context's GPU
 * objects back in place from what DMGL keeps on the CPU (see
 * docs/guide/errors.md, "Context loss"). The registry of how each object
 * comes back lives beside the lifetime registry (context_internal.h); the
 * GL context itself is made again by dgi_context_reconnect (context.c). */
#include "core/context_internal.h"
#include "core/mesh_internal.h"
#include "core/texture_internal.h"

#include <stdio.h>
#include <string.h>

void dgi_context_on_restore(dg_context *ctx, const void *object, dgi_restore_fn restore) {
    if (!ctx || !object || !restore) return;
    if (ctx->restorable_count == ctx->restorable_cap) {
        int cap = ctx->restorable_cap ? 2 * ctx->restorable_cap : 16;
        dgi_restorable *p = dgi_realloc(ctx->restorables, (size_t)ctx->restorable_cap * sizeof *p, (size_t)cap * sizeof *p);
        if (!p) {
            dgi_log(DG_LOG_WARN, "out of memory: an object made now cannot be restored after a context loss");
            return;
        }
        ctx->restorables = p;
        ctx->restorable_cap = cap;
    }
    ctx->restorables[ctx->restorable_count++] = (dgi_restorable){object, restore};
}

void dgi_context_forget_restore(dg_context *ctx, const void *object) {
    for (int i = ctx->restorable_count - 1; i >= 0; --i)
        if (ctx->restorables[i].object == object) {
            ctx->restorables[i] = ctx->restorables[--ctx->restorable_count];
            break;
        }
    if (ctx->restorable_count == 0) { /* the last object went: nothing to keep (the context may go next) */
        dgi_free(ctx->restorables);
        ctx->restorables = NULL;
        ctx->restorable_cap = 0;
    }
}

void dg_context_notify_lost(dg_context *ctx) {
    if (!ctx || ctx->gone || ctx->lost) return;
    dgi_context_mark_lost(ctx, "the application said so (dg_context_notify_lost)");
}

bool dg_context_is_lost(const dg_context *ctx) { return ctx && !ctx->gone && dgi_context_lost(ctx); }

/* Report the first failure of the restore, keep going with the others. */
static void keep_first(dg_result *first, char *msg, size_t n, dg_result r) {
    if (r == DG_OK || *first != DG_OK) return;
    *first = r;
    snprintf(msg, n, "%s", dg_last_error());
}

static bool still_registered(const dg_context *ctx, dgi_restorable e) {
    for (int i = 0; i < ctx->restorable_count; ++i)
        if (ctx->restorables[i].object == e.object && ctx->restorables[i].restore == e.restore) return true;
    return false;
}

/* One stage over the objects registered when it begins. A restore may
 * destroy objects it owns (a GPU fluid's render target, at FORGET) or make
 * new ones (on the new context, complete already): those are skipped. */
static dg_result run_stage(dg_context *ctx, dgi_restore_stage stage, dg_result *first, char *msg, size_t n) {
    int count = ctx->restorable_count;
    if (count == 0) return DG_OK;
    dgi_restorable *list = dgi_malloc((size_t)count * sizeof *list);
    if (!list) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_context_restore: out of memory");
    memcpy(list, ctx->restorables, (size_t)count * sizeof *list);
    for (int i = 0; i < count; ++i)
        if (still_registered(ctx, list[i])) keep_first(first, msg, n, list[i].restore((void *)list[i].object, stage));
    dgi_free(list);
    return DG_OK;
}

dg_result dg_context_restore(dg_context *ctx) {
    static const char *fn = "dg_context_restore";
    DGI_CHECK_ARG(ctx, fn, "context is NULL");
    if (ctx->gone) return dgi_fail(DG_ERR_NO_CONTEXT, "%s: the context was destroyed", fn);
    /* Not lost (found now, if it is): nothing to do. Asked before touching
     * what is current only when no loss is known, since making a lost
     * context current would unbind the application's new one. */
    if (!ctx->lost && !dgi_context_lost(ctx)) return DG_OK;
    int objects = ctx->restorable_count;
    if (objects < ctx->object_count)
        dgi_log(DG_LOG_WARN, "%s: %d objects were made without a restore entry (out of memory then)", fn,
                ctx->object_count - objects);
    /* the application's new context, before anything is unbound (its EGL
     * handles are none where it was not made through EGL: a browser's) */
    dgi_current_gl app = {eglGetCurrentDisplay(), eglGetCurrentContext(), eglGetCurrentSurface(EGL_DRAW)};
    if (ctx->adopted && !glGetString(GL_VERSION))
        return dgi_fail(DG_ERR_NO_CONTEXT, "%s: no GL context is current; make the new one current first", fn);
    /* FORGET first, with nothing current: the dead context's names must not
     * reach the new one, where the same numbers name other objects. (A
     * browser's context is not EGL's to unbind; there WebGL names are never
     * reused across contexts, so the dead ones reach nothing.) */
    dgi_release_current();
    dg_result first = DG_OK;
    char msg[512] = "";
    dg_result r = run_stage(ctx, DGI_RESTORE_FORGET, &first, msg, sizeof msg);
    if (r != DG_OK) return r;
    r = dgi_context_reconnect(ctx, &app);
    if (r != DG_OK) return r; /* still lost; the objects hold no names, so a later restore starts clean */
    for (int stage = DGI_RESTORE_CORE; stage < DGI_RESTORE_STAGE_COUNT && r == DG_OK; ++stage)
        r = run_stage(ctx, (dgi_restore_stage)stage, &first, msg, sizeof msg);
    if (r != DG_OK) return r;
    dgi_bind_framebuffer(ctx, 0, ctx->width, ctx->height);
    if (first == DG_OK) r = dgi_gl_check_always(ctx, fn);
    if (first == DG_OK && r == DG_OK) {
        dgi_log(DG_LOG_INFO, "%s: %d objects restored", fn, objects);
        return DG_OK;
    }
    if (first == DG_OK) return r;
    return dgi_fail(first, "%s: the context works again, but not every object came back whole: %s", fn, msg);
}

/* ---- core objects ------------------------------------------------------- */

dg_result dgi_texture_restore(void *object, dgi_restore_stage stage) {
    dg_texture *t = object;
    if (stage == DGI_RESTORE_FORGET) {
        t->name = 0;
        return DG_OK;
    }
    if (stage != DGI_RESTORE_CORE) return DG_OK;
    if (t->depth) return dgi_depth_texture_build_gl(t);
    /* a face made with pixels that were not kept comes back cleared (a
     * render target's is cleared by its target's restore) */
    bool missing = !t->keep_copy && !t->render_target;
    const void *data[6] = {0};
    int faces = t->type == DG_TEXTURE_CUBE ? 6 : 1;
    void *zeros = NULL;
    for (int f = 0; f < faces; ++f) {
        data[f] = t->kept[f];
        if (!data[f] && !t->render_target) {
            if (!zeros) zeros = dgi_calloc(1, dgi_texture_face_bytes(t));
            data[f] = zeros; /* a NULL upload leaves the texels undefined */
        }
    }
    dg_result r = dgi_texture_build_gl(t, data);
    dgi_free(zeros);
    if (r != DG_OK) return r;
    if (missing)
        return dgi_fail(DG_ERR_STATE,
                        "texture %dx%d (%s) was made with no_restore_copy: it came back cleared to zero; "
                        "dg_texture_update fills it again",
                        t->width, t->height, t->type == DG_TEXTURE_CUBE ? "cube" : "2D");
    return DG_OK;
}

dg_result dgi_render_target_restore(void *object, dgi_restore_stage stage) {
    dg_render_target *rt = object;
    if (stage == DGI_RESTORE_FORGET) {
        rt->fbo = rt->resolve_fbo = rt->msaa_color_rb = rt->depth_rb = rt->stencil_rb = 0;
        return DG_OK;
    }
    if (stage != DGI_RESTORE_TARGETS) return DG_OK;
    dg_result r = dgi_render_target_build_gl(rt);
    if (r != DG_OK) return r;
    /* cleared, as documented: colour 0, depth 1, stencil 0 */
    dgi_fb_state saved;
    dgi_fb_save(rt->ctx, &saved);
    rt->ctx->fbo.bind_framebuffer(GL_FRAMEBUFFER, rt->fbo);
    glViewport(0, 0, rt->width, rt->height);
    dg_clear(rt->ctx, 0, 0, 0, 0);
    dgi_fb_restore(rt->ctx, &saved);
    return dgi_gl_check_always(rt->ctx, "dg_context_restore (render target)");
}

dg_result dgi_mesh_restore(void *object, dgi_restore_stage stage) {
    dg_mesh *m = object;
    if (stage == DGI_RESTORE_FORGET) {
        m->vbo = m->ibo = 0;
        return DG_OK;
    }
    if (stage != DGI_RESTORE_CORE) return DG_OK;
    return dgi_mesh_build_gl(m); /* from the host copy every mesh keeps */
}
