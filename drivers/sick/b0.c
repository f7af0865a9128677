/* Measured-value telegrams: variants, value words and scans. */
#include "config.h"

#include <math.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lm-sick-b0.h"

size_t lm_sick_variant_values(int fov_deg, int res_cdeg)
{
	if (fov_deg == 180 && (res_cdeg == 100 || res_cdeg == 50))
		return (size_t)(18000 / res_cdeg + 1);
	if (fov_deg == 100 && (res_cdeg == 100 || res_cdeg == 50 || res_cdeg == 25))
		return (size_t)(10000 / res_cdeg + 1);
	return 0;
}

uint16_t lm_sick_distance_mask(int meas_mode)
{
	switch (meas_mode) {
	case 0: case 1: case 2: return 0x1FFF;
	case 3: case 4: return 0x3FFF;
	case 5: case 6: return 0x7FFF;
	default: return 0;
	}
}

/* Counts per metre. */
static double per_metre(lm_sick_unit u)
{
	return u == LM_SICK_UNIT_MM ? 1000.0 : 100.0;
}

double lm_sick_max_range(const lm_sick_format *f)
{
	uint16_t mask = lm_sick_distance_mask(f->meas_mode);

	return mask ? (double)(mask - 8) / per_metre(f->unit) : 0.0;
}

int lm_sick_b0_parse(lm_sick_b0 *out, const lm_sick_telegram *t)
{
	size_t n, i, plain;
	unsigned count, unit;

	if (t->cmd != 0xB0 || t->ndata < 3)
		return lm_error_set(LM_EFORMAT, "telegram 0x%02X of %zu bytes is not a scan",
				    t->cmd, t->ndata);
	count = (unsigned)t->data[0] | ((unsigned)t->data[1] << 8);
	n = count & 0x3FF;
	unit = count >> 14;
	if (n > LM_SICK_MAX_VALUES)
		return lm_error_set(LM_EFORMAT, "scan telegram announces %zu values", n);
	if (unit > 1)
		return lm_error_set(LM_EFORMAT, "scan telegram has reserved unit bits %u",
				    unit);
	plain = 2 + 2 * n + 1;
	if (t->ndata != plain && t->ndata != plain + 2)
		return lm_error_set(LM_EFORMAT,
				    "scan telegram of %zu values has %zu data bytes",
				    n, t->ndata);
	out->n = n;
	out->partial = (count >> 13) & 1;
	out->quarter = (count >> 11) & 3;
	out->unit = (lm_sick_unit)unit;
	for (i = 0; i < n; i++)
		out->values[i] = (uint16_t)(t->data[2 + 2 * i] |
					    (t->data[3 + 2 * i] << 8));
	out->has_indices = t->ndata == plain + 2;
	out->scan_index = out->has_indices ? t->data[2 + 2 * n] : 0;
	out->telegram_index = out->has_indices ? t->data[3 + 2 * n] : 0;
	out->status = t->data[t->ndata - 1];
	return 0;
}

int lm_sick_b0_encode(uint8_t *out, size_t cap, size_t *len, const lm_sick_b0 *b)
{
	uint8_t data[LM_SICK_MAX_LEN];
	size_t i, k = 0;
	unsigned count;

	if (b->n > LM_SICK_MAX_VALUES)
		return lm_error_set(LM_ERANGE, "%zu values do not fit a telegram", b->n);
	count = (unsigned)b->n | ((unsigned)(b->quarter & 3) << 11) |
		((unsigned)(b->partial != 0) << 13) | ((unsigned)b->unit << 14);
	data[k++] = (uint8_t)(count & 0xFF);
	data[k++] = (uint8_t)(count >> 8);
	for (i = 0; i < b->n; i++) {
		data[k++] = (uint8_t)(b->values[i] & 0xFF);
		data[k++] = (uint8_t)(b->values[i] >> 8);
	}
	if (b->has_indices) {
		data[k++] = b->scan_index;
		data[k++] = b->telegram_index;
	}
	data[k++] = b->status;
	return lm_sick_encode(out, cap, len, LM_SICK_ADDR_LMS, 0xB0, data, k);
}

int lm_sick_values_to_scan(lm_scan **out, const uint16_t *values, size_t n,
			   const lm_sick_format *f, double t_s)
{
	size_t want = lm_sick_variant_values(f->fov_deg, f->res_cdeg), i;
	uint16_t mask = lm_sick_distance_mask(f->meas_mode);
	double first_deg = f->fov_deg == 180 ? 0.0 : 40.0;
	double maxr = lm_sick_max_range(f), pm = per_metre(f->unit);
	lm_scan *s;
	int rc;

	if (!want || !mask)
		return lm_error_set(LM_EINVAL, "cannot decode variant %d°/%d, mode 0x%02X",
				    f->fov_deg, f->res_cdeg, f->meas_mode);
	if (n != want)
		return lm_error_set(LM_EMISMATCH, "%zu values for a %d°/%.2f° scan of %zu",
				    n, f->fov_deg, f->res_cdeg / 100.0, want);
	rc = lm_scan_new(&s, n, LM_DEG2RAD(first_deg - 90.0),
			 LM_DEG2RAD(f->res_cdeg / 100.0), maxr);
	if (rc < 0)
		return rc;
	for (i = 0; i < n; i++) {
		uint16_t w = values[i], d = w & mask;

		if (f->meas_mode == 0 && (w & 0x8000))
			lm_scan_invalidate(s, i, LM_RAY_DAZZLE);
		else if (d == mask - 8)
			lm_scan_set_range(s, i, maxr);
		else if (d == mask - 1)
			lm_scan_invalidate(s, i, LM_RAY_DAZZLE);
		else if (d > mask - 8)
			lm_scan_invalidate(s, i, LM_RAY_NO_ECHO);
		else
			lm_scan_set_range(s, i, (double)d / pm);
	}
	lm_scan_set_timestamp(s, t_s);
	*out = s;
	return 0;
}

int lm_sick_scan_to_values(uint16_t *out, const lm_scan *s, const lm_sick_format *f)
{
	uint16_t mask = lm_sick_distance_mask(f->meas_mode);
	double pm = per_metre(f->unit);
	size_t i, n = lm_scan_size(s);

	if (!mask)
		return lm_error_set(LM_EINVAL, "cannot encode measuring mode 0x%02X",
				    f->meas_mode);
	for (i = 0; i < n; i++) {
		long c;

		switch (lm_scan_status(s, i)) {
		case LM_RAY_VALID:
			c = lround(lm_scan_range(s, i) * pm);
			out[i] = (uint16_t)(c >= mask - 8 ? mask - 8 : c < 0 ? 0 : c);
			break;
		case LM_RAY_OUT_OF_RANGE:
			out[i] = (uint16_t)(mask - 8);
			break;
		case LM_RAY_DAZZLE:
			out[i] = (uint16_t)(mask - 1);
			break;
		default:
			out[i] = mask;
			break;
		}
	}
	return 0;
}

int lm_sick_interlace_parts(const lm_sick_format *f)
{
	return f->res_cdeg == 25 ? 4 : f->res_cdeg == 50 ? 2 : 1;
}

/* Values of part p: every P-th value of the complete scan from p on. */
static size_t part_values(size_t total, int parts, int p)
{
	return (total - (size_t)p + (size_t)parts - 1) / (size_t)parts;
}

int lm_sick_interlace_part(lm_sick_b0 *out, const uint16_t *values,
			   const lm_sick_format *f, int part)
{
	size_t total = lm_sick_variant_values(f->fov_deg, f->res_cdeg), k;
	int parts = lm_sick_interlace_parts(f);

	if (!total || part < 0 || part >= parts)
		return lm_error_set(LM_EINVAL, "no part %d of a %d°/%d scan", part,
				    f->fov_deg, f->res_cdeg);
	memset(out, 0, sizeof(*out));
	out->n = part_values(total, parts, part);
	out->partial = 1;
	out->quarter = part * (4 / parts);
	out->unit = f->unit;
	for (k = 0; k < out->n; k++)
		out->values[k] = values[k * (size_t)parts + (size_t)part];
	return 0;
}

int lm_sick_interlace_add(lm_sick_interlace *il, const lm_sick_b0 *b,
			  const lm_sick_format *f)
{
	size_t total = lm_sick_variant_values(f->fov_deg, f->res_cdeg), k;
	int parts = lm_sick_interlace_parts(f), p;

	if (!total || b->unit != f->unit)
		return lm_error_set(LM_EMISMATCH, "scan telegram does not match the format");
	if (!b->partial || parts == 1) {
		if (b->n != total || b->quarter != 0)
			return lm_error_set(LM_EMISMATCH,
					    "%zu values for a scan of %zu", b->n, total);
		if (il->next_part != 0)
			il->incomplete++;
		memcpy(il->values, b->values, total * sizeof(*b->values));
		il->next_part = 0;
		return 1;
	}
	if (b->quarter % (4 / parts) != 0)
		return lm_error_set(LM_EMISMATCH, "offset %d/4° in a %d-part scan",
				    b->quarter, parts);
	p = b->quarter / (4 / parts);
	if (b->n != part_values(total, parts, p))
		return lm_error_set(LM_EMISMATCH, "part %d has %zu values", p, b->n);
	if (p != il->next_part) {
		if (il->next_part != 0)
			il->incomplete++;
		il->next_part = 0;
		if (p != 0)
			return 0;
	}
	for (k = 0; k < b->n; k++)
		il->values[k * (size_t)parts + (size_t)p] = b->values[k];
	il->next_part = p + 1;
	if (il->next_part < parts)
		return 0;
	il->next_part = 0;
	return 1;
}
