/* The access token: read from a file, compared in constant time, never
 * logged. */
#ifndef LMD_TOKEN_H
#define LMD_TOKEN_H

#include <stddef.h>

/* Longest token accepted (bytes). */
#define LMD_TOKEN_MAX 256

/* Read the token: the file's first line, without its newline, 16 to
 * LMD_TOKEN_MAX bytes. Returns 0, or -1 with a message in @p err (which
 * never holds the token). Sets *@p world_readable (may be NULL) when
 * every user may read the file. */
int lmd_token_load(char *out, size_t outlen, const char *path, char *err, size_t errlen,
		   int *world_readable);

/* 1 if @p given (@p n bytes) is @p token, else 0, in a time that depends
 * only on @p n and the token's length. */
int lmd_token_equal(const char *token, const void *given, size_t n);

#endif
