#include "dgtest.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static int g_passed, g_failed;
static const char *g_profile;
static const char *g_name = "test";

void dgt_begin(int argc, char **argv) {
    g_passed = g_failed = 0;
    if (argc > 0 && argv[0]) {
        const char *slash = strrchr(argv[0], '/');
        g_name = slash ? slash + 1 : argv[0];
    }
    for (int i = 1; i < argc; ++i)
        if (!strcmp(argv[i], "--profile") && i + 1 < argc) g_profile = argv[++i];
}

const char *dgt_profile_name(void) { return g_profile; }

void dgt_record(int ok, const char *file, int line, const char *fmt, ...) {
    if (ok) {
        ++g_passed;
        return;
    }
    ++g_failed;
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s:%d: FAIL [%s%s%s]: ", file, line, g_name, g_profile ? " " : "",
            g_profile ? g_profile : "");
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

int dgt_end(void) {
    printf("%s%s%s: %d passed, %d failed\n", g_name, g_profile ? " " : "", g_profile ? g_profile : "",
           g_passed, g_failed);
    return g_failed ? 1 : (g_passed ? 0 : 1);
}

const char *dgt_out_dir(void) {
    const char *d = getenv("DMGL_TEST_OUT");
    return d && *d ? d : "test-out";
}

static const char *join(const char *env, const char *fallback, const char *rel) {
    static char buf[2][4096];
    static int which;
    const char *base = getenv(env);
    which ^= 1;
    snprintf(buf[which], sizeof buf[which], "%s/%s", base && *base ? base : fallback, rel);
    return buf[which];
}

const char *dgt_shared_path(const char *rel) { return join("DMGL_SHARED_DIR", "../shared", rel); }
const char *dgt_reference_path(const char *rel) { return join("DMGL_REFERENCE_DIR", "tests/reference", rel); }
