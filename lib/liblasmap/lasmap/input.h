/**
 * @file lasmap/input.h
 * @brief Inputs that may be pipes: the readers of liblasmap look at a
 *        file's first bytes, read some formats in two places at once and
 *        rewind others, so a pipe, /dev/stdin or a FIFO is read once,
 *        whole, into an unlinked temporary file in $TMPDIR (or /tmp), and
 *        read from there. The readers do this themselves; a program that
 *        opens an input more than once (to tell its type, say) does it
 *        with lm_input_open().
 */
#ifndef LASMAP_INPUT_H
#define LASMAP_INPUT_H

#include "lasmap/common.h"

LM_BEGIN_DECL

/** An input that can be opened again; see lm_input_open(). */
typedef struct lm_input lm_input;

/**
 * Make @p path readable more than once: a regular file stays itself,
 * anything else is copied (the copy goes when the object is freed).
 * @return 0, LM_EINVAL, LM_ENOMEM or LM_EIO (missing, a directory,
 *         unreadable, no room for the copy)
 */
LM_EXTERN(int) lm_input_open(lm_input **out, const char *path);

/** The name to open: the path given, or the copy's /proc/self/fd name. */
LM_EXTERN(const char *) lm_input_path(const lm_input *in);

/** Drop the copy, if any. */
LM_EXTERN(void) lm_input_free(lm_input *in);

LM_END_DECL

#endif
