/* The PCA file: a 64-byte header, then the original's sections in its
 * order (mean, feature_vector, final_data) and ours (eigenvalues, poses,
 * world), each named, sized and checksummed; little-endian throughout
 * (docs/formats.md). */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <zlib.h>

#include "lasmap/errors.h"
#include "lm-io.h"
#include "lm-le.h"
#include "pca-private.h"

enum {
	HEADER_SIZE = 64,
	FORMAT_VERSION = 1,
	NAME_SIZE = 16,
	SECTION_OVERHEAD = NAME_SIZE + 8 + 4, /* name, length, CRC */
	MAX_WORLD_PATH = 4096,
	CHUNK = 1 << 20
};

static const char magic[8] = { 'L', 'M', 'P', 'C', 'A', 'E', 'N', 'V' };

/* ------------------------------------------------------- byte order */


static uLong crc_update(uLong crc, const unsigned char *p, size_t n)
{
	while (n > 0) {
		uInt part = n > (1u << 30) ? (1u << 30) : (uInt)n;

		crc = crc32(crc, p, part);
		p += part;
		n -= part;
	}
	return crc;
}

/* ----------------------------------------------------------- writer */

typedef struct writer {
	lm__wfile out;
	unsigned char *buf; /* CHUNK bytes */
	uLong crc;
	int failed;
} writer;

static void w_bytes(writer *w, const void *p, size_t n)
{
	if (!w->failed && n > 0 && fwrite(p, 1, n, w->out.f) != n)
		w->failed = errno ? errno : EIO;
}

static void w_section_start(writer *w, const char *name, uint64_t len)
{
	unsigned char h[NAME_SIZE + 8];

	memset(h, 0, sizeof(h));
	memcpy(h, name, strlen(name));
	lm__put_u64(h + NAME_SIZE, len);
	w_bytes(w, h, sizeof(h));
	w->crc = crc32(0L, Z_NULL, 0);
}

static void w_payload(writer *w, const unsigned char *p, size_t n)
{
	w->crc = crc_update(w->crc, p, n);
	w_bytes(w, p, n);
}

static void w_section_end(writer *w)
{
	unsigned char c[4];

	lm__put_u32(c, (uint32_t)w->crc);
	w_bytes(w, c, sizeof(c));
}

static void w_floats(writer *w, const char *name, const float *v, size_t n)
{
	size_t per = CHUNK / 4, done;

	w_section_start(w, name, (uint64_t)n * 4);
	for (done = 0; done < n; done += per) {
		size_t take = n - done < per ? n - done : per;

		lm__put_f32s(w->buf, v + done, take);
		w_payload(w, w->buf, take * 4);
	}
	w_section_end(w);
}

static void w_poses(writer *w, const lm_pose *p, size_t m)
{
	size_t per = CHUNK / 24, done, i;

	w_section_start(w, "poses", (uint64_t)m * 24);
	for (done = 0; done < m; done += per) {
		size_t take = m - done < per ? m - done : per;

		for (i = 0; i < take; i++) {
			lm__put_f64(w->buf + 24 * i, p[done + i].x);
			lm__put_f64(w->buf + 24 * i + 8, p[done + i].y);
			lm__put_f64(w->buf + 24 * i + 16, p[done + i].theta);
		}
		w_payload(w, w->buf, take * 24);
	}
	w_section_end(w);
}

static void w_world(writer *w, const lm_pca *p)
{
	size_t len = p->world_path ? strlen(p->world_path) : 0;
	unsigned char h[8];

	w_section_start(w, "world", 8 + (uint64_t)len);
	lm__put_u32(h, p->world_path ? p->world_crc : 0);
	lm__put_u32(h + 4, (uint32_t)len);
	w_payload(w, h, sizeof(h));
	w_payload(w, (const unsigned char *)(p->world_path ? p->world_path : ""), len);
	w_section_end(w);
}

int lm_pca_save(const lm_pca *p, const char *path)
{
	unsigned char h[HEADER_SIZE];
	writer w;
	int rc;

	if (!p || !path)
		return lm_error_set(LM_EINVAL, "no PCA or path given");
	if (p->world_path && strlen(p->world_path) > MAX_WORLD_PATH)
		return lm_error_set(LM_EINVAL, "the world path is longer than %d bytes",
				    MAX_WORLD_PATH);
	memset(&w, 0, sizeof(w));
	w.buf = malloc(CHUNK);
	if (!w.buf)
		return lm_error_set(LM_ENOMEM, "%s: out of memory", path);
	if ((rc = lm__wfile_open(&w.out, path)) < 0) {
		free(w.buf);
		return rc;
	}
	setvbuf(w.out.f, NULL, _IOFBF, CHUNK);
	memset(h, 0, sizeof(h));
	memcpy(h, magic, sizeof(magic));
	lm__put_u32(h + 8, FORMAT_VERSION);
	lm__put_u32(h + 12, HEADER_SIZE);
	lm__put_u32(h + 16, (uint32_t)p->n);
	lm__put_u32(h + 20, (uint32_t)p->k);
	lm__put_u64(h + 24, p->m);
	lm__put_f64(h + 32, p->geom.start_angle);
	lm__put_f64(h + 40, p->geom.step);
	lm__put_f64(h + 48, p->geom.max_range);
	lm__put_u32(h + 56, 0);
	lm__put_u32(h + 60, (uint32_t)crc32(0L, h, 60));
	w_bytes(&w, h, sizeof(h));
	w_floats(&w, "mean", p->mean, p->n);
	w_floats(&w, "feature_vector", p->feature, p->k * p->n);
	w_floats(&w, "final_data", p->final_data, p->k * p->m);
	w_floats(&w, "eigenvalues", p->eigenvalues, p->n);
	w_poses(&w, p->poses, p->m);
	w_world(&w, p);
	free(w.buf);
	if (w.failed) {
		rc = lm_error_set(LM_EIO, "%s: %s", path, strerror(w.failed));
		lm__wfile_abort(&w.out);
		return rc;
	}
	return lm__wfile_commit(&w.out);
}

/* ----------------------------------------------------------- reader */

typedef struct reader {
	FILE *f;
	const char *path;
	uint64_t off;       /* offset of the next byte */
	uint64_t size;      /* file size */
	unsigned char *buf; /* CHUNK bytes */
	const char *section;
	uint64_t payload;   /* offset of the current section's payload */
	uint64_t len;       /* its length */
	uLong crc;
} reader;

static int r_bytes(reader *r, void *p, size_t n)
{
	size_t got = fread(p, 1, n, r->f);

	if (got != n) {
		if (ferror(r->f))
			return lm_error_set(LM_EIO, "%s: offset %llu: %s", r->path,
					    (unsigned long long)(r->off + got),
					    strerror(errno));
		return lm_error_set(LM_EFORMAT, "%s: offset %llu: file truncated%s%s",
				    r->path, (unsigned long long)(r->off + got),
				    r->section ? " in section " : "",
				    r->section ? r->section : "");
	}
	r->off += n;
	return 0;
}

/* Printable form of a section name read from a file. */
static void show_name(char *out, const unsigned char *name)
{
	size_t i;

	for (i = 0; i < NAME_SIZE && name[i]; i++)
		out[i] = name[i] >= 0x20 && name[i] < 0x7f ? (char)name[i] : '?';
	out[i] = '\0';
}

static int r_section_start(reader *r, const char *name, uint64_t len)
{
	unsigned char h[NAME_SIZE + 8], want[NAME_SIZE];
	char shown[NAME_SIZE + 1];
	uint64_t at = r->off, got;
	int rc;

	r->section = NULL;
	if ((rc = r_bytes(r, h, sizeof(h))) < 0)
		return rc;
	memset(want, 0, sizeof(want));
	memcpy(want, name, strlen(name));
	if (memcmp(h, want, NAME_SIZE) != 0) {
		show_name(shown, h);
		return lm_error_set(LM_EFORMAT,
				    "%s: offset %llu: expected section '%s', found '%s'",
				    r->path, (unsigned long long)at, name, shown);
	}
	got = lm__get_u64(h + NAME_SIZE);
	if (len != UINT64_MAX && got != len)
		return lm_error_set(LM_EFORMAT,
				    "%s: offset %llu: section %s holds %llu bytes, the header implies %llu",
				    r->path, (unsigned long long)(at + NAME_SIZE), name,
				    (unsigned long long)got, (unsigned long long)len);
	r->section = name;
	r->len = got;
	r->payload = r->off;
	r->crc = crc32(0L, Z_NULL, 0);
	return 0;
}

static int r_payload(reader *r, unsigned char *p, size_t n)
{
	int rc = r_bytes(r, p, n);

	if (rc == 0)
		r->crc = crc_update(r->crc, p, n);
	return rc;
}

static int r_section_end(reader *r)
{
	unsigned char c[4];
	uint32_t stored;
	int rc;

	if ((rc = r_bytes(r, c, sizeof(c))) < 0)
		return rc;
	stored = lm__get_u32(c);
	if (stored != (uint32_t)r->crc)
		return lm_error_set(LM_ECORRUPT,
				    "%s: offset %llu: %s: checksum mismatch (stored %08x, computed %08x)",
				    r->path, (unsigned long long)(r->payload - NAME_SIZE - 8),
				    r->section, (unsigned)stored, (unsigned)r->crc);
	r->section = NULL;
	return 0;
}

/* A float section into v; the values are checked only after the
 * checksum, so that a corrupt file is called corrupt, not strange. */
static int r_floats(reader *r, const char *name, float *v, size_t n)
{
	size_t per = CHUNK / 4, done, i;
	int rc;

	if ((rc = r_section_start(r, name, (uint64_t)n * 4)) < 0)
		return rc;
	for (done = 0; done < n; done += per) {
		size_t take = n - done < per ? n - done : per;

		if ((rc = r_payload(r, r->buf, take * 4)) < 0)
			return rc;
		lm__get_f32s(v + done, r->buf, take);
	}
	if ((rc = r_section_end(r)) < 0)
		return rc;
	for (i = 0; i < n; i++)
		if (!isfinite(v[i]))
			return lm_error_set(LM_ECORRUPT,
					    "%s: offset %llu: %s: value %zu is not finite",
					    r->path,
					    (unsigned long long)(r->off - 4 - 4 * (uint64_t)(n - i)),
					    name, i);
	return 0;
}

static int r_poses(reader *r, lm_pose *p, size_t m)
{
	size_t per = CHUNK / 24, done, i;
	int rc;

	if ((rc = r_section_start(r, "poses", (uint64_t)m * 24)) < 0)
		return rc;
	for (done = 0; done < m; done += per) {
		size_t take = m - done < per ? m - done : per;

		if ((rc = r_payload(r, r->buf, take * 24)) < 0)
			return rc;
		for (i = 0; i < take; i++) {
			p[done + i].x = lm__get_f64(r->buf + 24 * i);
			p[done + i].y = lm__get_f64(r->buf + 24 * i + 8);
			p[done + i].theta = lm__get_f64(r->buf + 24 * i + 16);
		}
	}
	if ((rc = r_section_end(r)) < 0)
		return rc;
	for (i = 0; i < m; i++)
		if (!isfinite(p[i].x) || !isfinite(p[i].y) || !isfinite(p[i].theta))
			return lm_error_set(LM_ECORRUPT,
					    "%s: offset %llu: poses: pose %zu is not finite",
					    r->path,
					    (unsigned long long)(r->off - 4 - 24 * (uint64_t)(m - i)),
					    i);
	return 0;
}

static int r_world(reader *r, lm_pca *p)
{
	unsigned char h[8];
	uint64_t at = r->off, left;
	uint32_t crc, len;
	int rc;

	if ((rc = r_section_start(r, "world", UINT64_MAX)) < 0)
		return rc;
	if ((rc = r_payload(r, h, sizeof(h))) < 0)
		return rc;
	crc = lm__get_u32(h);
	len = lm__get_u32(h + 4);
	left = r->size >= r->off ? r->size - r->off : 0;
	if (len > MAX_WORLD_PATH || r->len != 8ull + len)
		return lm_error_set(LM_EFORMAT,
				    "%s: offset %llu: world: a path of %u bytes in a section of %llu",
				    r->path, (unsigned long long)(at + NAME_SIZE + 8 + 4),
				    (unsigned)len, (unsigned long long)r->len);
	/* The path and the checksum end the file. */
	if (left < len + 4ull)
		return lm_error_set(LM_EFORMAT, "%s: offset %llu: file truncated in section world",
				    r->path, (unsigned long long)r->size);
	if (left > len + 4ull)
		return lm_error_set(LM_EFORMAT,
				    "%s: offset %llu: %llu bytes left after the last section",
				    r->path, (unsigned long long)(r->off + len + 4),
				    (unsigned long long)(left - len - 4));
	if (len > 0) {
		p->world_path = malloc((size_t)len + 1);
		if (!p->world_path)
			return lm_error_set(LM_ENOMEM, "out of memory");
		if ((rc = r_payload(r, (unsigned char *)p->world_path, len)) < 0)
			return rc;
		p->world_path[len] = '\0';
		p->world_crc = crc;
	}
	if ((rc = r_section_end(r)) < 0)
		return rc;
	if (p->world_path && strlen(p->world_path) != len)
		return lm_error_set(LM_ECORRUPT, "%s: offset %llu: world: the path holds a NUL byte",
				    r->path, (unsigned long long)(at + NAME_SIZE + 16));
	return 0;
}

/* The header's fields, checked; sizes computed without overflow. */
static int r_header(reader *r, lm_scanset_info *g, size_t *k)
{
	unsigned char h[HEADER_SIZE];
	uint32_t version, hsize, n, kk, flags;
	uint64_t m, need, per_scan;
	int rc;

	if (r->size < sizeof(magic) || (rc = r_bytes(r, h, sizeof(magic))) < 0 ||
	    memcmp(h, magic, sizeof(magic)) != 0)
		return lm_error_set(LM_EFORMAT, "%s: offset 0: not a LasMap PCA file",
				    r->path);
	if ((rc = r_bytes(r, h + 8, HEADER_SIZE - 8)) < 0)
		return lm_error_set(LM_EFORMAT, "%s: offset %llu: truncated header",
				    r->path, (unsigned long long)r->size);
	version = lm__get_u32(h + 8);
	if (version != FORMAT_VERSION)
		return lm_error_set(version > FORMAT_VERSION ? LM_EUNSUPPORTED : LM_EFORMAT,
				    "%s: offset 8: PCA format version %u is not supported (this program reads %d)",
				    r->path, (unsigned)version, FORMAT_VERSION);
	if ((uint32_t)crc32(0L, h, 60) != lm__get_u32(h + 60))
		return lm_error_set(LM_ECORRUPT,
				    "%s: offset 60: header checksum mismatch (stored %08x, computed %08x)",
				    r->path, (unsigned)lm__get_u32(h + 60),
				    (unsigned)crc32(0L, h, 60));
	hsize = lm__get_u32(h + 12);
	n = lm__get_u32(h + 16);
	kk = lm__get_u32(h + 20);
	m = lm__get_u64(h + 24);
	flags = lm__get_u32(h + 56);
	g->start_angle = lm__get_f64(h + 32);
	g->step = lm__get_f64(h + 40);
	g->max_range = lm__get_f64(h + 48);
	if (hsize != HEADER_SIZE)
		return lm_error_set(LM_EFORMAT, "%s: offset 12: header size %u, expected %d",
				    r->path, (unsigned)hsize, HEADER_SIZE);
	if (n < 1 || n > LM_SCAN_MAX_RAYS)
		return lm_error_set(LM_EFORMAT, "%s: offset 16: pca_mat_dim %u is not 1..%d",
				    r->path, (unsigned)n, LM_SCAN_MAX_RAYS);
	if (kk < 1 || kk > n)
		return lm_error_set(LM_EFORMAT, "%s: offset 20: num_eigens %u is not 1..%u",
				    r->path, (unsigned)kk, (unsigned)n);
	if (m < 1)
		return lm_error_set(LM_EFORMAT, "%s: offset 24: num_muestras is 0", r->path);
	if (!isfinite(g->start_angle) || !(g->step > 0.0) || !isfinite(g->step) ||
	    !(g->max_range > 0.0) || !isfinite(g->max_range))
		return lm_error_set(LM_EFORMAT,
				    "%s: offset 32: bad geometry (start %g, step %g, maximum range %g)",
				    r->path, g->start_angle, g->step, g->max_range);
	if (flags != 0)
		return lm_error_set(LM_EUNSUPPORTED, "%s: offset 56: unknown flags %08x",
				    r->path, (unsigned)flags);
	/* Everything but the world path: m is bounded first so that the
	 * products below cannot overflow. */
	per_scan = 4ull * kk + 24;
	if (m > (UINT64_MAX / 2) / per_scan)
		return lm_error_set(LM_EFORMAT, "%s: offset 24: num_muestras %llu is too large",
				    r->path, (unsigned long long)m);
	need = HEADER_SIZE + 6ull * SECTION_OVERHEAD + 4ull * n * (2 + kk) +
	       per_scan * m + 8;
	if (r->size < need)
		return lm_error_set(LM_EFORMAT,
				    "%s: offset %llu: file truncated: the header announces at least %llu bytes",
				    r->path, (unsigned long long)r->size,
				    (unsigned long long)need);
	if (m > SIZE_MAX / (kk + 1) / sizeof(float))
		return lm_error_set(LM_ENOMEM, "%s: %llu scans do not fit in memory",
				    r->path, (unsigned long long)m);
	g->rays = n;
	g->count = m;
	*k = kk;
	return 0;
}

/* Values a consistent file cannot hold. */
static int check_values(const reader *r, const lm_pca *p, uint64_t eig_off,
			uint64_t feat_off)
{
	size_t i, j;

	for (i = 1; i < p->n; i++)
		if (p->eigenvalues[i] > p->eigenvalues[i - 1])
			return lm_error_set(LM_ECORRUPT,
					    "%s: offset %llu: eigenvalues: value %zu is larger than the one before",
					    r->path, (unsigned long long)(eig_off + 4 * i), i);
	for (i = 0; i < p->k; i++) {
		double s = 0.0;

		for (j = 0; j < p->n; j++)
			s += (double)p->feature[i * p->n + j] * p->feature[i * p->n + j];
		if (fabs(s - 1.0) > 1e-3)
			return lm_error_set(LM_ECORRUPT,
					    "%s: offset %llu: feature_vector: row %zu is not a unit vector",
					    r->path,
					    (unsigned long long)(feat_off + 4 * (uint64_t)i * p->n), i);
	}
	return 0;
}

int lm_pca_load(lm_pca **out, const char *path)
{
	lm_scanset_info g;
	lm_pca *p = NULL;
	struct stat st;
	reader r;
	size_t k = 0;
	uint64_t feat_off, eig_off;
	int rc;

	if (!out || !path)
		return lm_error_set(LM_EINVAL, "no output or path given");
	memset(&r, 0, sizeof(r));
	r.path = path;
	r.f = fopen(path, "rb");
	if (!r.f)
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(errno));
	if (fstat(fileno(r.f), &st) != 0 || !S_ISREG(st.st_mode)) {
		fclose(r.f);
		return lm_error_set(LM_EIO, "%s: not a regular file", path);
	}
	r.size = (uint64_t)st.st_size;
	r.buf = malloc(CHUNK);
	if (!r.buf) {
		fclose(r.f);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	setvbuf(r.f, NULL, _IOFBF, CHUNK);
	if ((rc = r_header(&r, &g, &k)) < 0 ||
	    (rc = lm__pca_alloc(&p, &g, k, (size_t)g.count, 0)) < 0)
		goto done;
	if ((rc = r_floats(&r, "mean", p->mean, p->n)) < 0)
		goto done;
	feat_off = r.off + NAME_SIZE + 8;
	if ((rc = r_floats(&r, "feature_vector", p->feature, p->k * p->n)) < 0 ||
	    (rc = r_floats(&r, "final_data", p->final_data, p->k * p->m)) < 0)
		goto done;
	eig_off = r.off + NAME_SIZE + 8;
	if ((rc = r_floats(&r, "eigenvalues", p->eigenvalues, p->n)) < 0 ||
	    (rc = r_poses(&r, p->poses, p->m)) < 0 || (rc = r_world(&r, p)) < 0 ||
	    (rc = check_values(&r, p, eig_off, feat_off)) < 0)
		goto done;
	lm__pca_prepare(p);
	lm__pca_norms(p);
	*out = p;
	p = NULL;
done:
	lm_pca_free(p);
	free(r.buf);
	fclose(r.f);
	return rc;
}
