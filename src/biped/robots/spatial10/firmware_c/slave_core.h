/*
 * slave_core.h - the portable core of one spatial10 slave board (seed 001, section 5.2).
 *
 * Each of the three slaves (a PIC18F4431) drives three or four joints: it reads each joint's
 * potentiometer with its 10-bit ADC, runs the LQ servo with observer of section 5.1 on it
 * every 1 ms sample and sets the joint's H-bridge through a PWM duty. This core is that
 * program without the chip: the same law, in the same order of operations, as the Python
 * slave (biped.robots.spatial10.firmware.Spatial10Slave), so the host tests can compare the
 * two sample for sample.
 *
 *   bus messages   slave_hear: the master's general-call reference broadcast
 *                  (address 0, command 0x01, sample u16, ten int16 angles in 1e-4 rad,
 *                  CRC-8: 25 bytes) and its brake broadcast (command 0x02)
 *   ADC            code -> angle: (code / (2^bits - 1) - 0.5) * range + centre
 *   joint servo    V(k) = s(k) + K1e (r - y) + K1x x_hat(k),  s(k+1) = s(k) + K1e (r - y),
 *                  x_hat(k+1) = Phi x_hat + Gamma V + L (y - C x_hat)   (5.8), (5.12)
 *                  started at the first fresh reference from x_hat = (y, 0, 0), V(-1) = 0
 *   bridge         V clipped to +-bridge_v; 0 V while braked or when no reference came
 *                  for more than SLAVE_WATCHDOG_SAMPLES samples (the servo then restarts)
 *   PWM            locked antiphase: duty = 1/2 + V / (2 bridge_v), as a count of
 *                  pwm_full (slave_duty)
 *   status read    slave_status: address << 1 | 1, status bits, the joints' ADC codes
 *                  (u16 little-endian), CRC-8
 *
 * CRC-8: polynomial 0x2F, initial 0xFF, MSB first, no final XOR (biped.hw.crc.crc8).
 *
 * Arithmetic: SLAVE_REAL (double unless defined otherwise). The Python slave computes in
 * IEEE double; on the host this core does too. Compilers for the PIC18 (SDCC, XC8) give
 * 32-bit floats for both float and double: build with -DSLAVE_REAL=float to see what that
 * does to the voltages (docs/firmware.md gives the figures). The interface passes doubles.
 *
 * Portable C99: no hardware headers, no dynamic memory, one fixed-size state struct; call
 * everything from one context. The chip's side (pins, ADC, PWM, I2C registers, the 1 ms
 * tick) is pic18f4431.c, which is not compiled on the host.
 */
#ifndef SLAVE_CORE_H
#define SLAVE_CORE_H

#include <stddef.h>
#include <stdint.h>

#ifndef SLAVE_REAL
#define SLAVE_REAL double
#endif
typedef SLAVE_REAL slave_real;

#define SLAVE_MAX_JOINTS 4
#define SLAVE_REFS 10                /* angles in one broadcast */
#define SLAVE_REFS_BYTES 25          /* the broadcast's length */
#define SLAVE_CMD_REFS 0x01u
#define SLAVE_CMD_BRAKE 0x02u
#define SLAVE_WATCHDOG_SAMPLES 10u   /* brake after more samples than this without refs */
#define SLAVE_STATUS_FRESH 0x01u
#define SLAVE_STATUS_BRAKED 0x02u
#define SLAVE_STATUS_BAD_MESSAGE 0x04u

/* One joint's servo and observer (state theta, theta-dot, theta-double-dot). */
struct slave_design {
    slave_real phi[9];   /* Phi, row-major */
    slave_real gamma[3]; /* Gamma */
    slave_real gain[3];  /* observer gain L */
    slave_real c[3];     /* output row C */
    slave_real k_x[3];   /* K1x [V per state unit] */
    slave_real k_e;      /* K1e [V/rad] */
};

struct slave_joint {
    struct slave_design design;
    slave_real x_hat[3]; /* observer estimate x_hat(k) */
    slave_real s;        /* V(k-1) - K1x x_hat(k-1): the summed error term */
    slave_real ref_rad;  /* the last broadcast's reference */
    uint8_t ref_index;   /* which of the broadcast's ten angles is this joint's */
};

struct slave {
    struct slave_joint joint[SLAVE_MAX_JOINTS];
    slave_real range_rad;  /* potentiometer travel */
    slave_real centre_rad; /* angle at mid-travel */
    slave_real bridge_v;   /* the bridge's voltage bound */
    uint32_t age;          /* samples since the last broadcast (saturates) */
    uint32_t bad_messages; /* general-call messages that were neither refs nor brake */
    uint16_t adc_max;      /* 2^bits - 1 */
    uint16_t pwm_full;     /* duty count of 100 % */
    uint8_t address;       /* 7-bit bus address */
    uint8_t joints;        /* 1..SLAVE_MAX_JOINTS */
    uint8_t has_refs;      /* a broadcast came since the last brake */
    uint8_t running;       /* the servos are started (their state is valid) */
};

/* Power-up: braked, no references. ref_index[i]: joint i's angle in the broadcast.
 * Returns 0, or 1 if an argument is out of range (joints, ref_index, adc_bits 1-16). */
int slave_init(struct slave *sl, uint8_t address, uint8_t joints, const uint8_t *ref_index,
               uint8_t adc_bits, double range_rad, double centre_rad, double bridge_v,
               uint16_t pwm_full);

/* Joint i's servo design (arrays as in struct slave_design). Returns 1 if i is out of range. */
int slave_set_design(struct slave *sl, uint8_t i, const double *phi, const double *gamma,
                     const double *gain, const double *c, const double *k_x, double k_e);

/* A general-call message on the bus (len bytes). */
void slave_hear(struct slave *sl, const uint8_t *message, uint16_t len);

/* Drop the references: 0 V from the next sample until a broadcast. */
void slave_brake(struct slave *sl);

/* One sample: the joints' ADC codes in, voltages [V] and PWM duty counts out. */
void slave_control(struct slave *sl, const uint16_t *codes, double *volts, uint16_t *duty);

/* The answer to a status read, written to out (3 + 2 * joints bytes); returns its length. */
uint8_t slave_status(const struct slave *sl, const uint16_t *codes, uint8_t *out);

/* Joint angle [rad] of an ADC code. */
double slave_angle(const struct slave *sl, uint16_t code);

/* PWM duty count (0..pwm_full) of a voltage within the bridge's bound. */
uint16_t slave_duty(const struct slave *sl, double volts);

/* General-call messages counted as bad since the power-up. */
uint32_t slave_bad_messages(const struct slave *sl);

uint8_t slave_crc8(const uint8_t *data, uint16_t len, uint8_t crc);
size_t slave_state_size(void);
size_t slave_real_size(void);

#endif
