# The planar6 leg board firmware (docs/firmware.md).
#
#   make host    libleg_core.so: the portable core for the PC (the Python tests load it)
#   make avr LEG=right   leg.elf and leg.hex for the right leg's ATmega16, and their sizes
#   make avr LEG=left    the same for the left leg (each board knows its leg)
#   make flash   write leg.hex with avrdude (PROGRAMMER, PORT as below)
#   make clean
#
# Outputs go to BUILD (this directory by default): make avr BUILD=/tmp/leg
CC ?= cc
AVR_CC ?= avr-gcc
AVR_OBJCOPY ?= avr-objcopy
AVR_SIZE ?= avr-size
AVRDUDE ?= avrdude
MCU ?= atmega16
# Assumed crystal (the thesis names none): divides into 9600 bit/s and 100 Hz exactly.
F_CPU ?= 7372800UL
BAUD ?= 9600UL
PROGRAMMER ?= usbasp
PORT ?= usb
BUILD ?= .
# Which leg the AVR build is for: right or left (no default, see avr_atmega16.c).
LEG ?=
LEG_ID_right := 1
LEG_ID_left := 2
# Added to both builds, e.g. EXTRA_CFLAGS=-DENCODER_INVERT=0x4 (count motor 3 the other way)
EXTRA_CFLAGS ?=

HOST_CFLAGS ?= -std=c99 -O2 -Wall -Wextra -pedantic
AVR_CFLAGS ?= -std=gnu99 -Os -Wall -Wextra -mmcu=$(MCU) -DF_CPU=$(F_CPU) -DBAUD=$(BAUD) \
	-ffunction-sections -fdata-sections
AVR_LDFLAGS ?= -mmcu=$(MCU) -Wl,--gc-sections

SRC_DIR := $(dir $(lastword $(MAKEFILE_LIST)))

.PHONY: host avr flash clean

host: $(BUILD)/libleg_core.so

$(BUILD)/libleg_core.so: $(SRC_DIR)leg_core.c $(SRC_DIR)leg_core.h
	mkdir -p $(BUILD)
	$(CC) $(HOST_CFLAGS) $(EXTRA_CFLAGS) -fPIC -shared -o $@ $(SRC_DIR)leg_core.c

avr: $(BUILD)/leg.hex
	$(AVR_SIZE) $(BUILD)/leg.elf

$(BUILD)/leg.elf: $(SRC_DIR)avr_atmega16.c $(SRC_DIR)leg_core.c $(SRC_DIR)leg_core.h
	@test -n "$(LEG_ID_$(LEG))" || { echo "LEG must be right or left: make avr LEG=right"; exit 2; }
	mkdir -p $(BUILD)
	$(AVR_CC) $(AVR_CFLAGS) -DLEG_ID=$(LEG_ID_$(LEG)) $(EXTRA_CFLAGS) $(AVR_LDFLAGS) -o $@ $(SRC_DIR)avr_atmega16.c $(SRC_DIR)leg_core.c

$(BUILD)/leg.hex: $(BUILD)/leg.elf
	$(AVR_OBJCOPY) -O ihex -R .eeprom $< $@

flash: $(BUILD)/leg.hex
	$(AVRDUDE) -p m16 -c $(PROGRAMMER) -P $(PORT) -U flash:w:$<:i

clean:
	rm -f $(BUILD)/libleg_core.so $(BUILD)/leg.elf $(BUILD)/leg.hex
