/* Big draws split for llvmpipe (dgi_quirks.split_large_draws). */
#include "core/context_internal.h"

int dgi_draw_split_override = 0;

int dgi_draw_split(const dg_context *ctx) {
    if (dgi_draw_split_override > 0) return dgi_draw_split_override;
    return ctx && ctx->quirks.split_large_draws ? ctx->quirks.split_primitives : 0;
}

static int vertices_per_primitive(GLenum mode) {
    switch (mode) {
    case GL_POINTS: return 1;
    case GL_LINES: return 2;
    case GL_TRIANGLES: return 3;
    default: return 0; /* strips and fans share vertices between primitives */
    }
}

int dgi_draw_parts(const dg_context *ctx, long long primitives) {
    int split = dgi_draw_split(ctx);
    if (split <= 0 || primitives <= split) return 1;
    return (int)((primitives + split - 1) / split);
}

int dgi_draw_part_items(const dg_context *ctx, int items, int primitives_per_item) {
    int parts = dgi_draw_parts(ctx, (long long)items * primitives_per_item);
    return (items + parts - 1) / parts;
}

/* Vertices per sub-draw, or 0 to draw `count` whole. */
static GLsizei chunk_vertices(const dg_context *ctx, GLenum mode, GLsizei count) {
    int per = vertices_per_primitive(mode);
    if (per == 0) return 0;
    GLsizei prims = count / per, part = dgi_draw_part_items(ctx, prims, 1);
    return part < prims ? part * per : 0;
}

int dgi_draw_calls(const dg_context *ctx, GLenum mode, GLsizei count) {
    GLsizei chunk = chunk_vertices(ctx, mode, count);
    return chunk ? (int)((count + chunk - 1) / chunk) : 1;
}

void dgi_draw_arrays(const dg_context *ctx, GLenum mode, GLint first, GLsizei count) {
    GLsizei chunk = chunk_vertices(ctx, mode, count);
    if (!chunk) {
        glDrawArrays(mode, first, count);
        return;
    }
    for (GLsizei done = 0; done < count; done += chunk) {
        if (done) glFlush();
        glDrawArrays(mode, first + done, count - done < chunk ? count - done : chunk);
    }
}

void dgi_draw_elements(const dg_context *ctx, GLenum mode, GLsizei count, GLenum type, size_t byte_offset) {
    GLsizei chunk = chunk_vertices(ctx, mode, count);
    if (!chunk) {
        glDrawElements(mode, count, type, (const void *)byte_offset);
        return;
    }
    size_t index_bytes = type == GL_UNSIGNED_INT ? 4 : type == GL_UNSIGNED_SHORT ? 2 : 1;
    for (GLsizei done = 0; done < count; done += chunk) {
        if (done) glFlush();
        glDrawElements(mode, count - done < chunk ? count - done : chunk, type,
                       (const void *)(byte_offset + (size_t)done * index_bytes));
    }
}
