/**
 * @file lm-sick-emu-proto.h
 * @brief The emulated LMS 2xx itself, without I/O: its state, the reply to
 *        each request with the real reply lengths, and its measured-value
 *        telegrams. The emulator (lm-sick-emu.h) moves bytes and keeps
 *        time around it. Semi-private (lm__), part of drivers/sick.
 */
#ifndef LM_SICK_EMU_PROTO_H
#define LM_SICK_EMU_PROTO_H

#include <stddef.h>
#include <stdint.h>

#include "lasmap/common.h"
#include "lm-sick-b0.h"
#include "lm-sick-telegram.h"

LM_BEGIN_DECL

/** Bytes of the configuration block of current firmware. */
#define LM__SICK_CONFIG_LEN 34
/** Status byte of every reply: no error. */
#define LM__SICK_STATUS_OK 0x10

/** Operating modes the emulated LMS takes (command 0x20). */
enum {
	LM__SICK_MODE_INSTALL = 0x00,  /**< installation (setup) mode */
	LM__SICK_MODE_STREAM = 0x24,   /**< continuous output of every scan */
	LM__SICK_MODE_MONITOR = 0x25,  /**< values on request (power-on) */
	LM__SICK_MODE_PARTIAL = 0x2A   /**< continuous output of each revolution */
};

/** The scanner's state. */
typedef struct lm__sick_lms {
	int mode;            /**< LM__SICK_MODE_* */
	int fov_deg;         /**< variant: 180 or 100 (deg) */
	int res_cdeg;        /**< variant: 100, 50 or 25 (1/100 deg) */
	uint8_t config[LM__SICK_CONFIG_LEN]; /**< configuration block (0x74) */
	long baud;           /**< rate of its UART (baud) */
	long power_on_baud;  /**< rate after power-on (baud) */
	int nak_cmd;         /**< answer this command with a NAK; -1: none */
	uint8_t scan_index;  /**< real-time scan counter */
	uint8_t telegram_index; /**< real-time telegram counter */
} lm__sick_lms;

/** What the scanner sends back for one request, and what it does after. */
typedef struct lm__sick_reply {
	uint8_t bytes[LM_SICK_MAX_TELEGRAM + 1]; /**< ACK and reply telegram */
	size_t len;          /**< bytes to send */
	long switch_baud;    /**< > 0: change the UART to this rate after sending */
	int reset;           /**< reboot after sending */
	int send_scan;       /**< follow with one scan telegram (request 0x30) */
} lm__sick_reply;

/**
 * Power-on state: monitoring mode, 180°/0.5°, configuration with
 * measuring mode 0 and unit @p unit, UART at @p power_on_baud.
 */
LM_EXTERN(void) lm__sick_lms_power_on(lm__sick_lms *lms, long power_on_baud,
				      lm_sick_unit unit);

/** The format of the scans the scanner sends in its current state. */
LM_EXTERN(lm_sick_format) lm__sick_lms_format(const lm__sick_lms *lms);

/**
 * The reply to request @p req: an ACK then the reply telegram (status
 * 0x10), "incorrect command" (0x92) for what it does not know, a bare
 * NAK for LM_SICK_EV_BAD_FRAME (pass @p req NULL) or for lms->nak_cmd.
 */
LM_EXTERN(void) lm__sick_lms_handle(lm__sick_lms *lms,
				    const lm_sick_telegram *req,
				    lm__sick_reply *out);

/** The power-on telegram (0x90): 21 bytes of identification. */
LM_EXTERN(void) lm__sick_lms_power_on_telegram(const lm__sick_lms *lms,
					       lm__sick_reply *out);

/**
 * A measured-value telegram of part @p part (0 for a complete scan) of
 * the complete scan @p values, with the real-time indices when the
 * configuration asks for them; advances the counters.
 * @param partial 1 in mode 0x2A (the count word's partial bit)
 */
LM_EXTERN(int) lm__sick_lms_scan_telegram(lm__sick_lms *lms,
					  const uint16_t *values, int partial,
					  int part, uint8_t *out, size_t cap,
					  size_t *len);

/** Type string of the emulated scanner (21 characters). */
LM_EXTERN(const char *) lm__sick_lms_type(const lm__sick_lms *lms);

/** The baud rate of a 0x20 mode byte (0x40, 0x41, 0x42, 0x48), or 0. */
LM_EXTERN(long) lm__sick_mode_baud(int mode);
/** The 0x20 mode byte that selects @p baud, or -1. */
LM_EXTERN(int) lm__sick_baud_mode(long baud);

LM_END_DECL

#endif
