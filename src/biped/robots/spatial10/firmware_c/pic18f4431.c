/*
 * pic18f4431.c - the PIC18F4431 side of a spatial10 slave: pins, ADC, power-control PWM,
 * the I2C slave port and the 1 ms tick, around the portable core (slave_core.c).
 *
 * NOT BUILT AND NEVER RUN. This file is the thin register layer a slave image needs; no
 * compiler on the project's build machines takes it (Debian's SDCC 4.2 has no PIC port:
 * "sdcc -mpic16" stops with "cannot generate code for target 'pic16'") and no simulator
 * runs it (gpsim 0.31 has no PIC18F4431). It is written for SDCC's pic16 port
 * (pic18fregs.h, __interrupt), from the PIC18F2331/2431/4331/4431 data sheet's register
 * names; check every setting against the data sheet before flashing. Everything the board
 * decides is in slave_core.c, which the host tests compare with the Python slave.
 *
 * Assumed board (seed 001 section 5.2 names the chip, not its wiring):
 *   - 40 MHz (10 MHz crystal, HS-PLL): Fcy = 10 MHz.
 *   - potentiometer of joint i on AN<i> (AN0-AN3), 0-5 V, Vref = AVdd/AVss.
 *   - bridge of joint i on the power-control PWM pair i (PWM0/1, PWM2/3, PWM4/5, PWM6/7),
 *     complementary outputs, locked antiphase (50 % is 0 V), edge-aligned, PTPER = 499:
 *     20 kHz, PDCi counts quarter cycles, so 100 % is 4 (PTPER + 1) = 2000 = PWM_FULL.
 *   - the master on the I2C pins (SCK/SCL, SDI/SDA) of the SSP in 7-bit slave mode.
 *     The bus protocol broadcasts the references to the general-call address 0; whether
 *     this chip's SSP (not an MSSP) answers the general call is to be checked on the data
 *     sheet: if it does not, the slaves need a write to their own address instead.
 */
#include <pic18fregs.h>
#include <stdint.h>

#include "slave_core.h"

#ifndef SLAVE_ADDRESS
#error "build with -DSLAVE_ADDRESS=0x10 (or 0x11, 0x12)"
#endif

#define JOINTS ((SLAVE_ADDRESS) == 0x10 ? 4u : 3u)
#define PWM_FULL 2000u
#define TICK_RELOAD (65536u - 10000u) /* Timer0, 1:1 at Fcy = 10 MHz: 1 ms */

static struct slave sl;
static volatile uint8_t tick;
static uint8_t rx[SLAVE_REFS_BYTES + 2];
static volatile uint8_t rx_len, rx_done;
static uint8_t tx[3 + 2 * SLAVE_MAX_JOINTS];
static volatile uint8_t tx_len, tx_at;
static uint16_t codes[SLAVE_MAX_JOINTS];

/* The design tables (Phi, Gamma, L, C, K1x, K1e of each joint of this board), generated
 * by biped.robots.spatial10.c_slave.designs_c_source (the Makefile's DESIGNS file); the
 * host tests compile that file with the core and compare it with the Python slave. */
extern void slave_load_designs(struct slave *s);

static void pwm_write(uint8_t joint, uint16_t duty)
{
    switch (joint) { /* the low byte first: the update is taken on the high byte's write */
    case 0: PDC0L = (uint8_t)duty; PDC0H = (uint8_t)(duty >> 8); break;
    case 1: PDC1L = (uint8_t)duty; PDC1H = (uint8_t)(duty >> 8); break;
    case 2: PDC2L = (uint8_t)duty; PDC2H = (uint8_t)(duty >> 8); break;
    default: PDC3L = (uint8_t)duty; PDC3H = (uint8_t)(duty >> 8); break;
    }
}

static uint16_t adc_read(uint8_t channel)
{
    ADCHS = (uint8_t)(channel & 0x03u); /* groups A-D: AN0-AN3 (assumed mapping) */
    ADCON0bits.ACMOD0 = channel & 1u;
    ADCON0bits.ACMOD1 = (channel >> 1) & 1u;
    ADCON0bits.GO = 1;
    while (ADCON0bits.GO)
        ;
    return (uint16_t)((uint16_t)ADRESH << 8 | ADRESL); /* right-justified, 10 bits */
}

static void init(void)
{
    static const uint8_t order[4] = {0, 1, 2, 3};
    uint8_t refs[SLAVE_MAX_JOINTS], i;
    for (i = 0; i < SLAVE_MAX_JOINTS; ++i) /* this board's joints among the ten angles */
        refs[i] = (uint8_t)((SLAVE_ADDRESS == 0x10 ? 0u : SLAVE_ADDRESS == 0x11 ? 4u : 7u) +
                            order[i]);
    slave_init(&sl, SLAVE_ADDRESS, JOINTS, refs, 10, 5.235987755982988, 0.0, 24.0, PWM_FULL);
    slave_load_designs(&sl);

    /* PWM first, at 50 % (0 V), before the outputs are enabled. */
    PTCON0 = 0x00;             /* edge-aligned, 1:1 */
    PTPERH = 499u >> 8;
    PTPERL = 499u & 0xFFu;
    for (i = 0; i < 4u; ++i)
        pwm_write(i, PWM_FULL / 2u);
    PWMCON0 = 0x40;            /* PWM0-PWM7 enabled, complementary pairs (assumed value) */
    PTCON1 = 0x80;             /* PTEN: time base on */

    ANSEL0 = 0x0F;             /* AN0-AN3 analogue */
    ADCON1 = 0x00;             /* AVdd/AVss references */
    ADCON2 = 0x80 | 0x06;      /* right-justified, Fosc/64 (assumed) */
    ADCON0 = 0x01;             /* ADON, single shot */

    SSPADD = (uint8_t)(SLAVE_ADDRESS << 1);
    SSPCON = 0x36;             /* SSPEN, CKP, 7-bit slave (SSPM = 0110) */
    PIE1bits.SSPIE = 1;

    T0CON = 0x88;              /* on, 16-bit, no prescaler */
    TMR0H = TICK_RELOAD >> 8;
    TMR0L = TICK_RELOAD & 0xFFu;
    INTCONbits.TMR0IE = 1;
    INTCONbits.PEIE = 1;
    INTCONbits.GIE = 1;
}

static void isr(void) __interrupt(1)
{
    if (INTCONbits.TMR0IF) {
        TMR0H = TICK_RELOAD >> 8;
        TMR0L = TICK_RELOAD & 0xFFu;
        INTCONbits.TMR0IF = 0;
        tick = 1;
    }
    if (PIR1bits.SSPIF) {
        uint8_t byte = SSPBUF; /* reading clears BF */
        PIR1bits.SSPIF = 0;
        if (!SSPSTATbits.D_A) { /* an address byte: a new message */
            rx_len = 0;
            if (SSPSTATbits.R_W) { /* a status read: the answer built at the tick */
                tx_at = 0;
                SSPBUF = tx_at < tx_len ? tx[tx_at++] : 0xFFu;
                SSPCONbits.CKP = 1;
                return;
            }
        } else if (SSPSTATbits.R_W) {
            SSPBUF = tx_at < tx_len ? tx[tx_at++] : 0xFFu;
            SSPCONbits.CKP = 1;
            return;
        }
        if (rx_len < sizeof rx)
            rx[rx_len++] = byte; /* the address byte too: the core checks it as byte 0 */
        if (rx_len == SLAVE_REFS_BYTES || (rx_len == 2u && rx[1] == SLAVE_CMD_BRAKE))
            rx_done = 1;
    }
}

void main(void)
{
    double volts[SLAVE_MAX_JOINTS];
    uint16_t duty[SLAVE_MAX_JOINTS];
    uint8_t i;
    init();
    for (;;) {
        while (!tick)
            ;
        tick = 0;
        if (rx_done) {
            slave_hear(&sl, rx, rx_len);
            rx_done = 0;
        }
        for (i = 0; i < JOINTS; ++i)
            codes[i] = adc_read(i);
        slave_control(&sl, codes, volts, duty);
        for (i = 0; i < JOINTS; ++i)
            pwm_write(i, duty[i]);
        tx_len = slave_status(&sl, codes, tx); /* the next status read's answer */
    }
}
