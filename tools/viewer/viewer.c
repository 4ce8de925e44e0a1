/* dmgl-viewer: every gallery scene in a window, with orbit/zoom, smoke
 * pushing, live parameters, the frame time on screen and screenshots. */
#include "scene.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#endif
#include <stb_easy_font.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

typedef struct viewer {
    dg_context *ctx;
    dg_profile profile;
    int scene_index;
    const dgs_scene *scene;
    void *state;
    bool scene_ok;
    char scene_error[256];
    dgs_params params;
    dgs_controls controls;
    bool dragging_orbit, dragging_smoke, paused, help, quit;
    double last_x, last_y;
    double frame_ms, shown_ms; /* smoothed, and the value on screen (refreshed ~4 times a second) */
    int shots;
    const char *shot_dir;
    bool request_shot, switch_profile;
    dg_profile next_profile;
    dg_texture *overlay;
    int width, height;
} viewer;

static viewer g_v;

static void usage(FILE *f) {
    fprintf(f, "usage: dmgl-viewer [--scene NAME] [--profile es1|es2|es3] [--size WxH] [--frames N]\n"
               "                   [--screenshot-dir DIR] [--assets DIR] [--paused]\n"
               "keys: N/B next/previous scene, 1/2/3 profile es1/es2/es3, arrows or left-drag orbit,\n"
               "      scroll or +/- zoom, right-drag push smoke, F (hold) add fire,\n"
               "      I/K pressure iterations +/-, G grid size, S solver (Jacobi/multigrid),\n"
               "      M fog mode, [ ] projector field of view, space pause, P screenshot,\n"
               "      H help, Q or Esc quit. --frames N quits after N frames (for scripts).\n");
}

static void stop_scene(viewer *v) {
    if (v->scene && v->state && v->scene_ok && v->scene->destroy) v->scene->destroy(v->ctx, v->state);
    free(v->state);
    v->state = NULL;
    v->scene_ok = false;
}

static void start_scene(viewer *v) {
    stop_scene(v);
    int n = dgs_count();
    if (n == 0) return;
    /* skip scenes this profile does not run */
    for (int tries = 0; tries < n; ++tries) {
        const dgs_scene *s = dgs_get(((v->scene_index % n) + n) % n);
        if (s->profiles & dgs_profile_bit(v->profile)) break;
        v->scene_index++;
    }
    v->scene_index = ((v->scene_index % n) + n) % n;
    v->scene = dgs_get(v->scene_index);
    v->state = calloc(1, v->scene->state_size ? v->scene->state_size : 1);
    v->params.frame = 0;
    v->params.time = 0;
    v->params.frame_count = 1 << 30;
    dg_context_bind_default(v->ctx);
    dg_result r = v->scene->init ? v->scene->init(v->ctx, v->state, &v->params) : DG_OK;
    v->scene_ok = r == DG_OK;
    if (!v->scene_ok) {
        snprintf(v->scene_error, sizeof v->scene_error, "%s", dg_last_error());
        if (v->scene->destroy) v->scene->destroy(v->ctx, v->state);
    }
    fprintf(stderr, "scene %s on %s%s%s\n", v->scene->name, dg_profile_name(v->profile), v->scene_ok ? "" : ": ",
            v->scene_ok ? "" : v->scene_error);
}

static void changed(viewer *v) { v->controls.generation++; }

static void on_key(GLFWwindow *w, int key, int sc, int action, int mods) {
    (void)w;
    (void)sc;
    (void)mods;
    viewer *v = &g_v;
    if (key == GLFW_KEY_F) v->controls.add_fire = action != GLFW_RELEASE;
    if (action == GLFW_RELEASE) return;
    switch (key) {
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: v->quit = true; break;
    case GLFW_KEY_N: v->scene_index++; start_scene(v); break;
    case GLFW_KEY_B: v->scene_index--; start_scene(v); break;
    case GLFW_KEY_1: v->switch_profile = true; v->next_profile = DG_PROFILE_ES1; break;
    case GLFW_KEY_2: v->switch_profile = true; v->next_profile = DG_PROFILE_ES2; break;
    case GLFW_KEY_3: v->switch_profile = true; v->next_profile = DG_PROFILE_ES3; break;
    case GLFW_KEY_LEFT: v->controls.yaw -= 0.1f; break;
    case GLFW_KEY_RIGHT: v->controls.yaw += 0.1f; break;
    case GLFW_KEY_UP: v->controls.pitch += 0.1f; break;
    case GLFW_KEY_DOWN: v->controls.pitch -= 0.1f; break;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD: v->controls.zoom = (v->controls.zoom > 0 ? v->controls.zoom : 1) * 0.9f; break;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT: v->controls.zoom = (v->controls.zoom > 0 ? v->controls.zoom : 1) / 0.9f; break;
    case GLFW_KEY_I: v->controls.pressure_iterations = (v->controls.pressure_iterations ? v->controls.pressure_iterations : 20) + 10; changed(v); break;
    case GLFW_KEY_K: {
        int it = (v->controls.pressure_iterations ? v->controls.pressure_iterations : 20) - 10;
        v->controls.pressure_iterations = it < 1 ? 1 : it;
        changed(v);
        break;
    }
    case GLFW_KEY_G: {
        static const int sizes[] = {32, 64, 128, 256};
        int i = 0;
        while (i < 4 && sizes[i] != v->controls.grid_size) ++i;
        v->controls.grid_size = sizes[(i + 1) % 4];
        changed(v);
        break;
    }
    case GLFW_KEY_S: v->controls.solver = !v->controls.solver; changed(v); break;
    case GLFW_KEY_M: v->controls.fog_mode = v->controls.fog_mode % 3 + 1; changed(v); break;
    case GLFW_KEY_LEFT_BRACKET:
        v->controls.projector_fov = fmaxf(5.0f, (v->controls.projector_fov > 0 ? v->controls.projector_fov : 40) - 5);
        changed(v);
        break;
    case GLFW_KEY_RIGHT_BRACKET:
        v->controls.projector_fov = fminf(170.0f, (v->controls.projector_fov > 0 ? v->controls.projector_fov : 40) + 5);
        changed(v);
        break;
    case GLFW_KEY_SPACE: v->paused = !v->paused; break;
    case GLFW_KEY_P: v->request_shot = true; break;
    case GLFW_KEY_H: v->help = !v->help; break;
    default: break;
    }
}

static void on_button(GLFWwindow *w, int button, int action, int mods) {
    (void)mods;
    viewer *v = &g_v;
    glfwGetCursorPos(w, &v->last_x, &v->last_y);
    if (button == GLFW_MOUSE_BUTTON_LEFT) v->dragging_orbit = action == GLFW_PRESS;
    if (button == GLFW_MOUSE_BUTTON_RIGHT) v->dragging_smoke = action == GLFW_PRESS;
    v->controls.pointer_down = v->dragging_smoke;
}

static void on_cursor(GLFWwindow *w, double x, double y) {
    (void)w;
    viewer *v = &g_v;
    double dx = x - v->last_x, dy = y - v->last_y;
    v->last_x = x;
    v->last_y = y;
    if (v->dragging_orbit) {
        v->controls.yaw += (float)dx * 0.01f;
        v->controls.pitch += (float)dy * 0.01f;
    }
    v->controls.pointer_x = (float)(x / (v->width > 0 ? v->width : 1));
    v->controls.pointer_y = 1.0f - (float)(y / (v->height > 0 ? v->height : 1));
    v->controls.pointer_dx += (float)(dx / (v->width > 0 ? v->width : 1));
    v->controls.pointer_dy += (float)(-dy / (v->height > 0 ? v->height : 1));
}

static void on_scroll(GLFWwindow *w, double xo, double yo) {
    (void)w;
    (void)xo;
    viewer *v = &g_v;
    float z = v->controls.zoom > 0 ? v->controls.zoom : 1;
    v->controls.zoom = z * (float)pow(0.9, yo);
}

static void install_callbacks(viewer *v) {
    GLFWwindow *w = dg_context_native_window(v->ctx);
    glfwSetKeyCallback(w, on_key);
    glfwSetMouseButtonCallback(w, on_button);
    glfwSetCursorPosCallback(w, on_cursor);
    glfwSetScrollCallback(w, on_scroll);
}

static dg_result open_context(viewer *v) {
    dg_context_desc d;
    memset(&d, 0, sizeof d);
    d.platform = DG_PLATFORM_WINDOW;
    d.profile = v->profile;
    d.width = v->width;
    d.height = v->height;
    d.visible = true;
    d.title = "DMGL viewer";
    dg_result r = dg_context_create(&d, &v->ctx);
    if (r == DG_OK) install_callbacks(v);
    return r;
}

/* Overlay text rendered into an RGBA texture (power-of-two for ES 1.1). */
static void draw_overlay(viewer *v, const char *text) {
    const int tw = 512, th = 256, scale = 2;
    static char last[1024];
    if (v->overlay && !strcmp(last, text)) goto draw; /* unchanged: reuse the texture */
    snprintf(last, sizeof last, "%s", text);
    dg_image img;
    if (dg_image_alloc(tw, th, 4, &img) != DG_OK) return;
    static char vb[120000];
    int quads = stb_easy_font_print(4, 4, (char *)text, NULL, vb, sizeof vb);
    for (int q = 0; q < quads; ++q) {
        const float *p = (const float *)(vb + q * 64);
        int x0 = (int)p[0] * scale, y0 = (int)p[1] * scale, x1 = (int)p[8] * scale, y1 = (int)p[9] * scale;
        for (int y = y0; y < y1 && y < th; ++y)
            for (int x = x0; x < x1 && x < tw; ++x) {
                uint8_t *px = dg_image_at(&img, x, y);
                px[0] = px[1] = px[2] = px[3] = 255;
            }
    }
    /* a dark halo so the text reads on any background */
    for (int y = 1; y < th - 1; ++y)
        for (int x = 1; x < tw - 1; ++x) {
            uint8_t *px = dg_image_at(&img, x, y);
            if (px[3] == 255) continue;
            if (dg_image_at(&img, x + 1, y)[0] == 255 || dg_image_at(&img, x, y + 1)[0] == 255) px[3] = 160;
        }
    if (!v->overlay) {
        dg_texture_desc td;
        memset(&td, 0, sizeof td);
        td.wrap = DG_WRAP_CLAMP;
        dg_texture_from_image(v->ctx, &img, &td, &v->overlay);
    } else {
        /* rows bottom to top for GL */
        dg_image flipped;
        if (dg_image_alloc(tw, th, 4, &flipped) == DG_OK) {
            for (int y = 0; y < th; ++y) memcpy(dg_image_at(&flipped, 0, y), dg_image_at(&img, 0, th - 1 - y), (size_t)tw * 4);
            dg_texture_update(v->overlay, 0, flipped.pixels);
            dg_image_free(&flipped);
        }
    }
    dg_image_free(&img);
draw:
    if (v->overlay) {
        float x1 = -1.0f + 2.0f * tw / v->width, y0 = 1.0f - 2.0f * th / v->height;
        dg_draw_texture_rect(v->ctx, v->overlay, -1.0f, y0, x1, 1.0f, NULL, DG_BLEND_ALPHA);
    }
}

static void screenshot(viewer *v) {
    char path[4096];
    snprintf(path, sizeof path, "%s/viewer-%03d.png", v->shot_dir, v->shots++);
    dg_context_bind_default(v->ctx);
    if (dg_save_framebuffer_png(v->ctx, path) == DG_OK) fprintf(stderr, "saved %s\n", path);
    else fprintf(stderr, "screenshot failed: %s\n", dg_last_error());
}

int main(int argc, char **argv) {
    viewer *v = &g_v;
    v->profile = DG_PROFILE_ES3;
    v->width = 800;
    v->height = 600;
    v->shot_dir = ".";
    v->params.dt = 1.0f / 60.0f;
    v->params.asset_dir = NULL;
    v->params.controls = &v->controls;
    const char *scene = NULL;
    long max_frames = -1;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(argv[i], "--scene") && i + 1 < argc) scene = argv[++i];
        else if (!strcmp(argv[i], "--profile") && i + 1 < argc) {
            if (!dg_profile_parse(argv[++i], &v->profile) || v->profile == DG_PROFILE_DEFAULT) {
                fprintf(stderr, "dmgl-viewer: unknown profile %s\n", argv[i]);
                return 2;
            }
        } else if (!strcmp(argv[i], "--size") && i + 1 < argc) {
            if (sscanf(argv[++i], "%dx%d", &v->width, &v->height) != 2 || v->width <= 0 || v->height <= 0) return 2;
        } else if (!strcmp(argv[i], "--frames") && i + 1 < argc) max_frames = atol(argv[++i]);
        else if (!strcmp(argv[i], "--screenshot-dir") && i + 1 < argc) v->shot_dir = argv[++i];
        else if (!strcmp(argv[i], "--paused")) v->paused = true;
        else if (!strcmp(argv[i], "--assets") && i + 1 < argc) v->params.asset_dir = argv[++i];
        else {
            fprintf(stderr, "dmgl-viewer: unknown argument %s\n", argv[i]);
            usage(stderr);
            return 2;
        }
    }
    dgs_register_all();
    if (scene) {
        for (int i = 0; i < dgs_count(); ++i)
            if (!strcmp(dgs_get(i)->name, scene)) v->scene_index = i;
        if (!dgs_find(scene)) {
            fprintf(stderr, "dmgl-viewer: no scene %s (dmgl-gallery --list shows them)\n", scene);
            return 2;
        }
    }
    if (open_context(v) != DG_OK) {
        fprintf(stderr, "dmgl-viewer: %s\n", dg_last_error());
        return 1;
    }
    v->params.width = v->width;
    v->params.height = v->height;
    start_scene(v);
    long frame = 0;
    double last = dg_time_seconds();
    while (!v->quit && !dg_context_should_close(v->ctx) && (max_frames < 0 || frame < max_frames)) {
        if (v->switch_profile) {
            v->switch_profile = false;
            stop_scene(v);
            dg_texture_destroy(v->overlay);
            v->overlay = NULL;
            /* The new window opens before the old one closes: GLFW then stays
             * initialised (no glfwTerminate/glfwInit in between, which failed
             * now and then under Xvfb with "glfwInit failed"). */
            dg_context *old = v->ctx;
            dg_profile old_profile = v->profile;
            v->profile = v->next_profile;
            dg_result r = open_context(v);
            for (int attempt = 1; r != DG_OK && attempt < 5; ++attempt) { /* a busy display: try again */
                fprintf(stderr, "dmgl-viewer: %s (retrying)\n", dg_last_error());
                struct timespec pause = {0, 200 * 1000 * 1000};
                nanosleep(&pause, NULL);
                r = open_context(v);
            }
            if (r != DG_OK) { /* keep the old window rather than quitting */
                fprintf(stderr, "dmgl-viewer: cannot open %s: %s\n", dg_profile_name(v->profile), dg_last_error());
                v->ctx = old;
                v->profile = old_profile;
            } else {
                dg_context_destroy(old);
            }
            start_scene(v);
        }
        dg_context_bind_default(v->ctx);
        int w, h;
        dg_context_size(v->ctx, &w, &h);
        v->width = v->params.width = w;
        v->height = v->params.height = h;
        static int last_generation;
        if (v->controls.generation != last_generation) { /* discrete settings restart the scene */
            last_generation = v->controls.generation;
            start_scene(v);
        }
        if (v->scene_ok) {
            dg_result r = v->scene->frame(v->ctx, v->state, &v->params);
            if (r != DG_OK) {
                v->scene_ok = false;
                snprintf(v->scene_error, sizeof v->scene_error, "%s", dg_last_error());
            }
        } else {
            dg_clear(v->ctx, 0.3f, 0.05f, 0.05f, 1);
        }
        dg_context_bind_default(v->ctx);
        dg_context_finish_frame(v->ctx);
        double now = dg_time_seconds();
        v->frame_ms = 0.9 * v->frame_ms + 0.1 * (now - last) * 1000.0;
        static double shown_at;
        if (now - shown_at > 0.25) {
            v->shown_ms = v->frame_ms;
            shown_at = now;
        }
        last = now;
        if (v->request_shot) { /* without the overlay */
            v->request_shot = false;
            screenshot(v);
        }
        char text[1024];
        int n = snprintf(text, sizeof text, "%s [%s]  %.2f ms/frame (%.0f fps)\n%s\n", v->scene->name,
                         dg_profile_name(v->profile), v->shown_ms, v->shown_ms > 0 ? 1000.0 / v->shown_ms : 0.0,
                         v->scene_ok ? (v->scene->title ? v->scene->title : "") : v->scene_error);
        if (v->help && n > 0 && n < (int)sizeof text)
            snprintf(text + n, sizeof text - (size_t)n,
                     "N/B scene  1/2/3 profile  drag orbit  wheel zoom\nright-drag push smoke  F fire  I/K iterations %d\n"
                     "G grid %d  S solver %s  M fog %d  [ ] fov %.0f\nP screenshot  space pause  Q quit",
                     v->controls.pressure_iterations ? v->controls.pressure_iterations : 20,
                     v->controls.grid_size ? v->controls.grid_size : 64, v->controls.solver ? "multigrid" : "jacobi",
                     v->controls.fog_mode, v->controls.projector_fov ? v->controls.projector_fov : 40.0f);
        draw_overlay(v, text);
        dg_context_swap(v->ctx);
        v->controls.pointer_dx = v->controls.pointer_dy = 0;
        if (!v->paused) {
            v->params.frame++;
            v->params.time += v->params.dt;
        }
        ++frame;
    }
    stop_scene(v);
    dg_texture_destroy(v->overlay);
    dg_context_destroy(v->ctx);
    return 0;
}
