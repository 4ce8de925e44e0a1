/* Picking a pipeline's ops table at creation (docs/architecture.md, the
 * dispatch rule). The one place outside the backends that knows whether the
 * ES 1.1 backend was built: DGI_FIXED_OPS(table) is &table with it and NULL
 * without it, where no context is ever on the fixed backend, so an effect's
 * <name>.c names its fixed table without an #if and without a link error. */
#ifndef DMGL_BACKEND_OPS_H
#define DMGL_BACKEND_OPS_H

#include <stddef.h>

#if defined(DMGL_HAVE_FIXED)
#define DGI_FIXED_OPS(table) (&(table))
#else
#define DGI_FIXED_OPS(table) NULL
#endif

#endif
