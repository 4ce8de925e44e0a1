/* dg_set_allocator: with a hook set, what the effects allocate comes from it
 * and goes back to it, every block (the hook counts, and marks its blocks so
 * that a block it did not make, or one freed twice, is caught); the hook off
 * again, malloc serves. dg_set_assert_hook: a failed internal check reaches
 * the hook with its expression, file and line. */
#include "dgtest.h"

#include "core/internal.h"
#include "dmgl/hooks.h"

#include <stdlib.h>
#include <string.h>

#define MAGIC 0x44474d4cu /* "DGML" */

typedef struct counts {
    long allocs, frees, live, foreign;
    size_t bytes;
} counts;

typedef union header {
    struct {
        unsigned magic;
        size_t size;
    } h;
    max_align_t align;
} header;

static void *count_alloc(size_t size, void *user) {
    counts *c = user;
    header *b = malloc(sizeof *b + size);
    if (!b) return NULL;
    b->h.magic = MAGIC;
    b->h.size = size;
    c->allocs++;
    c->live++;
    c->bytes += size;
    return b + 1;
}

static void count_free(void *p, void *user) {
    counts *c = user;
    header *b = (header *)p - 1;
    if (b->h.magic != MAGIC) { /* not ours: leak it rather than corrupt the heap */
        c->foreign++;
        return;
    }
    b->h.magic = 0;
    c->frees++;
    c->live--;
    free(b);
}

static const char *g_expr;
static int g_line;
static void on_assert(const char *expr, const char *file, int line, void *user) {
    (void)file;
    *(int *)user += 1;
    g_expr = expr;
    g_line = line;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(32, 32);
    if (!ctx) return dgt_end();
    dg_set_camera_look_at(ctx, dg_v3(0, 0, 3), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 1, 0.1f, 10);
    const dg_vec3 pos[3] = {{-0.5f, 0, 0}, {0, 0, 0}, {0.5f, 0, 0}};
    const dg_billboard_data data = {.positions = pos, .size = {0.3f, 0.3f}};
    const dg_billboard_batch_desc bd = {.capacity = 64};
    /* First draws make the context's lazily created resources (backend state,
     * programs) before the hook, so that only what the objects own is counted. */
    dg_billboard_batch *warm = NULL;
    DGT_CHECK_OK(dg_billboard_batch_create(ctx, &bd, &warm));
    DGT_CHECK_OK(dg_billboard_batch_set(warm, 3, &data));
    DGT_CHECK_OK(dg_billboard_batch_draw(warm, &(dg_billboard_draw_desc){.sort = true}));

    counts c;
    memset(&c, 0, sizeof c);
    dg_set_allocator(&(dg_allocator){.alloc = count_alloc, .free = count_free, .user = &c});
    dg_billboard_batch *b = NULL;
    DGT_CHECK_OK(dg_billboard_batch_create(ctx, &bd, &b));
    DGT_CHECK_OK(dg_billboard_batch_set(b, 3, &data));
    DGT_CHECK_OK(dg_billboard_batch_draw(b, &(dg_billboard_draw_desc){.sort = true}));
    long made = c.allocs;
    DGT_CHECK_MSG(made > 0, "the batch allocates through the hook (%ld blocks, %zu bytes)", made, c.bytes);
    dg_billboard_batch_destroy(b);
    void *p = dgi_malloc(100), *q = dgi_calloc(10, 10);
    q = dgi_realloc(q, 100, 1000);
    DGT_CHECK_MSG(p && q, "dgi_malloc / dgi_calloc / dgi_realloc through the hook");
    dgi_free(p);
    dgi_free(q);
    DGT_CHECK_MSG(c.allocs == made + 3, "the internal allocators used the hook (%ld of %ld)", c.allocs - made, 3L);
    DGT_CHECK_MSG(c.live == 0, "every block went back to the hook (%ld still live)", c.live);
    DGT_CHECK_MSG(c.foreign == 0, "the hook freed no block it did not make (%ld)", c.foreign);
    DGT_CHECK_MSG(dgi_malloc(0) == NULL && dgi_calloc((size_t)-1, 16) == NULL, "zero and overflowing sizes give NULL");
    dg_set_allocator(NULL);

    long before = c.allocs;
    void *m = dgi_malloc(64);
    DGT_CHECK_MSG(m && c.allocs == before, "with the hook off, malloc serves");
    free(m); /* malloc's block: plain free works again */

    /* A bad allocator desc restores the default instead of half a hook. */
    dg_set_allocator(&(dg_allocator){.alloc = count_alloc, .user = &c});
    m = dgi_malloc(8);
    DGT_CHECK_MSG(m && c.allocs == before, "an allocator without free is refused");
    dgi_free(m);

    int hits = 0;
    dg_set_assert_hook(on_assert, &hits);
    DGI_ASSERT(1 + 1 == 3);
    DGT_CHECK_MSG(hits == 1 && g_expr && strstr(g_expr, "1 + 1 == 3") && g_line > 0,
                  "a failed check reaches the assert hook (%d, \"%s\")", hits, g_expr ? g_expr : "");
    DGI_ASSERT(1 + 1 == 2);
    DGT_CHECK_MSG(hits == 1, "a passing check does not");
    dg_set_assert_hook(NULL, NULL);

    dg_billboard_batch_destroy(warm);
    dg_context_destroy(ctx);
    return dgt_end();
}
