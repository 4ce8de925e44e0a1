#include "core/internal.h"

#include <stdio.h>
#include <string.h>

#if defined(_MSC_VER)
#define DGI_THREAD_LOCAL __declspec(thread)
#else
#define DGI_THREAD_LOCAL _Thread_local
#endif

static DGI_THREAD_LOCAL char g_last_message[1024];
static DGI_THREAD_LOCAL dg_result g_last_code = DG_OK;

static dg_log_fn g_log_fn = NULL;
static void *g_log_user = NULL;
static dg_log_level g_log_min = DG_LOG_WARN;
static int g_log_env_read = 0;
static int g_log_off = 0;

static void read_log_env(void) {
    if (g_log_env_read) return;
    g_log_env_read = 1;
    const char *env = getenv("DMGL_LOG");
    if (!env) return;
    if (!strcmp(env, "debug")) g_log_min = DG_LOG_DEBUG;
    else if (!strcmp(env, "info")) g_log_min = DG_LOG_INFO;
    else if (!strcmp(env, "warn")) g_log_min = DG_LOG_WARN;
    else if (!strcmp(env, "error")) g_log_min = DG_LOG_ERROR;
    else if (!strcmp(env, "off")) g_log_off = 1;
}

static const char *level_name(dg_log_level level) {
    switch (level) {
    case DG_LOG_DEBUG: return "debug";
    case DG_LOG_INFO: return "info";
    case DG_LOG_WARN: return "warning";
    default: return "error";
    }
}

/* Set while this thread runs the application's log callback: a callback may
 * call DMGL, and a failure in there is recorded (dg_last_error) but not sent
 * to the callback again, which would recurse without end. */
static DGI_THREAD_LOCAL int g_in_callback;

static void emit(dg_log_level level, const char *msg) {
    read_log_env();
    if (level < g_log_min) return;
    if (g_log_fn && !g_in_callback) {
        g_in_callback = 1;
        g_log_fn(level, msg, g_log_user);
        g_in_callback = 0;
    } else if (!g_log_fn && !g_log_off) {
        fprintf(stderr, "dmgl %s: %s\n", level_name(level), msg);
    }
}

dg_result dgi_fail(dg_result code, const char *fmt, ...) {
    /* Formatted apart from g_last_message: the callback may raise errors of
     * its own that overwrite it while it still reads `msg`. */
    char msg[sizeof g_last_message];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    memcpy(g_last_message, msg, sizeof msg);
    g_last_code = code;
    emit(DG_LOG_ERROR, msg);
    if (!g_in_callback) { /* the error of this call is the last one, whatever the callback did */
        memcpy(g_last_message, msg, sizeof msg);
        g_last_code = code;
    }
    return code;
}

void dgi_log(dg_log_level level, const char *fmt, ...) {
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    emit(level, buf);
}

const char *dg_last_error(void) { return g_last_message; }
dg_result dg_last_error_code(void) { return g_last_code; }

void dg_clear_error(void) {
    g_last_message[0] = '\0';
    g_last_code = DG_OK;
}

void dg_set_log_callback(dg_log_fn fn, void *user, dg_log_level min_level) {
    read_log_env();
    g_log_fn = fn;
    g_log_user = user;
    g_log_min = min_level;
}

const char *dg_result_string(dg_result r) {
    switch (r) {
    case DG_OK: return "DG_OK";
    case DG_ERR_INVALID_ARGUMENT: return "DG_ERR_INVALID_ARGUMENT";
    case DG_ERR_UNSUPPORTED: return "DG_ERR_UNSUPPORTED";
    case DG_ERR_OUT_OF_MEMORY: return "DG_ERR_OUT_OF_MEMORY";
    case DG_ERR_IO: return "DG_ERR_IO";
    case DG_ERR_FORMAT: return "DG_ERR_FORMAT";
    case DG_ERR_GL: return "DG_ERR_GL";
    case DG_ERR_NO_CONTEXT: return "DG_ERR_NO_CONTEXT";
    case DG_ERR_STATE: return "DG_ERR_STATE";
    case DG_ERR_CONTEXT_LOST: return "DG_ERR_CONTEXT_LOST";
    }
    return "DG_ERR_UNKNOWN";
}

const char *dg_version(void) { return "0.1.0"; }
