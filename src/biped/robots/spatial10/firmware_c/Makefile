# The spatial10 slave firmware (docs/firmware.md).
#
#   make host            libslave_core.so: the portable core in double (the Python tests load it)
#   make host REAL=float the core in 32-bit floats, as a PIC18 compiler computes
#   make pic SLAVE_ADDRESS=0x10 DESIGNS=designs.c   the PIC18F4431 image with SDCC: does
#                        not build with Debian's SDCC 4.2, which has no PIC port
#                        (docs/firmware.md). designs.c: the servo tables, from
#                        python -c "from biped.robots.spatial10.c_slave import designs_c_source;
#                        print(designs_c_source('thesis', 0x10))" > designs.c
#   make clean
CC ?= cc
SDCC ?= sdcc
REAL ?= double
SLAVE_ADDRESS ?=
DESIGNS ?=
BUILD ?= .
HOST_CFLAGS ?= -std=c99 -O2 -Wall -Wextra -pedantic
SRC_DIR := $(dir $(lastword $(MAKEFILE_LIST)))

.PHONY: host pic clean

host: $(BUILD)/libslave_core.so

$(BUILD)/libslave_core.so: $(SRC_DIR)slave_core.c $(SRC_DIR)slave_core.h
	mkdir -p $(BUILD)
	$(CC) $(HOST_CFLAGS) -DSLAVE_REAL=$(REAL) -fPIC -shared -o $@ $(SRC_DIR)slave_core.c -lm

pic:
	@test -n "$(SLAVE_ADDRESS)" || { echo "SLAVE_ADDRESS must be 0x10, 0x11 or 0x12"; exit 2; }
	@test -n "$(DESIGNS)" || { echo "DESIGNS must name the servo tables (designs_c_source)"; exit 2; }
	mkdir -p $(BUILD)
	$(SDCC) -mpic16 -p18f4431 --use-non-free -I$(SRC_DIR) -DSLAVE_ADDRESS=$(SLAVE_ADDRESS) \
		-DSLAVE_REAL=float -c -o $(BUILD)/slave_core.o $(SRC_DIR)slave_core.c
	$(SDCC) -mpic16 -p18f4431 --use-non-free -I$(SRC_DIR) -DSLAVE_ADDRESS=$(SLAVE_ADDRESS) \
		-DSLAVE_REAL=float -c -o $(BUILD)/designs.o $(DESIGNS)
	$(SDCC) -mpic16 -p18f4431 --use-non-free -I$(SRC_DIR) -DSLAVE_ADDRESS=$(SLAVE_ADDRESS) \
		-DSLAVE_REAL=float -o $(BUILD)/slave.hex $(SRC_DIR)pic18f4431.c $(BUILD)/slave_core.o \
		$(BUILD)/designs.o

clean:
	rm -f $(BUILD)/libslave_core.so $(BUILD)/slave_core.o $(BUILD)/designs.o $(BUILD)/slave.hex
