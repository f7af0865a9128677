/* Status codes and the per-thread failure detail. */
#include "config.h"

#include <stdarg.h>
#include <stdio.h>

#include "lasmap/errors.h"

static _Thread_local char last_detail[512];

const char *lm_strerror(int code)
{
	switch (code) {
	case LM_OK: return "success";
	case LM_ERROR: return "failure";
	case LM_ENOMEM: return "out of memory";
	case LM_EINVAL: return "invalid argument";
	case LM_EIO: return "input/output error";
	case LM_EFORMAT: return "malformed input";
	case LM_ERANGE: return "value out of range";
	case LM_EEMPTY: return "not enough data";
	case LM_ENOTFOUND: return "not found";
	case LM_ETIMEOUT: return "timed out";
	case LM_EBUSY: return "resource busy";
	case LM_ENODEV: return "device not present";
	case LM_EPROTO: return "protocol error";
	case LM_EUNSUPPORTED: return "not supported";
	case LM_ECORRUPT: return "corrupt data";
	case LM_EEXTERNAL: return "external library failed";
	case LM_EMISMATCH: return "inputs do not match";
	default: return "unknown error";
	}
}

const char *lm_error_detail(void)
{
	return last_detail;
}

void lm_error_clear(void)
{
	last_detail[0] = '\0';
}

int lm_error_set(int code, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(last_detail, sizeof(last_detail), fmt, ap);
	va_end(ap);
	return code;
}
