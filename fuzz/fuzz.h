/* Shared by the fuzz targets: the readers take paths, so a target hands
 * them its input as an anonymous in-memory file opened by path; nothing
 * outside the input is read. Not installed. */
#ifndef LM_FUZZ_H
#define LM_FUZZ_H

#include <stddef.h>
#include <stdint.h>

/* A target's entry point: FUZZ_ENTRY(NAME) { ... return 0; }. Built for
 * libFuzzer it is LLVMFuzzerTestOneInput; built into the replay program
 * (FUZZ_REPLAY), which links every target, fuzz_entry_NAME. */
#ifdef FUZZ_REPLAY
#define FUZZ_ENTRY(name) int fuzz_entry_##name(const uint8_t *data, size_t size)
#define FUZZ_TARGET(name) FUZZ_ENTRY(name);
#include "targets.h"
#undef FUZZ_TARGET
#else
#define FUZZ_ENTRY(name) int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
#endif

/* A file holding the bytes, as "/proc/self/fd/N" in path: a memfd, so the
 * readers open, reopen and seek it as a regular file.
 * @return its descriptor (give it to fuzz_file_close()), or -1 */
int fuzz_file(char path[static 32], const void *data, size_t size);
void fuzz_file_close(int fd);

/* Split the input at the first FUZZ_SEP: the part before it in *a (its
 * length returned), the rest in *rest / *nrest; without a separator,
 * everything is the first part and *rest is NULL. */
#define FUZZ_SEP "\n%%\n"
size_t fuzz_split(const uint8_t *data, size_t size, const uint8_t **rest,
		  size_t *nrest);

#endif
