/*
 * avr_atmega16.c - the planar6 leg board on an ATmega16 (seed 000, sections 2.2.1-2.3.1):
 * the hardware around the portable core of leg_core.c, and the main loop.
 *
 * Pin map (docs/firmware.md has the wiring table):
 *
 *   motor  encoder A (count)   encoder B (direction)  PWM -> LMD18200 DIRECTION  BRAKE
 *   1      INT2 / PB2          PA0                    OC1B / PD4 (OCR1B)          PA4
 *   2      INT0 / PD2          PA1                    OC1A / PD5 (OCR1A)          PA5
 *   3      INT1 / PD3          PA2                    OC2  / PD7 (OCR2)           PA6
 *   USART  RXD / PD0, TXD / PD1 (through the MAX232 of section 2.2.3)
 *
 * Channel A on INT2, INT0, INT1 and the PWM on OCR1B, OCR1A, OCR2 are section 2.2.2's.
 * Section 2.2.2 puts channel B on PB2, PB7 and PD4, which cannot be right: PB2 is INT2
 * itself, PD4 is OC1B (motor 1's PWM) and PB7 is the SCK line of in-system programming.
 * Channel B and the brakes are therefore on free PORTA pins (assumed). Section 2.2.1 ties
 * each LMD18200's PWM input to 5 V and drives its DIRECTION input with the PWM ("locked
 * antiphase": 50 % duty is 0 V); its BRAKE input is active high. Pull the BRAKE lines up
 * to 5 V (10 kOhm) so that a board in reset, whose pins float, brakes its motors.
 *
 * Clock: the thesis gives none. F_CPU defaults to a 7.3728 MHz crystal (assumed), which
 * divides into 9600 bit/s exactly (UBRR = 47) and into a 100 Hz tick exactly (Timer0,
 * clk/1024, 72 counts). Another crystal works if its baud and tick errors are small: the
 * build stops when the tick is off by more than 1 % and setbaud.h warns beyond 2 %.
 *
 * Frame numbers: the high 16 bits of the board's 32-bit frame number are a block kept in
 * EEPROM (address 0, a uint16). At power-up the board starts at the stored block and,
 * before its first frame, stores the block two ahead (leg_next_block); whenever its number
 * enters a new block it stores the next two-ahead value, one byte a period, high byte
 * first, so that a power loss mid-write leaves a value no smaller than the old one. So no
 * boot ever reuses a frame number, and a command recorded before a reset never checks
 * after it. Erased EEPROM (0xFFFF) counts as block 0: program with the EESAVE fuse set, or
 * a re-flash restarts the numbering.
 *
 * Each 10 ms period (Timer0 compare match), the main loop
 *   1. hands every received byte to the parser (leg_rx_byte),
 *   2. snapshots the three counters with interrupts off and runs leg_tick_counts, which
 *      latches the newest command, runs the watchdog and builds the up frame,
 *   3. writes the latched compare values and brake bits to the timers and PORTA,
 *   4. starts sending the up frame, unless the USART is still sending the last one (the
 *      frame is then skipped, its sequence number used up, as the emulator does).
 * Between events the CPU sleeps in idle mode.
 */
#ifndef F_CPU
#define F_CPU 7372800UL
#endif
#ifndef BAUD
#define BAUD 9600UL /* seed 000, section 2.2.3 */
#endif
#define BAUD_TOL 2
/* Which leg this board drives (the info frames say it, and the CRCs are keyed with it):
   build with LEG=right or LEG=left (the Makefile passes -DLEG_ID). No default: a board
   flashed for the wrong leg is what the PC's identity check refuses. */
#ifndef LEG_ID
#error "define LEG_ID: make avr LEG=right (1) or LEG=left (2)"
#endif

#include <avr/eeprom.h>
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <util/atomic.h>
#include <util/setbaud.h>

#include "leg_core.h"

/* Control period: 100 Hz (seed 000, section 2.2.3: "a sampling rate of 100Hz"). */
#define TICK_HZ 100UL
#define TICK_PRESCALE 1024UL
#define TICK_COUNTS ((F_CPU + TICK_PRESCALE * TICK_HZ / 2UL) / (TICK_PRESCALE * TICK_HZ))
#if TICK_COUNTS < 2 || TICK_COUNTS > 256
#error "F_CPU gives no 100 Hz tick with Timer0 at clk/1024"
#endif
#if (TICK_COUNTS * TICK_PRESCALE * TICK_HZ > F_CPU + F_CPU / 100UL) || \
    (TICK_COUNTS * TICK_PRESCALE * TICK_HZ < F_CPU - F_CPU / 100UL)
#error "F_CPU gives a 100 Hz tick more than 1 % off"
#endif

/* Watchdog: brake after more than 10 periods (100 ms) without a command (assumed; it rides
   through a 50 ms stall of the link). */
#ifndef WATCHDOG_TICKS
#define WATCHDOG_TICKS 10u
#endif

/* Channel B inputs and brake outputs on PORTA. */
#define ENC_B1 PA0
#define ENC_B2 PA1
#define ENC_B3 PA2
#define BRAKE1 PA4
#define BRAKE2 PA5
#define BRAKE3 PA6
#define BRAKE_MASK (_BV(BRAKE1) | _BV(BRAKE2) | _BV(BRAKE3))

/* Counting sense: channel B low at channel A's rising edge counts up. Set bit i to count
   motor i + 1 the other way (or swap its A and B wires). */
#ifndef ENCODER_INVERT
#define ENCODER_INVERT 0u
#endif

#define RX_RING 32u /* bytes; a power of two. 6 bytes arrive per period at 9600 bit/s. */

static struct leg board;
static uint16_t EEMEM ee_block;   /* the block the next power-up starts at */
static uint16_t stored_block;     /* what ee_block holds (or is being written to) */
static uint8_t store_step;        /* 0 idle, 1 high byte next, 2 low byte next */
static volatile uint8_t rx_ring[RX_RING];
static volatile uint8_t rx_head; /* written by the RX interrupt */
static uint8_t rx_tail;          /* read by the main loop */
static volatile uint8_t tick_due;
static uint8_t tx_frame[LEG_UP_FRAME_BYTES];
static volatile uint8_t tx_next = LEG_UP_FRAME_BYTES; /* == size: the USART is idle */

/* Counter module (section 2.3.1): one count per rising edge of channel A, its sign read
   from channel B. */
static inline __attribute__((always_inline)) void edge(uint8_t joint, uint8_t pin)
{
    uint8_t backward = (uint8_t)((PINA & _BV(pin)) != 0u) ^ (uint8_t)((ENCODER_INVERT >> joint) & 1u);
    leg_count_edge(&board, joint, backward ? -1 : 1);
}

ISR(INT2_vect) { edge(0u, ENC_B1); }
ISR(INT0_vect) { edge(1u, ENC_B2); }
ISR(INT1_vect) { edge(2u, ENC_B3); }

ISR(TIMER0_COMP_vect) { tick_due = 1u; }

/* Communication module, receiving: bytes go to a ring; a byte that does not fit is dropped
   and the parser sees the gap as a CRC failure. Bytes with a framing error are kept: the
   CRC rejects their frame. */
ISR(USART_RXC_vect)
{
    uint8_t byte = UDR;
    uint8_t next = (uint8_t)((rx_head + 1u) & (RX_RING - 1u));

    if (next != rx_tail) {
        rx_ring[rx_head] = byte;
        rx_head = next;
    }
}

/* Communication module, sending: one byte each time the data register empties. */
ISR(USART_UDRE_vect)
{
    UDR = tx_frame[tx_next++];
    if (tx_next >= LEG_UP_FRAME_BYTES) {
        UCSRB &= (uint8_t)~_BV(UDRIE);
    }
}

/* Initialisation module (section 2.3.1): ports, USART, PWM, registers. */
static void init_ports(void)
{
    PORTA = BRAKE_MASK | _BV(ENC_B1) | _BV(ENC_B2) | _BV(ENC_B3); /* brakes on, pull-ups */
    DDRA = BRAKE_MASK;
    DDRB &= (uint8_t)~_BV(PB2); /* INT2 */
    PORTB |= _BV(PB2);
    DDRD = (uint8_t)((DDRD & ~(_BV(PD2) | _BV(PD3))) | _BV(PD4) | _BV(PD5) | _BV(PD7));
    PORTD |= _BV(PD2) | _BV(PD3); /* pull-ups on INT0, INT1 */
}

static void init_usart(void)
{
    UBRRH = UBRRH_VALUE;
    UBRRL = UBRRL_VALUE;
#if USE_2X
    UCSRA |= _BV(U2X);
#else
    UCSRA &= (uint8_t)~_BV(U2X);
#endif
    UCSRC = _BV(URSEL) | _BV(UCSZ1) | _BV(UCSZ0); /* 8 data bits, no parity, 1 stop bit */
    UCSRB = _BV(RXEN) | _BV(TXEN) | _BV(RXCIE);
}

/* PWM module: phase-correct 8-bit PWM, so that duty = compare value / 255 exactly (0 is
   always low, 255 always high), at F_CPU / 510 (14.5 kHz at 7.3728 MHz). Timer1 and
   Timer2 run from the same clock with the same prescaler. */
static void init_pwm(void)
{
    OCR1A = LEG_STOP_LEVEL;
    OCR1B = LEG_STOP_LEVEL;
    OCR2 = LEG_STOP_LEVEL;
    TCCR1A = _BV(COM1A1) | _BV(COM1B1) | _BV(WGM10); /* mode 1: phase correct, 8 bit */
    TCCR1B = _BV(CS10);                              /* clk/1 */
    TCCR2 = _BV(WGM20) | _BV(COM21) | _BV(CS20);     /* phase correct, clk/1 */
}

static void init_tick(void)
{
    OCR0 = (uint8_t)(TICK_COUNTS - 1u);
    TCCR0 = _BV(WGM01) | _BV(CS02) | _BV(CS00); /* CTC, clk/1024 */
    TIMSK |= _BV(OCIE0);
}

static void init_encoders(void)
{
    GICR &= (uint8_t)~(_BV(INT0) | _BV(INT1) | _BV(INT2));
    MCUCR |= _BV(ISC01) | _BV(ISC00) | _BV(ISC11) | _BV(ISC10); /* rising edges */
    MCUCSR |= _BV(ISC2);                                        /* rising edge */
    GIFR = _BV(INTF0) | _BV(INTF1) | _BV(INTF2); /* changing ISC2 may have set INTF2 */
    GICR |= _BV(INT0) | _BV(INT1) | _BV(INT2);
}

/* The PWM module takes the latched values. In phase-correct mode the compare registers
   are double-buffered and change at the top of the PWM cycle. */
static void write_outputs(void)
{
    uint8_t brake = leg_brake(&board);
    uint8_t pins = (uint8_t)(((brake & 1u) ? _BV(BRAKE1) : 0u) | ((brake & 2u) ? _BV(BRAKE2) : 0u) |
                             ((brake & 4u) ? _BV(BRAKE3) : 0u));

    OCR1B = leg_level(&board, 0u);
    OCR1A = leg_level(&board, 1u);
    OCR2 = leg_level(&board, 2u);
    PORTA = (uint8_t)((PORTA & ~BRAKE_MASK) | pins);
}

/* Keep ee_block at leg_next_block without blocking the loop: one byte a period, when the
   EEPROM is ready, high byte first. */
static void store_block(void)
{
    uint16_t next = leg_next_block(&board);

    if (store_step == 0u && next != stored_block) {
        stored_block = next;
        store_step = 1u;
    }
    if (store_step != 0u && eeprom_is_ready()) {
        if (store_step == 1u) {
            eeprom_update_byte((uint8_t *)&ee_block + 1, (uint8_t)(stored_block >> 8));
            store_step = 2u;
        } else {
            eeprom_update_byte((uint8_t *)&ee_block, (uint8_t)(stored_block & 0xFFu));
            store_step = 0u;
        }
    }
}

static void drain_rx(void)
{
    while (rx_tail != rx_head) {
        leg_rx_byte(&board, rx_ring[rx_tail]);
        rx_tail = (uint8_t)((rx_tail + 1u) & (RX_RING - 1u));
    }
}

static void period(void)
{
    uint16_t counts[LEG_JOINTS];
    uint8_t frame[LEG_UP_FRAME_BYTES];
    uint8_t i;

    drain_rx();
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE)
    {
        leg_counts(&board, counts); /* a 16-bit counter is two byte reads on the AVR */
    }
    leg_tick_counts(&board, counts, frame);
    write_outputs();
    store_block();
    if (tx_next >= LEG_UP_FRAME_BYTES) {
        for (i = 0; i < LEG_UP_FRAME_BYTES; ++i) {
            tx_frame[i] = frame[i];
        }
        tx_next = 0u;
        UCSRB |= _BV(UDRIE);
    }
}

int main(void)
{
    uint16_t block;

    init_ports(); /* brakes on first */
    init_pwm();
    block = eeprom_read_word(&ee_block);
    if (block == 0xFFFFu) {
        block = 0u; /* erased */
    }
    leg_init(&board, WATCHDOG_TICKS, LEG_ID, block);
    stored_block = leg_next_block(&board);
    eeprom_write_word(&ee_block, stored_block); /* before the first frame (blocks ~17 ms) */
    init_usart();
    init_encoders();
    init_tick();
    set_sleep_mode(SLEEP_MODE_IDLE);
    sei();
    for (;;) {
        drain_rx();
        if (tick_due) {
            tick_due = 0u;
            period();
        }
        cli();
        if (!tick_due && rx_tail == rx_head) {
            sleep_enable();
            sei(); /* the instruction after sei runs first: no wake-up is missed */
            sleep_cpu();
            sleep_disable();
        }
        sei();
    }
}
