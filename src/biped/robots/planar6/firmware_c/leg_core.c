/*
 * leg_core.c - the portable core of one planar6 leg board (seed 000, section 2.3.1).
 *
 * See leg_core.h for the modules and docs/protocol.md for the frames. The behaviour is that
 * of the emulated board biped.hw.firmware.LegFirmware, period for period; the host tests
 * (tests/hw/test_c_firmware.py) compare the two byte for byte.
 */
#include "leg_core.h"

#include <string.h>

/* CRC-8, polynomial x^8 + x^5 + x^3 + x^2 + x + 1 (0x2F), bit by bit: no 256-byte table,
   which an AVR would copy into its 1 KB of RAM. */
uint8_t leg_crc8(const uint8_t *data, uint16_t n, uint8_t initial)
{
    uint8_t crc = initial;
    uint16_t i;
    uint8_t bit;

    for (i = 0; i < n; ++i) {
        crc ^= data[i];
        for (bit = 0; bit < 8u; ++bit) {
            crc = (uint8_t)((crc & 0x80u) ? (uint8_t)(crc << 1) ^ 0x2Fu : (uint8_t)(crc << 1));
        }
    }
    return crc;
}

/* CRC-16/CCITT, polynomial x^16 + x^12 + x^5 + 1 (0x1021), bit by bit. */
uint16_t leg_crc16(const uint8_t *data, uint16_t n, uint16_t initial)
{
    uint16_t crc = initial;
    uint16_t i;
    uint8_t bit;

    for (i = 0; i < n; ++i) {
        crc ^= (uint16_t)((uint16_t)data[i] << 8);
        for (bit = 0; bit < 8u; ++bit) {
            crc = (uint16_t)((crc & 0x8000u) ? (uint16_t)(crc << 1) ^ 0x1021u : (uint16_t)(crc << 1));
        }
    }
    return crc;
}

void leg_stop(struct leg *leg)
{
    uint8_t j;

    for (j = 0; j < LEG_JOINTS; ++j) {
        leg->level[j] = LEG_STOP_LEVEL;
    }
    leg->brake = LEG_BRAKE_ALL;
}

void leg_init(struct leg *leg, uint16_t watchdog_ticks, uint8_t leg_id, uint16_t block)
{
    memset(leg, 0, sizeof(*leg));
    leg->counter = (uint32_t)block << LEG_BLOCK_SHIFT;
    leg_stop(leg);
    leg->booted = 1u;
    leg->info_due = 1u;
    leg->in_sync = 1u; /* the line was idle while booting: a frame starts at the first byte */
    leg->leg_id = leg_id;
    leg->watchdog_ticks =
        watchdog_ticks > LEG_WATCHDOG_MAX_TICKS ? LEG_WATCHDOG_MAX_TICKS : watchdog_ticks;
}

/* Drop the oldest byte of the parser's window (the hunt moves on by one byte). */
static void rx_shift(struct leg *leg)
{
    uint8_t i;

    for (i = 1; i < leg->rx_len; ++i) {
        leg->rx[i - 1u] = leg->rx[i];
    }
    --leg->rx_len;
}

/* A failure while in sync counts once; while hunting, nothing is counted. */
static void rx_lose_sync(struct leg *leg, uint32_t *counter)
{
    if (leg->in_sync) {
        ++*counter;
        leg->link_error = 1u;
        leg->in_sync = 0u;
    }
}

enum { DOWN_NONE, DOWN_COMMAND, DOWN_STOP, DOWN_REQUEST };

uint16_t leg_next_block(const struct leg *leg)
{
    return (uint16_t)((leg->counter >> LEG_BLOCK_SHIFT) + 2u);
}

/* CRC-16 of a down frame (biped.robots.planar6.protocol._down_crc): over the key, the sync
   byte, bits 24-31, 16-23, 12-15 and 4-11 of the answered frame's number, then bytes 1-4.
   The low 16 bits are then one contiguous field with the 4 bits on the line, so a command
   for another frame of the same block differs from this one in a burst of at most 16
   bits, which the CRC always detects. */
static uint16_t down_crc(const uint8_t *frame, uint8_t leg_id, uint32_t answers)
{
    uint8_t hidden[6];

    hidden[0] = leg_id;
    hidden[1] = frame[0];
    hidden[2] = (uint8_t)((answers >> 24) & 0xFFu);
    hidden[3] = (uint8_t)((answers >> 16) & 0xFFu);
    hidden[4] = (uint8_t)((answers >> 12) & 0x0Fu);
    hidden[5] = (uint8_t)((answers >> 4) & 0xFFu);
    return leg_crc16(frame + 1, LEG_DOWN_FRAME_BYTES - 3u, leg_crc16(hidden, 6u, 0xFFFFu));
}

/* What the frame at the window's start is (biped.hw.protocol.check_down): a command that
   checks for one of the board's last 16 frames, a key-0 request or stop, or nothing. */
static uint8_t down_check(const struct leg *leg)
{
    const uint8_t *f = leg->rx;
    uint16_t crc = (uint16_t)(f[5] | (uint16_t)((uint16_t)f[6] << 8));
    uint8_t seq = (uint8_t)(f[1] >> 4);
    uint8_t age = (uint8_t)((leg->counter - seq) & (LEG_SEQ_MODULO - 1u));

    /* In a command bit 3 is the spare bit, covered by the CRC like every other. */
    if (down_crc(f, leg->leg_id, leg->counter - age) == crc) {
        return DOWN_COMMAND;
    }
    if (seq == 0u && down_crc(f, 0u, 0u) == crc) {
        if (f[1] & LEG_DOWN_REQUEST) {
            return DOWN_REQUEST;
        }
        if ((f[1] & LEG_BRAKE_ALL) == LEG_BRAKE_ALL) {
            return DOWN_STOP;
        }
    }
    return DOWN_NONE;
}

/* A frame taken: a fresh command or a stop waits for leg_tick; a request marks the next
   up frame; a stale command is dropped and reported. */
static void rx_take(struct leg *leg, uint8_t kind)
{
    uint8_t age;
    uint8_t j;

    if (kind == DOWN_REQUEST) {
        ++leg->diag.requests;
        leg->info_due = 1u;
        return;
    }
    if (kind == DOWN_STOP) {
        ++leg->diag.stops;
        leg->pending = DOWN_STOP;
        return;
    }
    age = (uint8_t)((leg->counter - (leg->rx[1] >> 4)) & (LEG_SEQ_MODULO - 1u));
    if (age < 1u || age > LEG_MAX_AGE) {
        ++leg->diag.stale;
        leg->link_error = 1u;
        return;
    }
    ++leg->diag.commands;
    leg->pending = DOWN_COMMAND;
    leg->pending_head = leg->rx[1];
    leg->pending_age = age;
    for (j = 0; j < LEG_JOINTS; ++j) {
        leg->pending_level[j] = leg->rx[2u + j];
    }
}

/*
 * The parser decides on the oldest byte of its window once the window holds a whole
 * frame: in sync it expects a frame there and takes it as soon as it checks; a missing
 * sync byte or a failed check drops the oldest byte and hunts on, one byte at a time.
 * Hunting, a window that checks is taken only when the byte after it is a sync byte too
 * (it waits for that byte). This is the decision rule, and the moment of each decision, of
 * biped.hw.protocol.FrameParser, so the two count the same errors in the same control
 * periods however the bytes are split into reads.
 */
void leg_rx_byte(struct leg *leg, uint8_t byte)
{
    uint8_t kind;

    leg->rx[leg->rx_len++] = byte;
    while (leg->rx_len >= LEG_DOWN_FRAME_BYTES) {
        if (leg->rx[0] != LEG_DOWN_SYNC) {
            rx_lose_sync(leg, &leg->diag.sync_lost);
            rx_shift(leg);
            continue;
        }
        kind = down_check(leg);
        if (kind == DOWN_NONE) {
            rx_lose_sync(leg, &leg->diag.bad_crc);
            rx_shift(leg);
            continue;
        }
        if (leg->in_sync) {
            rx_take(leg, kind);
            leg->rx_len = 0u;
            return;
        }
        if (leg->rx_len == LEG_DOWN_FRAME_BYTES) {
            return; /* hunting: wait for the byte after it */
        }
        if (leg->rx[LEG_DOWN_FRAME_BYTES] == LEG_DOWN_SYNC) {
            rx_take(leg, kind);
            leg->in_sync = 1u;
            leg->rx[0] = leg->rx[LEG_DOWN_FRAME_BYTES];
            leg->rx_len = 1u;
            return;
        }
        rx_shift(leg); /* a chance match, not followed by a frame */
    }
}

void leg_rx(struct leg *leg, const uint8_t *data, uint16_t n)
{
    uint16_t i;

    for (i = 0; i < n; ++i) {
        leg_rx_byte(leg, data[i]);
    }
}

void leg_count_add(struct leg *leg, uint8_t joint, uint16_t delta)
{
    if (joint < LEG_JOINTS) {
        leg->count[joint] = (uint16_t)(leg->count[joint] + delta);
    }
}

void leg_counts(const struct leg *leg, uint16_t counts[LEG_JOINTS])
{
    uint8_t j;

    for (j = 0; j < LEG_JOINTS; ++j) {
        counts[j] = leg->count[j];
    }
}

void leg_tick_counts(struct leg *leg, const uint16_t counts[LEG_JOINTS],
                     uint8_t out[LEG_UP_FRAME_BYTES])
{
    uint8_t fresh = leg->pending == DOWN_COMMAND;
    uint8_t status;
    uint8_t j;

    if (fresh) {
        ++leg->diag.delay_periods[leg->pending_age];
        for (j = 0; j < LEG_JOINTS; ++j) {
            leg->level[j] = leg->pending_level[j];
        }
        leg->brake = leg->pending_head & LEG_BRAKE_ALL; /* bit 3 is not a brake */
        leg->booted = 0u;
        leg->watchdog = 0u;
        leg->idle_ticks = 0u;
    } else {
        if (leg->pending == DOWN_STOP) {
            leg_stop(leg); /* brakes, but is no command: the watchdog and BOOTED stay */
        }
        if (!leg->booted) {
            ++leg->diag.missed_periods;
        }
        if (leg->idle_ticks != 0xFFFFu) {
            ++leg->idle_ticks;
        }
        if (leg->idle_ticks == LEG_MAX_AGE) {
            leg_stop(leg); /* a quiet line: the last command is no longer fresh */
        }
    }
    leg->pending = DOWN_NONE;
    /* Before the first command the outputs are braked already: nothing to trip. */
    if (leg->idle_ticks > leg->watchdog_ticks && !leg->booted && !leg->watchdog) {
        leg->watchdog = 1u;
        ++leg->diag.watchdog_trips;
        leg_stop(leg);
    }
    status = (uint8_t)((leg->booted ? LEG_STATUS_BOOTED : 0u) |
                       (leg->watchdog ? LEG_STATUS_WATCHDOG : 0u) |
                       (leg->link_error ? LEG_STATUS_LINK_ERROR : 0u) |
                       (fresh ? 0u : LEG_STATUS_NO_COMMAND));
    leg->link_error = 0u;

    out[0] = LEG_UP_SYNC;
    if (leg->info_due) {
        leg->info_due = 0u;
        out[1] = (uint8_t)(((leg->counter & 0xFu) << 4) | LEG_STATUS_INFO);
        out[2] = leg->leg_id;
        out[3] = LEG_PROTOCOL_VERSION;
        out[4] = (uint8_t)((leg->counter >> 4) & 0xFFu);
        out[5] = (uint8_t)((leg->counter >> 12) & 0xFFu);
        out[6] = (uint8_t)((leg->counter >> 20) & 0xFFu);
        out[7] = (uint8_t)(((leg->counter >> 28) & 0x0Fu) | (uint32_t)status << 4);
    } else {
        out[1] = (uint8_t)(((leg->counter & 0xFu) << 4) | status);
        for (j = 0; j < LEG_JOINTS; ++j) {
            out[2u + 2u * j] = (uint8_t)(counts[j] & 0xFFu); /* little-endian, as the AVR */
            out[3u + 2u * j] = (uint8_t)(counts[j] >> 8);
        }
    }
    out[LEG_UP_FRAME_BYTES - 1u] = leg_crc8(out, LEG_UP_FRAME_BYTES - 1u, 0xFFu);
    leg->counter = leg->counter + 1u;
}

void leg_tick(struct leg *leg, uint8_t out[LEG_UP_FRAME_BYTES])
{
    uint16_t counts[LEG_JOINTS];

    leg_counts(leg, counts);
    leg_tick_counts(leg, counts, out);
}

uint8_t leg_level(const struct leg *leg, uint8_t joint)
{
    return joint < LEG_JOINTS ? leg->level[joint] : 0u;
}

uint8_t leg_brake(const struct leg *leg)
{
    return leg->brake;
}

int16_t leg_count(const struct leg *leg, uint8_t joint)
{
    uint16_t raw = joint < LEG_JOINTS ? leg->count[joint] : 0u;

    /* Two's complement without relying on an implementation-defined conversion. */
    return raw < 0x8000u ? (int16_t)raw : (int16_t)(-(int16_t)(0xFFFFu - raw) - 1);
}

uint32_t leg_counter(const struct leg *leg)
{
    return leg->counter;
}

const struct leg_diag *leg_diagnostics(const struct leg *leg)
{
    return &leg->diag;
}

size_t leg_state_size(void)
{
    return sizeof(struct leg);
}

size_t leg_diag_size(void)
{
    return sizeof(struct leg_diag);
}
