#include "fluid/fluid3d_pool.h"

#include "core/internal.h"

#include <pthread.h>
#include <stdlib.h>

#define DGI_F3_MAX_THREADS 16

struct dgi_f3_pool {
    int threads;
    pthread_t workers[DGI_F3_MAX_THREADS];
    int worker_count;
    pthread_mutex_t lock;
    pthread_cond_t work;
    pthread_cond_t done;
    dgi_f3_task task;
    void *arg;
    int begin, end;
    unsigned long generation;
    int pending;
    int quit;
};

typedef struct worker_arg {
    dgi_f3_pool *pool;
    int index; /* 1..threads-1; the caller is 0 */
} worker_arg;

static void range_of(const dgi_f3_pool *pool, int index, int *b, int *e) {
    int n = pool->end - pool->begin;
    *b = pool->begin + (int)((long)n * index / pool->threads);
    *e = pool->begin + (int)((long)n * (index + 1) / pool->threads);
}

static void *worker_main(void *p) {
    worker_arg *wa = (worker_arg *)p;
    dgi_f3_pool *pool = wa->pool;
    int index = wa->index;
    dgi_free(wa);
    unsigned long seen = 0;
    pthread_mutex_lock(&pool->lock);
    for (;;) {
        while (!pool->quit && pool->generation == seen) pthread_cond_wait(&pool->work, &pool->lock);
        if (pool->quit) break;
        seen = pool->generation;
        int b, e;
        range_of(pool, index, &b, &e);
        dgi_f3_task task = pool->task;
        void *arg = pool->arg;
        pthread_mutex_unlock(&pool->lock);
        if (b < e) task(arg, b, e);
        pthread_mutex_lock(&pool->lock);
        if (--pool->pending == 0) pthread_cond_signal(&pool->done);
    }
    pthread_mutex_unlock(&pool->lock);
    return NULL;
}

dgi_f3_pool *dgi_f3_pool_create(int threads) {
    if (threads < 2) return NULL;
    if (threads > DGI_F3_MAX_THREADS) threads = DGI_F3_MAX_THREADS;
    dgi_f3_pool *pool = (dgi_f3_pool *)dgi_calloc(1, sizeof *pool);
    if (!pool) return NULL;
    pool->threads = threads;
    pthread_mutex_init(&pool->lock, NULL);
    pthread_cond_init(&pool->work, NULL);
    pthread_cond_init(&pool->done, NULL);
    for (int i = 1; i < threads; i++) {
        worker_arg *wa = (worker_arg *)dgi_malloc(sizeof *wa);
        if (!wa) break;
        wa->pool = pool;
        wa->index = i;
        if (pthread_create(&pool->workers[pool->worker_count], NULL, worker_main, wa) != 0) {
            dgi_free(wa);
            break;
        }
        pool->worker_count++;
    }
    if (pool->worker_count != threads - 1) {
        dgi_f3_pool_destroy(pool);
        return NULL;
    }
    return pool;
}

void dgi_f3_pool_destroy(dgi_f3_pool *pool) {
    if (!pool) return;
    pthread_mutex_lock(&pool->lock);
    pool->quit = 1;
    pthread_cond_broadcast(&pool->work);
    pthread_mutex_unlock(&pool->lock);
    for (int i = 0; i < pool->worker_count; i++) pthread_join(pool->workers[i], NULL);
    pthread_cond_destroy(&pool->done);
    pthread_cond_destroy(&pool->work);
    pthread_mutex_destroy(&pool->lock);
    dgi_free(pool);
}

int dgi_f3_pool_threads(const dgi_f3_pool *pool) { return pool ? pool->threads : 1; }

void dgi_f3_pool_run(dgi_f3_pool *pool, dgi_f3_task task, void *arg, int begin, int end) {
    if (!pool || end - begin < 2) {
        if (begin < end) task(arg, begin, end);
        return;
    }
    pthread_mutex_lock(&pool->lock);
    pool->task = task;
    pool->arg = arg;
    pool->begin = begin;
    pool->end = end;
    pool->pending = pool->threads - 1;
    pool->generation++;
    pthread_cond_broadcast(&pool->work);
    pthread_mutex_unlock(&pool->lock);
    int b, e;
    range_of(pool, 0, &b, &e);
    if (b < e) task(arg, b, e);
    pthread_mutex_lock(&pool->lock);
    while (pool->pending > 0) pthread_cond_wait(&pool->done, &pool->lock);
    pthread_mutex_unlock(&pool->lock);
}
