/**
 * @file lasmap/output.h
 * @brief How liblasmap writes files, and how a program writes several of
 *        them all-or-nothing and cleans up when it is killed.
 *
 * Every writer of the library makes a regular file (or a missing one)
 * under a temporary name `PATH.tmp-XXXXXX` beside it and renames it over
 * PATH only when the whole file is written, so a failure keeps the
 * previous file. A symbolic link to a regular file keeps the link; the
 * file it points to is replaced. Anything else — a device such as
 * /dev/null, a FIFO, a descriptor such as /dev/stdout — is never
 * replaced: it is written directly (or, for formats that need a seekable
 * or named file, copied into from a temporary file in $TMPDIR at the
 * end).
 *
 * The library installs no signal handler. A program that wants its
 * temporaries gone when interrupted calls lm_output_remove_temporaries()
 * from its own SIGINT/SIGTERM handler (it is async-signal-safe).
 */
#ifndef LASMAP_OUTPUT_H
#define LASMAP_OUTPUT_H

#include "lasmap/common.h"

LM_BEGIN_DECL

/**
 * Check, without writing anything, that @p path could be written: for a
 * regular or missing file, that its directory exists and a file can be
 * created there; for anything else, that it is not a directory and is
 * writable. Call it for every output before a long computation.
 * @return 0, LM_EINVAL (no path) or LM_EIO (detail: "PATH: reason")
 */
LM_EXTERN(int) lm_output_check(const char *path);

/** A set of files written together; see lm_output_batch_new(). */
typedef struct lm_output_batch lm_output_batch;

/**
 * Start holding this thread's outputs: from now until
 * lm_output_batch_commit() or lm_output_batch_free(), every file a
 * liblasmap writer called on this thread finishes is kept under its
 * temporary name instead of being renamed into place. Only one batch
 * may be open per thread.
 * @return 0, LM_EINVAL (a batch is already open), LM_ENOMEM
 */
LM_EXTERN(int) lm_output_batch_new(lm_output_batch **out);

/**
 * Rename every held file into place, in the order they were written,
 * and stop holding. Should a rename fail, the files not renamed yet are
 * removed; those already renamed stay (only a failing disk makes a
 * rename fail once its directory was writable).
 * @return 0 or LM_EIO (detail: the file that failed)
 */
LM_EXTERN(int) lm_output_batch_commit(lm_output_batch *b);

/** Remove the held files not committed, stop holding, free @p b. */
LM_EXTERN(void) lm_output_batch_free(lm_output_batch *b);

/**
 * Unlink every temporary file the library has open or holds, in any
 * thread. Async-signal-safe: meant for a SIGINT/SIGTERM handler (then
 * re-raise the signal) or an atexit() hook; a program that carries on
 * afterwards finds its writers failing at commit.
 */
LM_EXTERN(void) lm_output_remove_temporaries(void);

LM_END_DECL

#endif
