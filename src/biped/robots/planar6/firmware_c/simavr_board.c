/*
 * simavr_board.c - one planar6 leg board: the AVR image (leg.elf) on simavr's ATmega16, for
 * the PC (biped.robots.planar6.avr_firmware loads it with ctypes; docs/firmware.md).
 *
 * The board's world is a queue of timed events, in chip cycles: bytes that reach the USART's
 * receiver, and levels on the encoder pins (channel A on PB2/INT2, PD2/INT0, PD3/INT1,
 * channel B on PA0-PA2). sb_run steps the chip to a cycle, delivering each event at its
 * cycle (one simavr cycle timer at the next event, so a sleeping chip wakes exactly then).
 * The bytes the USART sends are kept with the cycle of their UDR write; the outputs
 * (OCR1B, OCR1A, OCR2, PORTA, DDRA) are read from the data space.
 *
 * What simavr 1.6's atmega16 lacks, added here before the image runs:
 *   - Timer0's WGM bits: its core declares Timer0 without CTC (a copy of the ATmega8's,
 *     which has none; fixed upstream after 1.6), so the 10 ms tick would come every
 *     256 x 1024 cycles instead of 72 x 1024;
 *   - 8N1 frames: simavr counts a parity bit whether or not one is set (11 bits a byte);
 *     the USART is held at the byte time of the rate the image is built for (10 bits; the
 *     image's UBRR is in the statistics, to check).
 *   - phase-correct 8-bit PWM (Timer1 and Timer2, mode 1) is a TODO there: the timers get
 *     simavr's dual-slope 8-bit mode (without it they would overflow every cycle).
 * The compare registers are read back, not the OC pins' waveform.
 *
 * Measured while running: the longest interrupts-off window after the first sei, the
 * lowest stack pointer, the cycles from each Timer0 compare interrupt to the next sleep
 * (a period's work, interrupts included), the longest wait of a received byte for its
 * interrupt, and the cycles of the boot's milestones.
 */
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <simavr/avr_eeprom.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_timer.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_cycle_timers.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_interrupts.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>

#define SB_RAM_START 0x60u
#define SB_RAM_END 0x45Fu
#define SB_PAINT 0xA5u
#define SB_TX_MAX 4096u
#define SB_SNAP 16u
/* ATmega16 data-space addresses (I/O address + 0x20) and vector numbers (iom16.h). */
#define SB_TCCR0 0x53u
#define SB_SPL 0x5Du
#define SB_SPH 0x5Eu
#define SB_VEC_RXC 11u
#define SB_VEC_TICK 19u

enum { EV_BYTE = 0, EV_PIN = 1 };

struct sb_event {
    uint64_t cycle;
    uint64_t order;
    uint8_t kind, port, pin, value;
};

struct sb_stats {
    uint64_t cycle;
    uint64_t reset_cycle;      /* cycle of the last power-up (simavr's cycle runs on) */
    uint64_t first_sei;        /* cycle of the boot's sei (0: not yet) */
    uint64_t first_tick;       /* cycle of the first Timer0 compare interrupt */
    uint64_t first_tx;         /* cycle of the first UDR write */
    uint64_t last_tick;        /* cycle of the last one */
    uint64_t ticks;            /* Timer0 compare interrupts taken */
    uint64_t work_sum;         /* cycles from tick to sleep, summed over the ticks */
    uint64_t work_max;         /* the longest */
    uint64_t cli_max;          /* longest interrupts-off window after the first sei */
    uint64_t rx_latency_max;   /* longest RXC raise to RXC interrupt, cycles */
    uint64_t rx_bytes;         /* RXC interrupts taken */
    uint16_t sp_min;           /* lowest stack pointer seen */
    uint8_t ubrrl;             /* the baud register the image set */
    uint16_t stack_painted_low; /* lowest address above bss_end whose paint is gone */
    uint8_t state;             /* simavr's cpu state */
};

struct sb_board {
    avr_t *avr;
    avr_irq_t *pins[4][8]; /* A..D */
    avr_irq_t *uart_in;
    uint8_t driven[4], level[4]; /* pins the world drives on ports A..D, and their levels */
    struct sb_event *events;
    size_t n_events, cap_events, next_event;
    uint64_t order;
    uint8_t tx[SB_TX_MAX];
    uint64_t tx_cycle[SB_TX_MAX];
    uint8_t tx_snap[SB_TX_MAX][SB_SNAP]; /* the transmit buffer at each byte's UDR write */
    uint16_t snap_addr, snap_size;
    size_t n_tx;
    avr_uart_t *uart;
    uint64_t cycles_per_byte;
    struct sb_stats st;
    uint64_t tick_start, cli_start, rx_raised;
    int in_tick, ever_sei, cli_open;
    uint16_t bss_end;
};

static void on_tx(avr_irq_t *irq, uint32_t value, void *param)
{
    struct sb_board *b = param;
    (void)irq;
    if (b->st.first_tx == 0u) {
        b->st.first_tx = b->avr->cycle;
    }
    if (b->n_tx < SB_TX_MAX) {
        b->tx[b->n_tx] = (uint8_t)value;
        b->tx_cycle[b->n_tx] = b->avr->cycle;
        memcpy(b->tx_snap[b->n_tx], b->avr->data + b->snap_addr, b->snap_size);
        b->n_tx++;
    }
}

static void on_tick(avr_irq_t *irq, uint32_t value, void *param)
{
    struct sb_board *b = param;
    (void)irq;
    if (value) { /* the vector starts running */
        if (b->st.first_tick == 0u) {
            b->st.first_tick = b->avr->cycle;
        }
        b->tick_start = b->avr->cycle;
        b->st.last_tick = b->avr->cycle;
        b->in_tick = 1;
        b->st.ticks++;
    }
}

static void on_rx_pending(avr_irq_t *irq, uint32_t value, void *param)
{
    struct sb_board *b = param;
    (void)irq;
    if (value) {
        b->rx_raised = b->avr->cycle;
    }
}

static void on_rx_running(avr_irq_t *irq, uint32_t value, void *param)
{
    struct sb_board *b = param;
    (void)irq;
    if (value) {
        uint64_t wait = b->avr->cycle - b->rx_raised;
        if (wait > b->st.rx_latency_max) {
            b->st.rx_latency_max = wait;
        }
        b->st.rx_bytes++;
    }
}

static int cmp_event(const void *pa, const void *pb)
{
    const struct sb_event *a = pa, *b = pb;
    if (a->cycle != b->cycle) {
        return a->cycle < b->cycle ? -1 : 1;
    }
    return a->order < b->order ? -1 : (a->order > b->order);
}

static avr_cycle_count_t on_event(avr_t *avr, avr_cycle_count_t when, void *param);

static void arm(struct sb_board *b)
{
    avr_cycle_timer_cancel(b->avr, on_event, b);
    if (b->next_event < b->n_events) {
        uint64_t at = b->events[b->next_event].cycle;
        uint64_t now = b->avr->cycle;
        avr_cycle_timer_register(b->avr, at > now ? at - now : 1u, on_event, b);
    }
}

static void deliver(struct sb_board *b)
{
    while (b->next_event < b->n_events && b->events[b->next_event].cycle <= b->avr->cycle) {
        struct sb_event *e = &b->events[b->next_event++];
        if (e->kind == EV_BYTE) {
            avr_raise_irq(b->uart_in, e->value);
        } else {
            uint8_t mask = (uint8_t)(1u << e->pin);
            if (b->driven[e->port] & mask) {
                /* simavr lets a pull-up (PORT bit of an input) win over the pin's IRQ at
                   every write of PORT; a pin declared external keeps the level driven. */
                avr_ioport_external_t ext;
                b->level[e->port] = (uint8_t)((b->level[e->port] & ~mask) | (e->value ? mask : 0u));
                ext.name = (unsigned long)('A' + e->port);
                ext.mask = b->driven[e->port];
                ext.value = b->level[e->port];
                avr_ioctl(b->avr, AVR_IOCTL_IOPORT_SET_EXTERNAL((char)('A' + e->port)), &ext);
            }
            avr_raise_irq(b->pins[e->port][e->pin], e->value);
        }
    }
    if (b->next_event == b->n_events) {
        b->n_events = b->next_event = 0u;
    }
}

static avr_cycle_count_t on_event(avr_t *avr, avr_cycle_count_t when, void *param)
{
    struct sb_board *b = param;
    (void)avr;
    (void)when;
    deliver(b);
    if (b->next_event < b->n_events) {
        uint64_t at = b->events[b->next_event].cycle;
        return at > b->avr->cycle ? at : b->avr->cycle + 1u;
    }
    return 0;
}

static avr_cycle_count_t on_stop(avr_t *avr, avr_cycle_count_t when, void *param)
{
    (void)avr;
    (void)when;
    (void)param;
    return 0; /* only wakes sb_run's loop at its target */
}

static void patch_core(struct sb_board *b)
{
    avr_io_t *io;
    for (io = b->avr->io_port; io; io = io->next) {
        if (io->kind && strcmp(io->kind, "timer") == 0) {
            avr_timer_t *t = (avr_timer_t *)io;
            if (t->name == '0' && t->wgm[1].reg == 0u) {
                t->wgm[0] = (avr_regbit_t){.reg = SB_TCCR0, .bit = 6, .mask = 1};
                t->wgm[1] = (avr_regbit_t){.reg = SB_TCCR0, .bit = 3, .mask = 1};
                t->wgm_op[2] = (avr_timer_wgm_t)AVR_TIMER_WGM_CTC();
            }
            if ((t->name == '1' || t->name == '2') && t->wgm_op[1].size == 0u) {
                /* mode 1, phase-correct 8-bit PWM, is a TODO in simavr 1.6: without a
                   size the timer would overflow every cycle. Its dual-slope 8-bit mode
                   counts the same way (0-255-0). */
                t->wgm_op[1] = (avr_timer_wgm_t)AVR_TIMER_WGM_FCPWM8();
            }
        } else if (io->kind && strcmp(io->kind, "uart") == 0) {
            b->uart = (avr_uart_t *)io;
        }
    }
}

static void quiet(avr_t *avr, const int level, const char *format, va_list args)
{
    (void)avr;
    (void)level;
    (void)format;
    (void)args;
}

static void no_wait(avr_t *avr, avr_cycle_count_t how_long)
{
    (void)avr;
    (void)how_long;
}

static void paint(struct sb_board *b)
{
    memset(b->avr->data + SB_RAM_START, SB_PAINT, SB_RAM_END - SB_RAM_START + 1u);
}

void sb_reset(struct sb_board *b);

struct sb_board *sb_new(const char *elf_path, uint32_t frequency, uint16_t bss_end)
{
    elf_firmware_t fw;
    struct sb_board *b;
    int port, pin;

    memset(&fw, 0, sizeof fw);
    avr_global_logger_set(quiet); /* simavr logs its loading and its errors on stdout */
    if (elf_read_firmware(elf_path, &fw) != 0) {
        return NULL;
    }
    b = calloc(1, sizeof *b);
    if (!b) {
        return NULL;
    }
    b->avr = avr_make_mcu_by_name("atmega16");
    if (!b->avr) {
        free(b);
        return NULL;
    }
    avr_init(b->avr);
    b->avr->log = 0;
    b->avr->sleep = no_wait; /* simavr's own waits out a sleep in real time */
    fw.frequency = frequency;
    avr_load_firmware(b->avr, &fw);
    b->avr->frequency = frequency;
    b->bss_end = bss_end;
    patch_core(b);
    for (port = 0; port < 4; ++port) {
        for (pin = 0; pin < 8; ++pin) {
            b->pins[port][pin] = avr_io_getirq(b->avr, AVR_IOCTL_IOPORT_GETIRQ((char)('A' + port)), pin);
        }
    }
    b->uart_in = avr_io_getirq(b->avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    avr_irq_register_notify(avr_io_getirq(b->avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                            on_tx, b);
    avr_irq_register_notify(avr_get_interrupt_irq(b->avr, SB_VEC_TICK) + AVR_INT_IRQ_RUNNING,
                            on_tick, b);
    avr_irq_register_notify(avr_get_interrupt_irq(b->avr, SB_VEC_RXC) + AVR_INT_IRQ_PENDING,
                            on_rx_pending, b);
    avr_irq_register_notify(avr_get_interrupt_irq(b->avr, SB_VEC_RXC) + AVR_INT_IRQ_RUNNING,
                            on_rx_running, b);
    sb_reset(b);
    return b;
}

/* A power-up: the chip's reset (the EEPROM keeps its contents), the statistics cleared,
   the RAM painted, the event queue and sent bytes dropped. */
void sb_reset(struct sb_board *b)
{
    avr_cycle_timer_cancel(b->avr, on_event, b);
    avr_reset(b->avr);
    paint(b);
    b->n_events = b->next_event = 0u;
    b->n_tx = 0u;
    memset(&b->st, 0, sizeof b->st);
    b->st.reset_cycle = b->avr->cycle;
    b->st.sp_min = 0xFFFFu;
    b->in_tick = b->ever_sei = b->cli_open = 0;
}

void sb_free(struct sb_board *b)
{
    if (b) {
        avr_terminate(b->avr);
        free(b->avr);
        free(b->events);
        free(b);
    }
}

uint64_t sb_cycle(struct sb_board *b) { return b->avr->cycle; }

static int push(struct sb_board *b, uint64_t cycle, uint8_t kind, uint8_t port, uint8_t pin,
                uint8_t value)
{
    if (b->n_events == b->cap_events) {
        size_t cap = b->cap_events ? 2u * b->cap_events : 256u;
        struct sb_event *grown = realloc(b->events, cap * sizeof *grown);
        if (!grown) {
            return -1;
        }
        b->events = grown;
        b->cap_events = cap;
    }
    b->events[b->n_events++] = (struct sb_event){cycle, b->order++, kind, port, pin, value};
    return 0;
}

/* A byte whose stop bit ends at `cycle`: given to the USART one byte time earlier, since
   simavr raises RXC a byte time after the byte is handed to it. */
int sb_byte(struct sb_board *b, uint64_t cycle, uint8_t value, uint64_t byte_cycles)
{
    uint64_t at = cycle > byte_cycles ? cycle - byte_cycles : 0u;
    return push(b, at, EV_BYTE, 0, 0, value);
}

/* The pins of a port (0..3 for A..D) the world drives: their level is the last sb_pin's,
   whatever the image's pull-ups. */
int sb_drive(struct sb_board *b, uint8_t port, uint8_t mask)
{
    avr_ioport_external_t ext;
    if (port > 3u) {
        return -1;
    }
    b->driven[port] = mask;
    ext.name = (unsigned long)('A' + port);
    ext.mask = mask;
    ext.value = b->level[port] & mask;
    return avr_ioctl(b->avr, AVR_IOCTL_IOPORT_SET_EXTERNAL((char)('A' + port)), &ext);
}

/* A pin level at `cycle`: port 0..3 for A..D. */
int sb_pin(struct sb_board *b, uint64_t cycle, uint8_t port, uint8_t pin, uint8_t value)
{
    if (port > 3u || pin > 7u) {
        return -1;
    }
    return push(b, cycle, EV_PIN, port, pin, value ? 1u : 0u);
}

static void track(struct sb_board *b)
{
    avr_t *avr = b->avr;
    uint16_t sp;

    if (avr->state == cpu_Sleeping) {
        if (b->in_tick) {
            uint64_t work = avr->cycle - b->tick_start;
            b->st.work_sum += work;
            if (work > b->st.work_max) {
                b->st.work_max = work;
            }
            b->in_tick = 0;
        }
        return;
    }
    sp = (uint16_t)(avr->data[SB_SPL] | (avr->data[SB_SPH] << 8));
    if (sp < b->st.sp_min && sp >= SB_RAM_START) {
        b->st.sp_min = sp;
    }
    if (avr->sreg[S_I]) {
        if (!b->ever_sei) {
            b->ever_sei = 1;
            b->st.first_sei = avr->cycle;
        }
        if (b->cli_open) {
            uint64_t off = avr->cycle - b->cli_start;
            if (off > b->st.cli_max) {
                b->st.cli_max = off;
            }
            b->cli_open = 0;
        }
    } else if (b->ever_sei && !b->cli_open) {
        b->cli_open = 1;
        b->cli_start = avr->cycle;
    }
}

static void fix_uart(struct sb_board *b)
{
    /* 8N1 is 10 bits a byte; simavr 1.6 counts 11 (a parity bit always): the USART runs at
       the byte time of the rate the image is built for (sb_set_byte_cycles). */
    if (b->uart && b->cycles_per_byte && b->uart->cycles_per_byte != b->cycles_per_byte) {
        b->uart->cycles_per_byte = b->cycles_per_byte;
    }
}

void sb_set_byte_cycles(struct sb_board *b, uint64_t cycles) { b->cycles_per_byte = cycles; }

/* Step the chip until its cycle reaches `until`; with `finish_tick`, on until the work of
   a tick that has started is done (the chip sleeps again), at most to `limit`. Returns simavr's cpu state. */
int sb_run(struct sb_board *b, uint64_t until, int finish_tick, uint64_t limit)
{
    avr_t *avr = b->avr;

    deliver(b);
    if (b->next_event < b->n_events) {
        qsort(b->events + b->next_event, b->n_events - b->next_event, sizeof *b->events, cmp_event);
    }
    arm(b);
    for (;;) {
        if (avr->cycle >= until) {
            if (!finish_tick || !b->in_tick || avr->cycle >= limit) {
                break;
            }
        }
        if (avr->state == cpu_Sleeping) {
            uint64_t to = avr->cycle < until ? until : limit;
            avr_cycle_timer_cancel(avr, on_stop, b);
            avr_cycle_timer_register(avr, to > avr->cycle ? to - avr->cycle : 1u, on_stop, b);
        }
        int state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed) {
            break;
        }
        fix_uart(b);
        track(b);
    }
    avr_cycle_timer_cancel(avr, on_stop, b);
    return avr->state;
}

/* Which RAM bytes (the image's transmit buffer) to copy at each UDR write. */
int sb_set_snapshot(struct sb_board *b, uint16_t addr, uint16_t size)
{
    if (size > SB_SNAP || (uint32_t)addr + size > SB_RAM_END + 1u) {
        return -1;
    }
    b->snap_addr = addr;
    b->snap_size = size;
    return 0;
}

/* The bytes sent since the last call, the cycles of their UDR writes and the transmit
   buffer at each (SB_SNAP bytes a write). */
size_t sb_take_tx(struct sb_board *b, uint8_t *bytes, uint64_t *cycles, uint8_t *snaps, size_t max)
{
    size_t n = b->n_tx < max ? b->n_tx : max;
    memcpy(bytes, b->tx, n);
    memcpy(cycles, b->tx_cycle, n * sizeof *cycles);
    memcpy(snaps, b->tx_snap, n * SB_SNAP);
    memmove(b->tx, b->tx + n, b->n_tx - n);
    memmove(b->tx_cycle, b->tx_cycle + n, (b->n_tx - n) * sizeof *cycles);
    memmove(b->tx_snap, b->tx_snap + n, (b->n_tx - n) * SB_SNAP);
    b->n_tx -= n;
    return n;
}

/* OCR1B, OCR1A, OCR2, PORTA, DDRA: motors 1-3's compare values, the brake port. */
void sb_outputs(struct sb_board *b, uint8_t out[5])
{
    const uint8_t *d = b->avr->data;
    out[0] = d[0x48]; /* OCR1BL */
    out[1] = d[0x4A]; /* OCR1AL */
    out[2] = d[0x43]; /* OCR2 */
    out[3] = d[0x3B]; /* PORTA */
    out[4] = d[0x3A]; /* DDRA */
}

int sb_eeprom(struct sb_board *b, uint16_t addr, uint8_t *buf, uint16_t n, int write)
{
    avr_eeprom_desc_t d = {.ee = buf, .offset = addr, .size = n};
    return avr_ioctl(b->avr, write ? AVR_IOCTL_EEPROM_SET : AVR_IOCTL_EEPROM_GET, &d);
}

void sb_stats(struct sb_board *b, struct sb_stats *out)
{
    uint16_t a;
    b->st.cycle = b->avr->cycle;
    b->st.state = (uint8_t)b->avr->state;
    b->st.ubrrl = b->avr->data[0x29];
    b->st.stack_painted_low = 0u;
    for (a = b->bss_end; a <= SB_RAM_END; ++a) {
        if (b->avr->data[a] != SB_PAINT) {
            b->st.stack_painted_low = a;
            break;
        }
    }
    *out = b->st;
}

/* n bytes of the data space from addr (RAM, registers). */
void sb_peek(struct sb_board *b, uint16_t addr, uint8_t *buf, uint16_t n)
{
    uint16_t i;
    for (i = 0; i < n && (uint32_t)addr + i <= SB_RAM_END; ++i) {
        buf[i] = b->avr->data[addr + i];
    }
}

size_t sb_stats_size(void) { return sizeof(struct sb_stats); }
