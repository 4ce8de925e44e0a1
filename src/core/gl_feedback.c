/* The feedback-loop check (core/gl_feedback.h). Debug only: it queries GL
 * at every draw (attachments, sampler uniforms) and is off unless
 * DMGL_CHECK_FEEDBACK is set. */
#define DGI_GL_CACHE_NO_REMAP 1
#include "core/gl_feedback.h"
#include "core/gl.h"
#include "core/gl_cache.h"
#include "core/internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FB_PROGRAMS 256 /* programs known (open addressing on the name) */
#define FB_SAMPLERS 16  /* samplers checked per program */
#define FB_SEEN 256     /* loops already logged */
#define FB_TEXTURE_EXTERNAL 0x8D65
#define FB_SAMPLER_EXTERNAL 0x8D66

typedef struct fb_sampler {
    GLint location;
    int target; /* the cache's target index: 2D, cube, 3D, 2D array, external */
    char uniform[48];
} fb_sampler;

typedef struct fb_program {
    GLuint program; /* 0: free */
    bool scanned;
    int count;
    fb_sampler s[FB_SAMPLERS];
    char name[48];
} fb_program;

typedef struct dgi_gl_feedback {
    bool es3;
    fb_program programs[FB_PROGRAMS];
    uint64_t seen[FB_SEEN]; /* (program, location, fbo) hashes logged */
    int seen_count;
} dgi_gl_feedback;

static unsigned long g_reports;

unsigned long dgi_gl_feedback_reports(void) { return g_reports; }

void dgi_gl_feedback_setup(dgi_gl_cache *c, bool es3) {
    const char *env = getenv("DMGL_CHECK_FEEDBACK");
    if (!env || !*env || !strcmp(env, "0")) return;
    if (!c->feedback) c->feedback = dgi_calloc(1, sizeof *c->feedback);
    if (!c->feedback) return;
    memset(c->feedback, 0, sizeof *c->feedback);
    c->feedback->es3 = es3;
}

void dgi_gl_feedback_release(dgi_gl_cache *c) {
    dgi_free(c->feedback);
    c->feedback = NULL;
}

static fb_program *find(dgi_gl_feedback *f, GLuint program, bool add) {
    unsigned h = (program * 2654435761u) % FB_PROGRAMS;
    for (int i = 0; i < FB_PROGRAMS; ++i) {
        fb_program *p = &f->programs[(h + (unsigned)i) % FB_PROGRAMS];
        if (p->program == program) return p;
        if (!p->program) {
            if (!add) return NULL;
            memset(p, 0, sizeof *p);
            p->program = program;
            return p;
        }
    }
    return NULL; /* full: that program goes unchecked */
}

void dgi_gl_feedback_name(dgi_gl_cache *c, unsigned program, const char *name) {
    if (!c || !c->feedback || !program) return;
    fb_program *p = find(c->feedback, program, true);
    if (!p) return;
    p->scanned = false;
    snprintf(p->name, sizeof p->name, "%s", name ? name : "");
}

void dgi_gl_feedback_forget(dgi_gl_cache *c, unsigned program) {
    if (!c || !c->feedback || !program) return;
    fb_program *p = find(c->feedback, program, false);
    if (p) p->scanned = false; /* the name stays: a relink keeps what it is */
}

static int sampler_target(GLenum type) {
    switch (type) {
    case GL_SAMPLER_2D: case GL_SAMPLER_2D_SHADOW: case GL_INT_SAMPLER_2D: case GL_UNSIGNED_INT_SAMPLER_2D: return 0;
    case GL_SAMPLER_CUBE: case GL_SAMPLER_CUBE_SHADOW: case GL_INT_SAMPLER_CUBE:
    case GL_UNSIGNED_INT_SAMPLER_CUBE: return 1;
    case GL_SAMPLER_3D: case GL_INT_SAMPLER_3D: case GL_UNSIGNED_INT_SAMPLER_3D: return 2;
    case GL_SAMPLER_2D_ARRAY: case GL_SAMPLER_2D_ARRAY_SHADOW: case GL_INT_SAMPLER_2D_ARRAY:
    case GL_UNSIGNED_INT_SAMPLER_2D_ARRAY: return 3;
    case FB_SAMPLER_EXTERNAL: return 4;
    default: return -1;
    }
}

/* glGetActiveUniform once per program (after each link). */
static void scan(fb_program *p) {
    p->scanned = true;
    p->count = 0;
    GLint n = 0;
    glGetProgramiv(p->program, GL_ACTIVE_UNIFORMS, &n);
    for (GLint i = 0; i < n && p->count < FB_SAMPLERS; ++i) {
        char name[40];
        GLint size = 0;
        GLenum type = 0;
        glGetActiveUniform(p->program, (GLuint)i, (GLsizei)sizeof name, NULL, &size, &type, name);
        int t = sampler_target(type);
        if (t < 0) continue;
        char *bracket = strchr(name, '[');
        if (bracket) *bracket = 0;
        for (GLint k = 0; k < size && p->count < FB_SAMPLERS; ++k) {
            fb_sampler *s = &p->s[p->count];
            if (size > 1) snprintf(s->uniform, sizeof s->uniform, "%.30s[%d]", name, (int)k);
            else snprintf(s->uniform, sizeof s->uniform, "%s", name);
            s->location = glGetUniformLocation(p->program, s->uniform);
            s->target = t;
            if (s->location >= 0) p->count++;
        }
    }
}

static const GLenum k_binding[] = {GL_TEXTURE_BINDING_2D, GL_TEXTURE_BINDING_CUBE_MAP, GL_TEXTURE_BINDING_3D,
                                   GL_TEXTURE_BINDING_2D_ARRAY, 0x8D67 /* external */};

/* The texture bound on `unit` for target index t: the cache's entry when it
 * knows it, else asked of GL (and the active unit put back). */
static GLuint bound_texture(dgi_gl_cache *c, GLint unit, int t) {
    if (unit >= 0 && unit < DGI_GLC_UNITS && c->texture[unit][t] != DGI_GLC_UNKNOWN) return c->texture[unit][t];
    GLint active = 0, name = 0;
    glGetIntegerv(GL_ACTIVE_TEXTURE, &active);
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glGetIntegerv(k_binding[t], &name);
    glActiveTexture((GLenum)active);
    return (GLuint)name;
}

/* The texture attached at `attachment` of the bound draw framebuffer, 0 if none. */
static GLuint attached_texture(GLenum attachment, GLint *level) {
    GLint type = GL_NONE, name = 0;
    glGetFramebufferAttachmentParameteriv(GL_FRAMEBUFFER, attachment, GL_FRAMEBUFFER_ATTACHMENT_OBJECT_TYPE, &type);
    if (type != GL_TEXTURE) return 0;
    glGetFramebufferAttachmentParameteriv(GL_FRAMEBUFFER, attachment, GL_FRAMEBUFFER_ATTACHMENT_OBJECT_NAME, &name);
    *level = 0;
    glGetFramebufferAttachmentParameteriv(GL_FRAMEBUFFER, attachment, GL_FRAMEBUFFER_ATTACHMENT_TEXTURE_LEVEL, level);
    return (GLuint)name;
}

static bool seen_before(dgi_gl_feedback *f, uint64_t key) {
    for (int i = 0; i < f->seen_count; ++i)
        if (f->seen[i] == key) return true;
    if (f->seen_count < FB_SEEN) f->seen[f->seen_count++] = key;
    return false;
}

void dgi_gl_feedback_check(dgi_gl_cache *c) {
    dgi_gl_feedback *f = c ? c->feedback : NULL;
    if (!f) return;
    GLint fbo = 0, program = 0;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo); /* the draw framebuffer on ES 3 */
    if (!fbo) return;
    glGetIntegerv(GL_CURRENT_PROGRAM, &program);
    if (!program) return;
    static const GLenum k_att[] = {GL_DEPTH_ATTACHMENT, GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1,
                                   GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
    static const char *const k_att_name[] = {"depth", "colour 0", "colour 1", "colour 2", "colour 3"};
    GLuint att[5] = {0};
    GLint level[5] = {0};
    int natt = f->es3 ? 5 : 2, any = 0;
    for (int a = 0; a < natt; ++a) any |= (att[a] = attached_texture(k_att[a], &level[a])) != 0;
    if (!any) return;
    fb_program *p = find(f, (GLuint)program, true);
    if (!p) return;
    if (!p->scanned) scan(p);
    for (int i = 0; i < p->count; ++i) {
        GLint unit = 0;
        glGetUniformiv((GLuint)program, p->s[i].location, &unit);
        GLuint tex = bound_texture(c, unit, p->s[i].target);
        if (!tex) continue;
        for (int a = 0; a < natt; ++a) {
            if (att[a] != tex) continue;
            g_reports++;
            uint64_t key = (uint64_t)program << 40 ^ (uint64_t)(uint32_t)p->s[i].location << 20 ^ (uint64_t)fbo;
            if (seen_before(f, key)) continue;
            dgi_log(DG_LOG_WARN,
                    "feedback loop: program %d (%s) sampler %s on unit %d has texture %u bound, which is the %s "
                    "attachment (level %d) of the draw framebuffer %d",
                    program, p->name[0] ? p->name : "unnamed", p->s[i].uniform, unit, tex, k_att_name[a], level[a],
                    fbo);
        }
    }
}
