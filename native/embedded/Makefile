# The emulated check of the flight code on a Cortex-M4F (docs/embedded.md), driven by check.py:
#   make -C native cortex-m4f                          the flight library, then
#   make -C native/embedded CASES=build/cases.c        the harness for QEMU's mps2-an386, the
#                                                      firmware image of the flight task and the
#                                                      example's main, all linked with it
# Needs arm-none-eabi-gcc with newlib (Debian: gcc-arm-none-eabi, libnewlib-arm-none-eabi).
include ../cortex-m4f.mk

OUT ?= ../build/embedded
CASES ?= $(OUT)/cases.c
FLIGHT_LIB = ../build/cortex-m4f/libquadsmc_flight.a
EXAMPLE = ../../examples/firmware
LDFLAGS = -nostartfiles -nostdlib -T mps2_an386.ld -Wl,--gc-sections
LIBS = -lm -lc -lgcc
# the simulation flown on the target for the closed loops (not batch.c: POSIX threads)
SIM_SOURCES = $(filter-out ../src/sim/batch.c,$(wildcard ../src/sim/*.c))
SIM_OBJECTS = $(patsubst ../src/sim/%.c,$(OUT)/sim/%.o,$(SIM_SOURCES))
HARNESS_OBJECTS = $(OUT)/harness.o $(OUT)/measure.o $(OUT)/semihost.o $(OUT)/startup.o \
                  $(OUT)/flight_task.o $(OUT)/cases.o
# What a firmware's flight task links: every controller (the dispatch reaches them all), the mixer
# and the references.
FIRMWARE_ROOTS = qs_controller_reset qs_controller_prepare qs_controller_update \
                 qs_controller_update_split qs_command_to_rotor_speeds qs_reference_eval \
                 qs_reference_eval_split
INCLUDES = -I../include -I. -I$(EXAMPLE)
# the firmware example sees the flight headers alone, as a firmware would
FLIGHT_INCLUDES = -I../build/flight-include -I$(EXAMPLE)

.PHONY: all
all: $(OUT)/harness.elf $(OUT)/firmware.elf $(OUT)/library.elf $(OUT)/example-main.o

$(OUT)/sim/%.o: ../src/sim/%.c $(wildcard ../include/*.h ../src/*.h ../src/*/*.h)
	@mkdir -p $(dir $@)
	$(ARM_CC) $(CORTEX_M4F_CFLAGS) $(INCLUDES) -c -o $@ $<

$(OUT)/%.o: %.c $(wildcard *.h ../include/*.h)
	@mkdir -p $(dir $@)
	$(ARM_CC) $(CORTEX_M4F_CFLAGS) $(INCLUDES) -c -o $@ $<

$(OUT)/cases.o: $(CASES) harness.h
	@mkdir -p $(dir $@)
	$(ARM_CC) $(CORTEX_M4F_CFLAGS) $(INCLUDES) -c -o $@ $<

$(OUT)/flight_task.o: $(EXAMPLE)/flight_task.c $(EXAMPLE)/flight_task.h $(FLIGHT_LIB)
	@mkdir -p $(dir $@)
	$(ARM_CC) $(CORTEX_M4F_CFLAGS) $(FLIGHT_INCLUDES) -c -o $@ $<

# the example firmware's main compiles as a firmware would compile it (it links with a board)
$(OUT)/example-main.o: $(EXAMPLE)/main.c $(EXAMPLE)/board.h $(EXAMPLE)/flight_task.h $(FLIGHT_LIB)
	@mkdir -p $(dir $@)
	$(ARM_CC) $(CORTEX_M4F_CFLAGS) $(FLIGHT_INCLUDES) -c -o $@ $<

$(OUT)/harness.elf: $(HARNESS_OBJECTS) $(SIM_OBJECTS) $(FLIGHT_LIB) mps2_an386.ld Makefile
	$(ARM_CC) $(CORTEX_M4F_CFLAGS) $(LDFLAGS) -o $@ $(HARNESS_OBJECTS) $(SIM_OBJECTS) \
	    $(FLIGHT_LIB) $(LIBS)

# The flight code alone as a firmware links it (the roots above, unused functions dropped), with
# the libraries it pulls in: measured for flash and scanned for forbidden symbols by check.py.
$(OUT)/firmware.elf: $(FLIGHT_LIB) mps2_an386.ld Makefile
	$(ARM_CC) $(CORTEX_M4F_CFLAGS) $(LDFLAGS) -Wl,-e,qs_controller_update_split \
	    $(addprefix -Wl$(comma)--undefined=,$(FIRMWARE_ROOTS)) -o $@ $(FLIGHT_LIB) $(LIBS)

# Every function of the flight library (none dropped), with what it pulls from the libraries: its
# whole size, scanned too.
$(OUT)/library.elf: $(FLIGHT_LIB) mps2_an386.ld Makefile
	$(ARM_CC) $(CORTEX_M4F_CFLAGS) -nostartfiles -nostdlib -T mps2_an386.ld -Wl,--no-gc-sections \
	    -Wl,-e,qs_controller_update_split -o $@ -Wl,--whole-archive $(FLIGHT_LIB) \
	    -Wl,--no-whole-archive $(LIBS)

comma := ,
