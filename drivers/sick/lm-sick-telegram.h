/**
 * @file lm-sick-telegram.h
 * @brief SICK LMS 2xx telegram framing: the SICK CRC16, an encoder, and a
 *        resynchronising parser for byte streams in either direction.
 *
 * A telegram is `STX ADR LEN_L LEN_H CMD DATA... CRC_L CRC_H`, where LEN
 * counts CMD and DATA (a reply's trailing status byte is the last DATA
 * byte) and the CRC covers STX up to the byte before it. Bare 0x06 (ACK)
 * and 0x15 (NAK) bytes travel outside telegrams. Part of the driver
 * library drivers/sick (not installed).
 */
#ifndef LM_SICK_TELEGRAM_H
#define LM_SICK_TELEGRAM_H

#include <stddef.h>
#include <stdint.h>

#include "lasmap/common.h"

LM_BEGIN_DECL

#define LM_SICK_STX 0x02 /**< start of every telegram */
#define LM_SICK_ACK 0x06 /**< bare byte: request received */
#define LM_SICK_NAK 0x15 /**< bare byte: request faulty, not executed */

/** Address of telegrams from the host (any scanner). */
#define LM_SICK_ADDR_HOST 0x00
/** Address of telegrams from a scanner at address 0. */
#define LM_SICK_ADDR_LMS 0x80

/** Largest telegram: 401 values with real-time indices (bytes). */
#define LM_SICK_MAX_TELEGRAM 814
/** Largest LEN field: CMD, data and status (bytes). */
#define LM_SICK_MAX_LEN (LM_SICK_MAX_TELEGRAM - 6)

/** A decoded telegram. */
typedef struct lm_sick_telegram {
	uint8_t addr;  /**< ADR byte */
	uint8_t cmd;   /**< command (host) or reply code (scanner) */
	size_t ndata;  /**< bytes after CMD, status byte included */
	uint8_t data[LM_SICK_MAX_LEN - 1]; /**< those bytes */
} lm_sick_telegram;

/**
 * The SICK CRC16 over @p n bytes (it shifts once per byte, folding the
 * previous byte into the high half; polynomial 0x8005, no reflection).
 */
LM_EXTERN(uint16_t) lm_sick_crc16(const uint8_t *buf, size_t n);

/**
 * Build a telegram into @p out.
 * @param out receives ndata + 7 bytes
 * @param cap size of @p out (bytes)
 * @param len receives the telegram's length (bytes)
 * @param addr ADR byte (LM_SICK_ADDR_HOST or LM_SICK_ADDR_LMS)
 * @param cmd command or reply code
 * @param data @p ndata bytes after CMD (a reply's status byte last)
 * @return 0, or LM_ERANGE if the telegram would exceed @p cap or
 *         LM_SICK_MAX_TELEGRAM
 */
LM_EXTERN(int) lm_sick_encode(uint8_t *out, size_t cap, size_t *len,
			      uint8_t addr, uint8_t cmd, const uint8_t *data,
			      size_t ndata);

/** What lm_sick_parser_next() found. */
typedef enum lm_sick_event {
	LM_SICK_EV_NONE = 0,     /**< more bytes are needed */
	LM_SICK_EV_TELEGRAM = 1, /**< a telegram with a good CRC */
	LM_SICK_EV_ACK = 2,      /**< a bare ACK byte between telegrams (once a
				      first telegram has been seen, so that the
				      tail of one caught midway is not taken
				      for an answer) */
	LM_SICK_EV_NAK = 3,      /**< a bare NAK byte between telegrams (idem) */
	LM_SICK_EV_BAD_FRAME = 4 /**< a frame with a plausible header failed its
				      CRC (a scanner answers this with NAK) */
} lm_sick_event;

/** What a parser has seen and what it had to throw away. */
typedef struct lm_sick_parser_stats {
	uint64_t bytes;        /**< bytes fed */
	uint64_t telegrams;    /**< telegrams delivered */
	uint64_t acks;         /**< ACK events */
	uint64_t naks;         /**< NAK events */
	uint64_t bad_frames;   /**< frames that began between telegrams and
				    failed the CRC: telegrams lost to damage */
	uint64_t false_starts; /**< 0x02 bytes inside damaged data that looked
				    like a header and were rejected */
	uint64_t dropped_bytes;/**< bytes discarded while resynchronising */
} lm_sick_parser_stats;

/** Opaque resynchronising parser. */
typedef struct lm_sick_parser lm_sick_parser;

/**
 * A parser for the telegrams that carry address @p addr
 * (LM_SICK_ADDR_LMS on the host side, LM_SICK_ADDR_HOST in a scanner).
 * It never trusts a lone 0x02: a frame needs the address, a LEN in
 * 1..LM_SICK_MAX_LEN (a measured-value telegram's LEN must also agree
 * with its value count) and a good CRC. On a failure it drops the 0x02
 * and searches again from the next byte, so a damaged telegram costs
 * only itself. Memory is bounded by twice the largest telegram.
 * @return 0 or LM_ENOMEM
 */
LM_EXTERN(int) lm_sick_parser_new(lm_sick_parser **out, uint8_t addr);
LM_EXTERN(void) lm_sick_parser_free(lm_sick_parser *p);

/**
 * Append up to @p n bytes to the parser's buffer.
 * @return how many were taken; take the events with lm_sick_parser_next()
 *         until it returns LM_SICK_EV_NONE, then feed the rest
 */
LM_EXTERN(size_t) lm_sick_parser_feed(lm_sick_parser *p, const uint8_t *buf,
				      size_t n);

/**
 * The next event in the buffered bytes; @p out is written for
 * LM_SICK_EV_TELEGRAM only.
 */
LM_EXTERN(lm_sick_event) lm_sick_parser_next(lm_sick_parser *p,
					     lm_sick_telegram *out);

/**
 * The line has gone quiet with a frame still incomplete: it cannot be a
 * telegram (an LMS leaves at most 14 ms between its bytes), so drop its
 * 0x02 and let lm_sick_parser_next() look again at what followed it,
 * which may hold whole telegrams. Call it after ~50 ms without bytes.
 * @return 1 if a frame was dropped, 0 if none was open
 */
LM_EXTERN(int) lm_sick_parser_expire(lm_sick_parser *p);

/** Discard the buffered bytes (counted as dropped), e.g. after a baud
 *  change. */
LM_EXTERN(void) lm_sick_parser_reset(lm_sick_parser *p);

/** Bytes buffered, waiting for the rest of a frame. */
LM_EXTERN(size_t) lm_sick_parser_pending(const lm_sick_parser *p);

/** The counters so far. */
LM_EXTERN(lm_sick_parser_stats) lm_sick_parser_stats_get(const lm_sick_parser *p);

LM_END_DECL

#endif
