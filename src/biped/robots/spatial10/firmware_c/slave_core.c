/*
 * slave_core.c - the portable core of one spatial10 slave board (see slave_core.h).
 *
 * Every expression keeps the Python slave's order of operations (left to right, as numpy
 * evaluates them), so that on the host in double the two differ only where numpy's dot
 * products sum in another order: a few units in the last place.
 */
#include "slave_core.h"

#include <math.h>

#define ANGLE_RAD ((slave_real)1e-4) /* one unit of a broadcast angle */

uint8_t slave_crc8(const uint8_t *data, uint16_t len, uint8_t crc)
{
    uint16_t n;
    uint8_t bit;
    for (n = 0; n < len; ++n) {
        crc = (uint8_t)(crc ^ data[n]);
        for (bit = 0; bit < 8; ++bit)
            crc = (uint8_t)((crc & 0x80u) ? ((unsigned)crc << 1) ^ 0x2Fu : (unsigned)crc << 1);
    }
    return crc;
}

size_t slave_state_size(void) { return sizeof(struct slave); }

size_t slave_real_size(void) { return sizeof(slave_real); }

uint32_t slave_bad_messages(const struct slave *sl) { return sl->bad_messages; }

int slave_init(struct slave *sl, uint8_t address, uint8_t joints, const uint8_t *ref_index,
               uint8_t adc_bits, double range_rad, double centre_rad, double bridge_v,
               uint16_t pwm_full)
{
    uint8_t i, k;
    if (joints < 1 || joints > SLAVE_MAX_JOINTS || adc_bits < 1 || adc_bits > 16)
        return 1;
    for (i = 0; i < joints; ++i)
        if (ref_index[i] >= SLAVE_REFS)
            return 1;
    for (i = 0; i < SLAVE_MAX_JOINTS; ++i) {
        struct slave_joint *j = &sl->joint[i];
        for (k = 0; k < 9; ++k)
            j->design.phi[k] = 0;
        for (k = 0; k < 3; ++k) {
            j->design.gamma[k] = j->design.gain[k] = j->design.c[k] = j->design.k_x[k] = 0;
            j->x_hat[k] = 0;
        }
        j->design.k_e = 0;
        j->s = 0;
        j->ref_rad = 0;
        j->ref_index = i < joints ? ref_index[i] : 0;
    }
    sl->range_rad = (slave_real)range_rad;
    sl->centre_rad = (slave_real)centre_rad;
    sl->bridge_v = (slave_real)bridge_v;
    sl->adc_max = (uint16_t)((1ul << adc_bits) - 1u);
    sl->pwm_full = pwm_full;
    sl->address = (uint8_t)(address & 0x7Fu);
    sl->joints = joints;
    sl->bad_messages = 0;
    slave_brake(sl);
    return 0;
}

int slave_set_design(struct slave *sl, uint8_t i, const double *phi, const double *gamma,
                     const double *gain, const double *c, const double *k_x, double k_e)
{
    struct slave_design *d;
    uint8_t k;
    if (i >= sl->joints)
        return 1;
    d = &sl->joint[i].design;
    for (k = 0; k < 9; ++k)
        d->phi[k] = (slave_real)phi[k];
    for (k = 0; k < 3; ++k) {
        d->gamma[k] = (slave_real)gamma[k];
        d->gain[k] = (slave_real)gain[k];
        d->c[k] = (slave_real)c[k];
        d->k_x[k] = (slave_real)k_x[k];
    }
    d->k_e = (slave_real)k_e;
    return 0;
}

void slave_brake(struct slave *sl)
{
    sl->has_refs = 0;
    sl->running = 0;
    sl->age = SLAVE_WATCHDOG_SAMPLES;
}

void slave_hear(struct slave *sl, const uint8_t *message, uint16_t len)
{
    uint8_t i;
    if (len == SLAVE_REFS_BYTES && message[1] == SLAVE_CMD_REFS &&
        slave_crc8(message, SLAVE_REFS_BYTES - 1u, 0xFFu) == message[SLAVE_REFS_BYTES - 1u]) {
        /* Bytes 2-3: the sample (unused here); then ten int16, little-endian. */
        for (i = 0; i < sl->joints; ++i) {
            uint8_t at = (uint8_t)(4u + 2u * sl->joint[i].ref_index);
            uint16_t raw = (uint16_t)(message[at] | (uint16_t)message[at + 1u] << 8);
            int32_t units = raw >= 0x8000u ? (int32_t)raw - 65536 : (int32_t)raw;
            sl->joint[i].ref_rad = (slave_real)units * ANGLE_RAD;
        }
        sl->has_refs = 1;
        sl->age = 0;
        return;
    }
    /* As the Python slave: a second byte of 0x02 brakes, whatever the length or CRC
     * (braking is always safe); anything else is counted. */
    if (len >= 2 && message[1] == SLAVE_CMD_BRAKE)
        slave_brake(sl);
    else
        ++sl->bad_messages;
}

static slave_real angle_of(const struct slave *sl, uint16_t code)
{
    return ((slave_real)code / (slave_real)sl->adc_max - (slave_real)0.5) * sl->range_rad +
           sl->centre_rad;
}

double slave_angle(const struct slave *sl, uint16_t code) { return (double)angle_of(sl, code); }

uint16_t slave_duty(const struct slave *sl, double volts)
{
    slave_real fraction = (slave_real)0.5 + (slave_real)volts / ((slave_real)2 * sl->bridge_v);
    slave_real counts = (slave_real)floor((double)(fraction * (slave_real)sl->pwm_full) + 0.5);
    if (!(counts > 0))
        return 0; /* NaN too */
    if (counts >= (slave_real)sl->pwm_full)
        return sl->pwm_full;
    return (uint16_t)counts;
}

/* The servo's first sample: observer at rest at the measured angle, V(-1) = 0. */
static void start(struct slave_joint *j, slave_real y)
{
    const struct slave_design *d = &j->design;
    j->x_hat[0] = y;
    j->x_hat[1] = 0;
    j->x_hat[2] = 0;
    j->s = (slave_real)0 - (j->x_hat[0] * d->k_x[0] + j->x_hat[1] * d->k_x[1] +
                            j->x_hat[2] * d->k_x[2]);
}

/* V(k) of (5.12) and the observer's step (5.8) to x_hat(k+1). */
static slave_real step(struct slave_joint *j, slave_real y)
{
    const struct slave_design *d = &j->design;
    const slave_real *x = j->x_hat;
    slave_real next[3];
    slave_real increment = d->k_e * (j->ref_rad - y);
    slave_real voltage =
        j->s + increment + (x[0] * d->k_x[0] + x[1] * d->k_x[1] + x[2] * d->k_x[2]);
    slave_real innovation = y - (x[0] * d->c[0] + x[1] * d->c[1] + x[2] * d->c[2]);
    uint8_t r;
    j->s = j->s + increment;
    for (r = 0; r < 3; ++r) {
        const slave_real *row = &d->phi[3u * r];
        next[r] = (x[0] * row[0] + x[1] * row[1] + x[2] * row[2]) + voltage * d->gamma[r] +
                  innovation * d->gain[r];
    }
    for (r = 0; r < 3; ++r)
        j->x_hat[r] = next[r];
    return voltage;
}

void slave_control(struct slave *sl, const uint16_t *codes, double *volts, uint16_t *duty)
{
    uint8_t i;
    if (sl->age < UINT32_MAX)
        ++sl->age;
    if (!sl->has_refs || sl->age > SLAVE_WATCHDOG_SAMPLES) {
        sl->running = 0; /* the next fresh broadcast starts the servos afresh */
        for (i = 0; i < sl->joints; ++i) {
            volts[i] = 0.0;
            duty[i] = slave_duty(sl, 0.0);
        }
        return;
    }
    if (!sl->running) {
        for (i = 0; i < sl->joints; ++i)
            start(&sl->joint[i], angle_of(sl, codes[i]));
        sl->running = 1;
    }
    for (i = 0; i < sl->joints; ++i) {
        slave_real v = step(&sl->joint[i], angle_of(sl, codes[i]));
        /* np.clip's rule: NaN stays NaN (the duty count of NaN is 0) */
        if (v < -sl->bridge_v)
            v = -sl->bridge_v;
        else if (v > sl->bridge_v)
            v = sl->bridge_v;
        volts[i] = (double)v;
        duty[i] = slave_duty(sl, (double)v);
    }
}

uint8_t slave_status(const struct slave *sl, const uint16_t *codes, uint8_t *out)
{
    uint8_t fresh = (uint8_t)(sl->has_refs && sl->age <= SLAVE_WATCHDOG_SAMPLES);
    uint8_t n = 0, i;
    out[n++] = (uint8_t)(sl->address << 1 | 1u);
    out[n++] = (uint8_t)((fresh ? SLAVE_STATUS_FRESH : SLAVE_STATUS_BRAKED) |
                         (sl->bad_messages ? SLAVE_STATUS_BAD_MESSAGE : 0u));
    for (i = 0; i < sl->joints; ++i) {
        out[n++] = (uint8_t)(codes[i] & 0xFFu);
        out[n++] = (uint8_t)(codes[i] >> 8);
    }
    out[n] = slave_crc8(out, n, 0xFFu);
    return (uint8_t)(n + 1u);
}
