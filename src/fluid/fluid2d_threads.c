/* A tiny persistent thread pool for the CPU engine: the caller is thread 0,
 * workers sleep on a condition variable between tasks, tasks may contain
 * barriers (one per Jacobi sweep). */
#define _POSIX_C_SOURCE 200809L
#include "fluid/fluid2d_internal.h"

#include <pthread.h>

#define POOL_MAX 16

struct dgi_f2_pool {
    int threads;
    pthread_t tid[POOL_MAX];
    pthread_mutex_t lock;
    pthread_cond_t wake, done;
    pthread_barrier_t barrier;
    unsigned long generation;
    int pending;
    bool quit;
    dgi_f2_task task;
    void *arg;
};

typedef struct worker_arg {
    dgi_f2_pool *pool;
    int index;
} worker_arg;

static worker_arg g_args[POOL_MAX * 64];
static pthread_mutex_t g_args_lock = PTHREAD_MUTEX_INITIALIZER;

static void *worker(void *p) {
    worker_arg *wa = p;
    dgi_f2_pool *pool = wa->pool;
    int index = wa->index;
    unsigned long seen = 0;
    for (;;) {
        pthread_mutex_lock(&pool->lock);
        while (!pool->quit && pool->generation == seen) pthread_cond_wait(&pool->wake, &pool->lock);
        if (pool->quit) {
            pthread_mutex_unlock(&pool->lock);
            return NULL;
        }
        seen = pool->generation;
        dgi_f2_task task = pool->task;
        void *arg = pool->arg;
        pthread_mutex_unlock(&pool->lock);
        task(arg, index, pool->threads);
        pthread_mutex_lock(&pool->lock);
        if (--pool->pending == 0) pthread_cond_signal(&pool->done);
        pthread_mutex_unlock(&pool->lock);
    }
}

dg_result dgi_f2_pool_create(int threads, dgi_f2_pool **out) {
    *out = NULL;
    if (threads < 1) threads = 1;
    if (threads > POOL_MAX) threads = POOL_MAX;
    dgi_f2_pool *pool = dgi_calloc(1, sizeof *pool);
    if (!pool) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "fluid2d: out of memory for the thread pool");
    pool->threads = threads;
    pthread_mutex_init(&pool->lock, NULL);
    pthread_cond_init(&pool->wake, NULL);
    pthread_cond_init(&pool->done, NULL);
    pthread_barrier_init(&pool->barrier, NULL, (unsigned)threads);
    for (int i = 1; i < threads; ++i) {
        /* Worker arguments live in a static table so that a thread never
         * reads freed memory; slots are claimed under a lock. */
        worker_arg *wa = NULL;
        pthread_mutex_lock(&g_args_lock);
        for (size_t k = 0; k < sizeof g_args / sizeof g_args[0]; ++k)
            if (!g_args[k].pool) {
                wa = &g_args[k];
                wa->pool = pool;
                wa->index = i;
                break;
            }
        pthread_mutex_unlock(&g_args_lock);
        if (!wa || pthread_create(&pool->tid[i], NULL, worker, wa) != 0) {
            if (wa) {
                pthread_mutex_lock(&g_args_lock);
                wa->pool = NULL;
                pthread_mutex_unlock(&g_args_lock);
            }
            /* Run with the threads started so far. */
            pthread_barrier_destroy(&pool->barrier);
            pthread_barrier_init(&pool->barrier, NULL, (unsigned)i);
            pool->threads = i;
            dgi_log(DG_LOG_WARN, "fluid2d: could not start thread %d, running with %d", i, i);
            break;
        }
    }
    *out = pool;
    return DG_OK;
}

void dgi_f2_pool_destroy(dgi_f2_pool *pool) {
    if (!pool) return;
    pthread_mutex_lock(&pool->lock);
    pool->quit = true;
    pthread_cond_broadcast(&pool->wake);
    pthread_mutex_unlock(&pool->lock);
    for (int i = 1; i < pool->threads; ++i) pthread_join(pool->tid[i], NULL);
    pthread_mutex_lock(&g_args_lock);
    for (size_t k = 0; k < sizeof g_args / sizeof g_args[0]; ++k)
        if (g_args[k].pool == pool) g_args[k].pool = NULL;
    pthread_mutex_unlock(&g_args_lock);
    pthread_barrier_destroy(&pool->barrier);
    pthread_cond_destroy(&pool->wake);
    pthread_cond_destroy(&pool->done);
    pthread_mutex_destroy(&pool->lock);
    dgi_free(pool);
}

int dgi_f2_pool_threads(const dgi_f2_pool *pool) { return pool ? pool->threads : 1; }

void dgi_f2_pool_run(dgi_f2_pool *pool, dgi_f2_task fn, void *arg) {
    if (!pool || pool->threads <= 1) {
        fn(arg, 0, 1);
        return;
    }
    pthread_mutex_lock(&pool->lock);
    pool->task = fn;
    pool->arg = arg;
    pool->pending = pool->threads - 1;
    pool->generation++;
    pthread_cond_broadcast(&pool->wake);
    pthread_mutex_unlock(&pool->lock);
    fn(arg, 0, pool->threads);
    pthread_mutex_lock(&pool->lock);
    while (pool->pending > 0) pthread_cond_wait(&pool->done, &pool->lock);
    pthread_mutex_unlock(&pool->lock);
}

void dgi_f2_pool_barrier(dgi_f2_pool *pool) {
    if (pool && pool->threads > 1) pthread_barrier_wait(&pool->barrier);
}
