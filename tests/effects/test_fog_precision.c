/* Fog precision of the shipped shader under mediump. Mobile GPUs run
 * mediump as fp16 (max 65504); llvmpipe runs it as fp32 and cannot show the
 * classic failure (three.js #14736: exp2 fog computed as density^2 * d^2
 * overflows for d > 256). So this test reads the fog code of the shader
 * that ships, from the source tree at test time (found by content: the
 * file, .glsl or C string, that holds "mix(u_fog_color"), and runs it
 * through a small interpreter of the GLSL it uses in which every operation
 * is rounded to fp16, for each of the six fog variants (linear / exp / exp2,
 * depth / radial distance) out to d = 10,000. The fog factor and the fogged
 * colour must stay within 2e-3 of the exact values. The interpreter is
 * itself shown to catch the naive formulations (exp2 as d^2 first, radial
 * distance as length(p)), so the test fails if the shader text changes to a
 * precision-unsafe form. */
#include "dgtest.h"

#include <ctype.h>
#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#ifndef DMGL_SOURCE_DIR
#define DMGL_SOURCE_DIR "."
#endif

uint16_t dgi_float_to_half(float f);
float dgi_half_to_float(uint16_t h);

static double h16(double x) { return dgi_half_to_float(dgi_float_to_half((float)x)); }

/* ---- locating the shipped fog code ---------------------------------------- */

static char *read_text(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) n = 0;
    if (s) s[n] = 0;
    fclose(f);
    return s;
}

/* The concatenated contents of a C file's string literals (escapes \n \"
 * \\ \t undone), i.e. the GLSL it embeds. */
static char *c_strings(const char *src) {
    size_t n = strlen(src);
    char *out = malloc(n + 1), *o = out;
    bool in = false;
    for (const char *p = src; *p; ++p) {
        if (!in) {
            if (*p == '/' && p[1] == '*') {
                const char *e = strstr(p + 2, "*/");
                if (!e) break;
                p = e + 1;
            } else if (*p == '/' && p[1] == '/') {
                while (*p && *p != '\n') ++p;
                if (!*p) break;
            } else if (*p == '\'') {
                p += p[1] == '\\' ? 3 : 2;
            } else if (*p == '"') {
                in = true;
            }
            continue;
        }
        if (*p == '\\' && p[1]) {
            ++p;
            *o++ = *p == 'n' ? '\n' : *p == 't' ? '\t' : *p;
        } else if (*p == '"') {
            in = false;
        } else {
            *o++ = *p;
        }
    }
    *o = 0;
    return out;
}

static char *g_found[8];
static char g_found_path[8][1024];
static int g_found_count;

static void scan(const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') continue;
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        struct stat st;
        if (stat(path, &st) != 0) continue;
        if (S_ISDIR(st.st_mode)) {
            scan(path);
            continue;
        }
        const char *dot = strrchr(e->d_name, '.');
        if (!dot) continue;
        bool c = !strcmp(dot, ".c") || !strcmp(dot, ".h");
        if (!c && strcmp(dot, ".glsl") && strcmp(dot, ".frag") && strcmp(dot, ".vert")) continue;
        char *text = read_text(path);
        if (!text) continue;
        char *glsl = c ? c_strings(text) : text;
        if (c) free(text);
        if (strstr(glsl, "mix(u_fog_color") && g_found_count < 8) {
            snprintf(g_found_path[g_found_count], sizeof g_found_path[0], "%s", path);
            g_found[g_found_count++] = glsl;
        } else {
            free(glsl);
        }
    }
    closedir(d);
}

/* The fog block: from the first line naming DG_FOG_VARIANT to the end of
 * the statement that mixes in the fog colour. */
static char *fog_block(const char *glsl) {
    const char *a = strstr(glsl, "DG_FOG_VARIANT");
    const char *m = strstr(glsl, "mix(u_fog_color");
    if (!a || !m || m < a) return NULL;
    while (a > glsl && a[-1] != '\n') --a;
    const char *b = strchr(m, ';');
    if (!b) return NULL;
    size_t n = (size_t)(b + 1 - a);
    char *s = malloc(n + 1);
    memcpy(s, a, n);
    s[n] = 0;
    return s;
}

/* ---- preprocessing: #if / #elif / #else / #endif on DG_FOG_VARIANT ---- */

static const char *pp_p;
static int pp_variant;
static void pp_ws(void) {
    while (*pp_p == ' ' || *pp_p == '\t') ++pp_p;
}
static long pp_or(void);
static long pp_atom(void) {
    pp_ws();
    if (*pp_p == '(') {
        ++pp_p;
        long v = pp_or();
        pp_ws();
        if (*pp_p == ')') ++pp_p;
        return v;
    }
    if (*pp_p == '!') {
        ++pp_p;
        return !pp_atom();
    }
    if (isdigit((unsigned char)*pp_p)) return strtol(pp_p, (char **)&pp_p, 10);
    if (!strncmp(pp_p, "DG_FOG_VARIANT", 14)) {
        pp_p += 14;
        return pp_variant;
    }
    DGT_CHECK_MSG(0, "fog shader: unknown preprocessor token at '%.20s'", pp_p);
    while (*pp_p && *pp_p != '\n') ++pp_p;
    return 0;
}
static long pp_cmp(void) {
    long a = pp_atom();
    for (;;) {
        pp_ws();
        const char *ops[] = {"==", "!=", ">=", "<=", ">", "<"};
        int k = -1;
        for (int i = 0; i < 6 && k < 0; ++i)
            if (!strncmp(pp_p, ops[i], strlen(ops[i]))) k = i;
        if (k < 0) return a;
        pp_p += strlen(ops[k]);
        long b = pp_atom();
        a = k == 0 ? a == b : k == 1 ? a != b : k == 2 ? a >= b : k == 3 ? a <= b : k == 4 ? a > b : a < b;
    }
}
static long pp_and(void) {
    long a = pp_cmp();
    for (;;) {
        pp_ws();
        if (strncmp(pp_p, "&&", 2)) return a;
        pp_p += 2;
        long b = pp_cmp();
        a = a && b;
    }
}
static long pp_or(void) {
    long a = pp_and();
    for (;;) {
        pp_ws();
        if (strncmp(pp_p, "||", 2)) return a;
        pp_p += 2;
        long b = pp_and();
        a = a || b;
    }
}

/* The block's lines that are live for one variant, directives removed. */
static char *preprocess(const char *src, int variant) {
    char *out = malloc(strlen(src) + 1), *o = out;
    int depth = 0;
    bool live[16] = {true}, taken[16] = {true};
    pp_variant = variant;
    for (const char *l = src; *l;) {
        const char *e = strchr(l, '\n');
        size_t n = e ? (size_t)(e - l) : strlen(l);
        const char *t = l;
        while (*t == ' ' || *t == '\t') ++t;
        if (*t == '#') {
            if (!strncmp(t, "#if", 3) && depth < 15) {
                pp_p = t + 3;
                bool c = pp_or() != 0;
                ++depth;
                live[depth] = live[depth - 1] && c;
                taken[depth] = c;
            } else if (!strncmp(t, "#elif", 5) && depth > 0) {
                pp_p = t + 5;
                bool c = !taken[depth] && pp_or() != 0;
                live[depth] = live[depth - 1] && c;
                taken[depth] = taken[depth] || c;
            } else if (!strncmp(t, "#else", 5) && depth > 0) {
                live[depth] = live[depth - 1] && !taken[depth];
                taken[depth] = true;
            } else if (!strncmp(t, "#endif", 6) && depth > 0) {
                --depth;
            }
        } else if (live[depth]) {
            memcpy(o, l, n);
            o += n;
            *o++ = '\n';
        }
        l += n + (e ? 1 : 0);
        if (!e) break;
    }
    *o = 0;
    return out;
}

/* ---- the interpreter: float / vec3 / vec4 values, every result in fp16 -- */

typedef struct val {
    int n;
    double v[4];
} val;

typedef struct var {
    char name[32];
    val value;
} var;

static var g_vars[32];
static int g_nvars;
static const char *ip;
static bool g_err;

static val vround(val a) {
    for (int k = 0; k < a.n; ++k) a.v[k] = h16(a.v[k]);
    return a;
}
static val scalar(double x) { return (val){1, {x, 0, 0, 0}}; }
static var *lookup(const char *name) {
    for (int i = 0; i < g_nvars; ++i)
        if (!strcmp(g_vars[i].name, name)) return &g_vars[i];
    return NULL;
}
static void set_var(const char *name, val v) {
    var *x = lookup(name);
    if (!x && g_nvars < 32) {
        x = &g_vars[g_nvars++];
        snprintf(x->name, sizeof x->name, "%s", name);
    }
    if (x) x->value = v;
}
static void fail_at(const char *what) {
    if (!g_err) DGT_CHECK_MSG(0, "fog shader interpreter: %s at '%.30s'", what, ip);
    g_err = true;
}
static void ws(void) {
    while (isspace((unsigned char)*ip)) ++ip;
    while (ip[0] == '/' && ip[1] == '*') {
        const char *e = strstr(ip, "*/");
        ip = e ? e + 2 : ip + strlen(ip);
        while (isspace((unsigned char)*ip)) ++ip;
    }
}
static bool ident(char *buf, size_t n) {
    ws();
    if (!isalpha((unsigned char)*ip) && *ip != '_') return false;
    size_t k = 0;
    while ((isalnum((unsigned char)*ip) || *ip == '_') && k + 1 < n) buf[k++] = *ip++;
    buf[k] = 0;
    return true;
}
/* componentwise binary op with GLSL's scalar widening */
static val binop(val a, val b, char op) {
    int n = a.n > b.n ? a.n : b.n;
    val r = {n, {0, 0, 0, 0}};
    for (int k = 0; k < n; ++k) {
        double x = a.v[a.n == 1 ? 0 : k], y = b.v[b.n == 1 ? 0 : k];
        r.v[k] = op == '+' ? x + y : op == '-' ? x - y : op == '*' ? x * y : x / y;
    }
    return vround(r);
}
static val dot3(val a, val b) {
    /* a fp16 multiply-accumulate chain, as a mediump dot product runs */
    double s = 0;
    for (int k = 0; k < a.n; ++k) s = h16(s + h16(a.v[k] * b.v[k]));
    return scalar(s);
}
static val expr(void);
static val call(const char *fn) {
    val a[3];
    int n = 0;
    ws();
    if (*ip != '(') return fail_at("expected ("), scalar(0);
    ++ip;
    ws();
    while (*ip != ')' && n < 3 && !g_err) {
        a[n++] = expr();
        ws();
        if (*ip == ',') ++ip;
        ws();
    }
    if (*ip == ')') ++ip;
    val r = n ? a[0] : scalar(0);
    if (!strcmp(fn, "abs") && n == 1) {
        for (int k = 0; k < r.n; ++k) r.v[k] = fabs(r.v[k]);
    } else if ((!strcmp(fn, "max") || !strcmp(fn, "min")) && n == 2) {
        val b = a[1];
        r.n = a[0].n > b.n ? a[0].n : b.n;
        for (int k = 0; k < r.n; ++k) {
            double x = a[0].v[a[0].n == 1 ? 0 : k], y = b.v[b.n == 1 ? 0 : k];
            r.v[k] = fn[1] == 'a' ? fmax(x, y) : fmin(x, y);
        }
    } else if (!strcmp(fn, "exp") && n == 1) {
        for (int k = 0; k < r.n; ++k) r.v[k] = exp(r.v[k]);
    } else if (!strcmp(fn, "sqrt") && n == 1) {
        for (int k = 0; k < r.n; ++k) r.v[k] = sqrt(r.v[k]);
    } else if (!strcmp(fn, "length") && n == 1) {
        r = scalar(sqrt(dot3(a[0], a[0]).v[0]));
    } else if (!strcmp(fn, "dot") && n == 2) {
        r = dot3(a[0], a[1]);
    } else if (!strcmp(fn, "clamp") && n == 3) {
        for (int k = 0; k < r.n; ++k)
            r.v[k] = fmin(fmax(r.v[k], a[1].v[a[1].n == 1 ? 0 : k]), a[2].v[a[2].n == 1 ? 0 : k]);
    } else if (!strcmp(fn, "mix") && n == 3) {
        /* mix(x, y, a) = x + (y - x) * a, each step rounded */
        r = binop(a[0], binop(binop(a[1], a[0], '-'), a[2], '*'), '+');
    } else if ((!strcmp(fn, "vec3") || !strcmp(fn, "float")) && n >= 1) {
        r = a[0];
        if (fn[0] == 'v' && n == 3) r = (val){3, {a[0].v[0], a[1].v[0], a[2].v[0], 0}};
        else if (fn[0] == 'v' && r.n == 1) r = (val){3, {r.v[0], r.v[0], r.v[0], 0}};
    } else {
        fail_at("unsupported function");
    }
    return vround(r);
}
static val swizzle(val a) {
    while (*ip == '.') {
        ++ip;
        char s[8];
        if (!ident(s, sizeof s)) return fail_at("bad swizzle"), a;
        val r = {(int)strlen(s), {0, 0, 0, 0}};
        for (int k = 0; k < r.n; ++k) {
            const char *xyzw = "xyzw", *rgba = "rgba";
            const char *q = strchr(xyzw, s[k]);
            int c = q ? (int)(q - xyzw) : (strchr(rgba, s[k]) ? (int)(strchr(rgba, s[k]) - rgba) : -1);
            if (c < 0 || c >= a.n) return fail_at("bad swizzle"), a;
            r.v[k] = a.v[c];
        }
        a = r;
    }
    return a;
}
static val primary(void) {
    ws();
    if (*ip == '(') {
        ++ip;
        val v = expr();
        ws();
        if (*ip == ')') ++ip;
        return swizzle(v);
    }
    if (*ip == '-') {
        ++ip;
        val v = primary();
        for (int k = 0; k < v.n; ++k) v.v[k] = -v.v[k];
        return v;
    }
    if (isdigit((unsigned char)*ip) || *ip == '.') {
        char *e;
        double x = strtod(ip, &e);
        ip = e;
        return vround(scalar(x));
    }
    char name[32];
    if (!ident(name, sizeof name)) return fail_at("expected a value"), scalar(0);
    ws();
    if (*ip == '(') return swizzle(call(name));
    var *x = lookup(name);
    if (!x) return fail_at("unknown variable"), scalar(0);
    return swizzle(x->value);
}
static val term(void) {
    val a = primary();
    for (;;) {
        ws();
        if (*ip != '*' && *ip != '/') return a;
        char op = *ip++;
        a = binop(a, primary(), op);
    }
}
static val expr(void) {
    val a = term();
    for (;;) {
        ws();
        if ((*ip != '+' && *ip != '-') || g_err) return a;
        char op = *ip++;
        a = binop(a, term(), op);
    }
}

/* Run the statements: "float x = e;", "vec3 x = e;", "x = e;", "x.rgb = e;". */
static void run(const char *code) {
    ip = code;
    while (!g_err) {
        ws();
        while (*ip == '{' || *ip == '}') {
            ++ip;
            ws();
        }
        if (!*ip) break;
        char a[32], b[32];
        if (!ident(a, sizeof a)) { fail_at("expected a statement"); return; }
        bool decl = !strcmp(a, "float") || !strcmp(a, "vec3") || !strcmp(a, "vec4") || !strcmp(a, "mediump") ||
                    !strcmp(a, "highp");
        if (!strcmp(a, "mediump") || !strcmp(a, "highp")) ident(a, sizeof a);
        if (decl && !ident(b, sizeof b)) { fail_at("expected a name"); return; }
        if (!decl) snprintf(b, sizeof b, "%s", a);
        char sw[8] = "";
        ws();
        if (*ip == '.') {
            ++ip;
            ident(sw, sizeof sw);
            ws();
        }
        if (*ip != '=') { fail_at("expected ="); return; }
        ++ip;
        val v = expr();
        ws();
        if (*ip != ';') { fail_at("expected ;"); return; }
        ++ip;
        if (sw[0]) {
            var *x = lookup(b);
            if (!x) { fail_at("unknown variable"); return; }
            for (int k = 0; sw[k]; ++k) {
                const char *q = strchr("xyzwrgba", sw[k]);
                int c = q ? (int)(q - "xyzwrgba") % 4 : 0;
                x->value.v[c] = v.v[v.n == 1 ? 0 : k];
            }
        } else {
            set_var(b, v);
        }
    }
}

/* ---- the check ----------------------------------------------------------- */

/* Worst error of the fog factor and the fogged colour over d = 1 .. 10,000
 * for one variant (mode 0 linear, 1 exp, 2 exp2; radial for 3..5). */
static double worst_error(const char *block, int variant, double *worst_d) {
    char *code = preprocess(block, variant);
    int mode = variant % 3;
    bool radial = variant >= 3;
    double worst = 0;
    for (double d = 1.0; d <= 10000.0 && !g_err; d *= 1.3) {
        g_nvars = 0;
        /* the point seen at distance d: depth d along -z, off axis */
        double p[3] = {0.45 * d, -0.3 * d, -d};
        double dist = radial ? sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) : d;
        double start = 0.1 * dist, end = 2.0 * dist, density = mode == 1 ? 0.7 / dist : 0.5 / dist;
        set_var("v_eye_pos", vround((val){3, {p[0], p[1], p[2], 0}}));
        set_var("u_fog_params", vround(mode == 0 ? (val){3, {start, end, 1.0 / (end - start), 0}}
                                                 : (val){3, {density, 0, 0, 0}}));
        set_var("u_fog_color", vround((val){3, {0.5, 0.6, 0.7, 0}}));
        set_var("color", vround((val){4, {0.2, 0.4, 0.9, 1.0}}));
        run(code);
        var *f = lookup("fog_f"), *c = lookup("color");
        if (!f || !c) {
            DGT_CHECK_MSG(0, "fog shader variant %d sets no fog_f or color", variant);
            break;
        }
        double x = density * dist;
        double exact = mode == 0 ? (end - dist) / (end - start) : mode == 1 ? exp(-x) : exp(-x * x);
        exact = fmin(fmax(exact, 0.0), 1.0);
        double got = fmin(fmax(f->value.v[0], 0.0), 1.0);
        double e = fabs(got - exact);
        if (!(got == got)) e = 1.0; /* NaN */
        const double col[3] = {0.2, 0.4, 0.9}, fogc[3] = {0.5, 0.6, 0.7};
        for (int k = 0; k < 3; ++k) {
            double want = fogc[k] + (col[k] - fogc[k]) * exact, have = c->value.v[k];
            e = fmax(e, have == have ? fabs(have - want) : 1.0);
        }
        if (e > worst) worst = e, *worst_d = d;
    }
    free(code);
    return worst;
}

/* The unsafe forms, written here, through the same interpreter: the check
 * must see them fail (else it proves nothing). */
static const char *const k_naive =
    "#if DG_FOG_VARIANT >= 3\n"
    "        float fog_d = length(v_eye_pos);\n"
    "#else\n"
    "        float fog_d = abs(v_eye_pos.z);\n"
    "#endif\n"
    "#if DG_FOG_VARIANT == 0 || DG_FOG_VARIANT == 3\n"
    "        float fog_f = (u_fog_params.y - fog_d) * u_fog_params.z;\n"
    "#elif DG_FOG_VARIANT == 1 || DG_FOG_VARIANT == 4\n"
    "        float fog_f = exp(-u_fog_params.x * fog_d);\n"
    "#else\n"
    "        float fog_f = exp(-u_fog_params.x * u_fog_params.x * (fog_d * fog_d));\n"
    "#endif\n"
    "        color.rgb = mix(u_fog_color, color.rgb, clamp(fog_f, 0.0, 1.0));\n";

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    /* measured <= 5.4e-4 on every variant; bound 2e-3, a quarter of the
     * 8-bit step that the naive forms exceed a hundredfold */
    const double tol = 2e-3;
    /* the interpreter catches the naive exp2 (d^2 overflows fp16 past 256)
     * and the naive radial distance (x^2 + y^2 + z^2 overflows) */
    double wd = 0;
    double naive_exp2 = worst_error(k_naive, 2, &wd), naive_radial = worst_error(k_naive, 3, &wd);
    printf("naive forms in fp16: exp2 worst error %.3f, radial linear worst error %.3f\n", naive_exp2, naive_radial);
    DGT_CHECK_MSG(naive_exp2 > 0.1 && naive_radial > 0.1, "the fp16 interpreter does not see the naive forms fail");

    char src[1024];
    snprintf(src, sizeof src, "%s/src", DMGL_SOURCE_DIR);
    scan(src);
    /* identical copies (e.g. a .glsl and a generated embedding) count once */
    char *block = NULL;
    int distinct = 0;
    for (int i = 0; i < g_found_count; ++i) {
        char *b = fog_block(g_found[i]);
        printf("fog shader code in %s\n", g_found_path[i]);
        if (!b) continue;
        if (!block || strcmp(block, b)) ++distinct;
        if (!block) block = b;
        else free(b);
    }
    DGT_CHECK_MSG(block && distinct == 1,
                  "expected the fog shader code (\"mix(u_fog_color\" after \"DG_FOG_VARIANT\") in exactly one place under "
                  "%s, found %d distinct", src, distinct);
    for (int v = 0; v < 6 && block; ++v) {
        g_err = false;
        double worst = worst_error(block, v, &wd);
        printf("shipped fog shader, variant %d (%s, %s): worst error %.5f at d = %.0f (tol %.5f)\n", v,
               v % 3 == 0 ? "linear" : v % 3 == 1 ? "exp" : "exp2", v >= 3 ? "radial" : "depth", worst, wd, tol);
        /* measured 2.4e-4 .. 5.4e-4 (fp16 rounding of the factor and the mix) */
        DGT_CHECK_MSG(!g_err && worst <= tol, "fog variant %d loses precision in fp16: error %.4f at d = %.0f", v, worst,
                      wd);
    }
    free(block);
    for (int i = 0; i < g_found_count; ++i) free(g_found[i]);
    return dgt_end();
}
