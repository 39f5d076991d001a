/*
 * leg_core.h - the portable core of one planar6 leg board (seed 000, section 2.3.1).
 *
 * The thesis' "communication program" runs on one ATmega16 per leg. Its modules map onto
 * this core as follows:
 *
 *   counter module          three 16-bit wrapping counters (leg_count_edge, leg_count_add)
 *   data processing module  counters -> up frame, down frame -> PWM compare values
 *   communication module    the streaming down-frame parser (leg_rx_byte) and the up frame
 *                           that leg_tick writes each control period
 *   PWM module              three compare values and the brake bits, latched at the start
 *                           of each period (leg_level, leg_brake)
 *
 * plus what the thesis does not describe: a watchdog (no fresh command for more than
 * watchdog_ticks periods brakes all three motors until a fresh command comes), a quiet-line
 * stop (LEG_MAX_AGE periods without a fresh command: 50 % and every brake on, at once), a
 * leg id, a 32-bit frame number whose high 16 bits are a block kept in EEPROM by the HAL
 * (a power-up starts at a block no earlier boot used: leg_init takes it, leg_next_block
 * says what to store), info frames, and the freshness rule (a command is applied only when
 * it answers one of the board's last LEG_MAX_AGE frames).
 *
 * The frames are those of docs/protocol.md (and src/biped/robots/planar6/protocol.py),
 * version 3:
 *
 *   up   (leg -> PC)  0xA5, n << 4 | status, 3 x int16 count (little-endian), CRC-8
 *   info (leg -> PC)  0xA5, n << 4 | 0x3, leg, protocol, n >> 4 | status << 28 (u32), CRC-8
 *   down (PC -> leg)  0x5A, m << 4 | bit3 << 3 | brake, 3 x uint8 level, CRC-16 (LE)
 *
 * n is the frame number's low 4 bits in byte 1; m the low 4 bits of the frame a command
 * answers; bit 3 is a request in a key-0 frame and a spare bit in a command (the PC sets it
 * so that the frame never ends in the sync byte). CRC-8: polynomial 0x2F, initial value
 * 0xFF, MSB first, no final XOR, over every byte before it. CRC-16/CCITT: polynomial
 * 0x1021, initial 0xFFFF, over the key (the leg id; 0 for requests and stops), the sync
 * byte, bits 24-31, 16-23, 12-15 and 4-11 of the answered frame's full number (0 with key
 * 0), none of them sent, then bytes 1-4.
 *
 * Portable C99: no hardware headers, no dynamic memory, one fixed-size state struct. The
 * AVR build (avr_atmega16.c) and the host tests (biped.hw.c_firmware) compile this same
 * file. Nothing here is reentrant with respect to itself: call every function except
 * leg_count_edge from one context (the main loop); leg_count_edge may run in interrupts,
 * and leg_tick's reading of the counters must then be made atomic by the caller (the AVR
 * HAL takes the snapshot with leg_counts under interrupts off and calls leg_tick_counts).
 */
#ifndef LEG_CORE_H
#define LEG_CORE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define LEG_JOINTS 3u
#define LEG_UP_FRAME_BYTES 9u
#define LEG_DOWN_FRAME_BYTES 7u
#define LEG_UP_SYNC 0xA5u
#define LEG_DOWN_SYNC 0x5Au
#define LEG_SEQ_MODULO 16u
#define LEG_STOP_LEVEL 128u /* 128 / 255 = 50.2 %, sent with the brake in a stop */
#define LEG_BRAKE_ALL 0x7u
#define LEG_DOWN_REQUEST 0x8u /* bit 3 of a down frame's byte 1: send an info frame */
#define LEG_MAX_AGE 3u        /* oldest command applied [periods] (protocol.MAX_COMMAND_AGE) */
#define LEG_PROTOCOL_VERSION 3u
#define LEG_FIRMWARE_VERSION 3u
#define LEG_BLOCK_SHIFT 16u /* a block is 2^16 frame numbers (655.36 s at 100 Hz) */
#define LEG_ID_RIGHT 1u
#define LEG_ID_LEFT 2u

/* Status bits of the up frame (low nibble of byte 1). */
#define LEG_STATUS_BOOTED 0x1u     /* no valid command since power-up or reset */
#define LEG_STATUS_WATCHDOG 0x2u   /* the watchdog has braked the motors */
#define LEG_STATUS_LINK_ERROR 0x4u /* a down frame failed its CRC or lost sync */
#define LEG_STATUS_NO_COMMAND 0x8u /* no fresh command during the last period */
#define LEG_STATUS_INFO 0x3u       /* BOOTED | WATCHDOG: never in a count frame */

/* Longest watchdog accepted by leg_init [periods]. */
#define LEG_WATCHDOG_MAX_TICKS 65534u

/* What the board has seen since its last power-up. */
struct leg_diag {
    uint32_t commands;       /* fresh commands received */
    uint32_t bad_crc;        /* down frames that failed their check while in sync */
    uint32_t sync_lost;      /* times a down frame was expected and no sync byte came */
    uint32_t missed_periods; /* periods that ended without a new command (after the first) */
    uint32_t watchdog_trips; /* times the watchdog braked the motors */
    uint32_t delay_periods[LEG_SEQ_MODULO]; /* age of each latched command [periods] */
    uint32_t stale;          /* commands that checked but were too old: dropped */
    uint32_t stops;          /* key-0 stop frames taken */
    uint32_t requests;       /* info requests answered */
};

/* The whole state of one board. Treat the fields as private: use the functions below. */
struct leg {
    /* counter module */
    uint16_t count[LEG_JOINTS];
    /* parser: a window of the last bytes, a frame and the byte after it */
    uint8_t rx[LEG_DOWN_FRAME_BYTES + 1u];
    uint8_t rx_len;
    uint8_t in_sync;
    uint8_t link_error; /* a failed check, a sync loss or a stale command since the last up frame */
    /* the newest fresh command or stop, not latched yet */
    uint8_t pending; /* 0 none, 1 command, 2 stop */
    uint8_t pending_head;
    uint8_t pending_age;
    uint8_t pending_level[LEG_JOINTS];
    uint8_t info_due; /* the next up frame is an info frame */
    /* PWM module */
    uint8_t level[LEG_JOINTS];
    uint8_t brake;
    /* period state */
    uint8_t leg_id;
    uint32_t counter; /* number of the next up frame (wraps at 2^32) */
    uint8_t booted;
    uint8_t watchdog;
    uint16_t idle_ticks;     /* periods since the last latched command (saturates) */
    uint16_t watchdog_ticks; /* brake when idle_ticks exceeds this */
    struct leg_diag diag;
};

/* Initialisation module (power-up or reset): counters zero, PWM at 128 with every brake
   on, frame number block << 16 (the first up frame is an info frame), BOOTED until the
   first fresh command, diagnostics cleared. The watchdog brakes after more than
   watchdog_ticks periods without a fresh command (clamped to LEG_WATCHDOG_MAX_TICKS).
   leg_id is the board's leg (LEG_ID_RIGHT or LEG_ID_LEFT); block is the one the EEPROM
   holds, which no earlier boot used. Store leg_next_block before the first up frame. */
void leg_init(struct leg *leg, uint16_t watchdog_ticks, uint8_t leg_id, uint16_t block);

/* The block the EEPROM must hold from now on (two after the current one: a power loss while
   it is written never starts a boot on a used block if the HAL writes the high byte first). */
uint16_t leg_next_block(const struct leg *leg);

/* One byte off the line, in order. Never fails; a fresh command or a stop that checks
   becomes what the next leg_tick latches (a newer one replaces it); a request makes the
   next up frame an info frame. */
void leg_rx_byte(struct leg *leg, uint8_t byte);

/* leg_rx_byte over n bytes. */
void leg_rx(struct leg *leg, const uint8_t *data, uint16_t n);

/* Add delta counts (modulo 2^16) to a joint's counter: 1 is one forward edge, 0xFFFF one
   backward edge. joint is 0, 1 or 2 (motors 1-3); other values are ignored. */
void leg_count_add(struct leg *leg, uint8_t joint, uint16_t delta);

/* One encoder edge on channel A: direction > 0 counts up, otherwise down. Inline so that
   an interrupt handler stays short; joint must be 0, 1 or 2. */
static inline void leg_count_edge(struct leg *leg, uint8_t joint, int8_t direction)
{
    leg->count[joint] = (uint16_t)(leg->count[joint] + (direction > 0 ? 1u : 0xFFFFu));
}

/* Copy the three counters (for an atomic snapshot taken by the caller). */
void leg_counts(const struct leg *leg, uint16_t counts[LEG_JOINTS]);

/* Start of a control period with the counters read now: latch the newest command, run
   the watchdog, and write the up frame (or info frame) to send into out. Call once every
   period. */
void leg_tick(struct leg *leg, uint8_t out[LEG_UP_FRAME_BYTES]);

/* leg_tick with the counters given (a snapshot from leg_counts). */
void leg_tick_counts(struct leg *leg, const uint16_t counts[LEG_JOINTS],
                     uint8_t out[LEG_UP_FRAME_BYTES]);

/* Outputs to the stop state: every compare value 128, every brake on. */
void leg_stop(struct leg *leg);

/* PWM compare value of a joint (0-255, duty = value / 255); 0 for a joint out of range. */
uint8_t leg_level(const struct leg *leg, uint8_t joint);

/* Brake bits: bit i brakes motor i + 1. */
uint8_t leg_brake(const struct leg *leg);

/* A joint's counter as the up frame carries it (two's complement). */
int16_t leg_count(const struct leg *leg, uint8_t joint);

/* Full number of the next up frame (its low 4 bits are the sequence number on the line). */
uint32_t leg_counter(const struct leg *leg);

/* The diagnostics since the last leg_init. */
const struct leg_diag *leg_diagnostics(const struct leg *leg);

/* CRC-8 (polynomial 0x2F, MSB first, no reflection, no final XOR) of n bytes. */
uint8_t leg_crc8(const uint8_t *data, uint16_t n, uint8_t initial);

/* CRC-16/CCITT (polynomial 0x1021, MSB first, no reflection, no final XOR) of n bytes. */
uint16_t leg_crc16(const uint8_t *data, uint16_t n, uint16_t initial);

/* sizeof(struct leg) and sizeof(struct leg_diag), for bindings that allocate the state. */
size_t leg_state_size(void);
size_t leg_diag_size(void);

#ifdef __cplusplus
}
#endif

#endif /* LEG_CORE_H */
