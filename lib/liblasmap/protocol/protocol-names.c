/* Names of the protocol's error codes and pad commands, and the status
 * each error maps to. */
#include "config.h"

#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/protocol.h"

static const struct {
	const char *name;
	int status;
} errors[LM_PROTO_ERR_COUNT] = {
	[LM_PROTO_ERR_UNKNOWN] = { "unknown", LM_EPROTO },
	[LM_PROTO_ERR_BAD_VERSION] = { "bad-version", LM_EUNSUPPORTED },
	[LM_PROTO_ERR_BAD_TOKEN] = { "bad-token", LM_EINVAL },
	[LM_PROTO_ERR_NOT_WELCOMED] = { "not-welcomed", LM_EPROTO },
	[LM_PROTO_ERR_NOT_SUBSCRIBED] = { "not-subscribed", LM_EINVAL },
	[LM_PROTO_ERR_MOTORS_HELD] = { "motors-held", LM_EBUSY },
	[LM_PROTO_ERR_MOTORS_NOT_HELD] = { "motors-not-held", LM_EINVAL },
	[LM_PROTO_ERR_RATE_LIMIT] = { "rate-limit", LM_EBUSY },
	[LM_PROTO_ERR_FRAME_TOO_LARGE] = { "frame-too-large", LM_ERANGE },
	[LM_PROTO_ERR_MALFORMED] = { "malformed", LM_EFORMAT },
	[LM_PROTO_ERR_DEVICE_UNAVAILABLE] = { "device-unavailable", LM_ENODEV },
	[LM_PROTO_ERR_BAD_ARGUMENT] = { "bad-argument", LM_EINVAL },
	[LM_PROTO_ERR_UNSUPPORTED] = { "unsupported", LM_EUNSUPPORTED },
	[LM_PROTO_ERR_DEVICE_FAULT] = { "device-fault", LM_EIO },
	[LM_PROTO_ERR_TOO_MANY_CLIENTS] = { "too-many-clients", LM_EBUSY },
	[LM_PROTO_ERR_SHUTTING_DOWN] = { "shutting-down", LM_ENODEV },
	[LM_PROTO_ERR_IDLE_TIMEOUT] = { "idle-timeout", LM_ETIMEOUT },
	[LM_PROTO_ERR_INTERNAL] = { "internal", LM_ERROR },
};

const char *lm_proto_error_name(int code)
{
	if (code < 0 || code >= LM_PROTO_ERR_COUNT)
		return "unknown";
	return errors[code].name;
}

int lm_proto_error_status(int code)
{
	if (code < 0 || code >= LM_PROTO_ERR_COUNT)
		return LM_EPROTO;
	return errors[code].status;
}

/* Our names, then the original's callbacks (annex 4, motors.cc). */
static const struct {
	const char *name;
	lm_pad_cmd cmd;
} pad_names[] = {
	{ "stop", LM_PAD_STOP },
	{ "forward", LM_PAD_FORWARD },
	{ "back", LM_PAD_BACK },
	{ "forward-left", LM_PAD_FORWARD_LEFT },
	{ "forward-right", LM_PAD_FORWARD_RIGHT },
	{ "back-left", LM_PAD_BACK_LEFT },
	{ "back-right", LM_PAD_BACK_RIGHT },
	{ "left", LM_PAD_LEFT },
	{ "right", LM_PAD_RIGHT },
	{ "spin-left", LM_PAD_LEFT },
	{ "spin-right", LM_PAD_RIGHT },
	{ "quieto_parao", LM_PAD_STOP },
	{ "palante", LM_PAD_FORWARD },
	{ "patras", LM_PAD_BACK },
	{ "turn_up_left", LM_PAD_FORWARD_LEFT },
	{ "turn_up_right", LM_PAD_FORWARD_RIGHT },
	{ "turn_down_left", LM_PAD_BACK_LEFT },
	{ "turn_down_right", LM_PAD_BACK_RIGHT },
	{ "turnover_left", LM_PAD_LEFT },
	{ "turnover_right", LM_PAD_RIGHT },
};

const char *lm_pad_name(lm_pad_cmd cmd)
{
	if ((int)cmd < 0 || cmd >= LM_PAD_COUNT)
		return "unknown";
	/* The first LM_PAD_COUNT entries are the commands in order. */
	return pad_names[cmd].name;
}

int lm_pad_parse(lm_pad_cmd *out, const char *name)
{
	size_t i;

	if (!out || !name)
		return lm_error_set(LM_EINVAL, "no pad command");
	for (i = 0; i < sizeof(pad_names) / sizeof(pad_names[0]); i++)
		if (strcmp(name, pad_names[i].name) == 0) {
			*out = pad_names[i].cmd;
			return 0;
		}
	return lm_error_set(LM_EINVAL, "unknown pad command '%s'", name);
}
