# The C tests of the core, in three builds: strict C99 with warnings as errors, the same under
# AddressSanitizer and UndefinedBehaviorSanitizer, and single precision (-DQS_USE_FLOAT).
#   make -C native test
CC ?= cc
STRICT = -std=c99 -Wall -Wextra -Werror -pedantic -O2 -fno-math-errno -ffp-contract=off -Iinclude
SANITIZE = -std=c99 -Wall -Wextra -Werror -pedantic -O1 -g -ffp-contract=off -Iinclude \
           -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
SOURCES = $(wildcard src/flight/*.c src/sim/*.c)
HEADERS = $(wildcard include/*.h src/*.h src/*/*.h) tests/check.h
TESTS = $(patsubst tests/%.c,%,$(wildcard tests/test_*.c))
BIN = tests/bin
OBJECTS_strict = $(patsubst src/%.c,$(BIN)/strict/%.o,$(SOURCES))
OBJECTS_sanitize = $(patsubst src/%.c,$(BIN)/sanitize/%.o,$(SOURCES))
OBJECTS_float = $(patsubst src/%.c,$(BIN)/float/%.o,$(SOURCES))

# The lane type and the lane sine and cosine at every width (docs/lanes.md): tests/lanes/lane_check.c
# compiled once per ISA level, run by tests/lanes/main.c where the processor has the level; x86-64
# only (elsewhere the core has the scalar level alone).
LANE_CFLAGS = -std=gnu99 -Wall -Wextra -Werror -O2 -fno-math-errno -ffp-contract=off -Iinclude
LANE_LEVELS = scalar sse2 avx2 avx512
LANE_FLAGS_scalar = -DQS_W=1
LANE_FLAGS_sse2 = -DQS_W=2
LANE_FLAGS_avx2 = -DQS_W=4 -march=x86-64-v3
LANE_FLAGS_avx512 = -DQS_W=8 -march=x86-64-v4
ifneq (,$(findstring x86_64,$(shell $(CC) -dumpmachine)))
LANE_TESTS = $(BIN)/lanes
endif

.PHONY: test clean
# first the libraries (the flight code compiled alone, with only the flight headers, as for a
# microcontroller), then the tests
test: lib $(foreach t,$(TESTS),$(BIN)/$(t) $(BIN)/$(t)-sanitize $(BIN)/$(t)-float) $(LANE_TESTS)
	@set -e; for t in $(TESTS); do \
	  for v in "" -sanitize -float; do \
	    echo "== $$t$$v"; ./$(BIN)/$$t$$v; \
	  done; \
	done
	@set -e; for t in $(LANE_TESTS); do echo "== lanes"; ./$$t; done

$(BIN)/lane-check-%.o: tests/lanes/lane_check.c $(HEADERS)
	@mkdir -p $(BIN)
	$(CC) $(LANE_CFLAGS) $(LANE_FLAGS_$*) -DLANE_CHECK=lane_check_$* -c -o $@ $<

$(BIN)/lanes: tests/lanes/main.c $(foreach l,$(LANE_LEVELS),$(BIN)/lane-check-$(l).o) $(OBJECTS_strict)
	@mkdir -p $(BIN)
	$(CC) $(STRICT) -o $@ tests/lanes/main.c $(foreach l,$(LANE_LEVELS),$(BIN)/lane-check-$(l).o) \
	    $(OBJECTS_strict) -lm -pthread

# the core compiled once per build (objects under BIN/<build>/), each test linked with them
$(BIN)/strict/%.o: src/%.c $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(STRICT) -c -o $@ $<

$(BIN)/sanitize/%.o: src/%.c $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(SANITIZE) -c -o $@ $<

$(BIN)/float/%.o: src/%.c $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(STRICT) -DQS_USE_FLOAT -c -o $@ $<

$(BIN)/%-sanitize: tests/%.c $(OBJECTS_sanitize) $(HEADERS)
	$(CC) $(SANITIZE) -o $@ $< $(OBJECTS_sanitize) -lm -pthread

$(BIN)/%-float: tests/%.c $(OBJECTS_float) $(HEADERS)
	$(CC) $(STRICT) -DQS_USE_FLOAT -o $@ $< $(OBJECTS_float) -lm -pthread

$(BIN)/%: tests/%.c $(OBJECTS_strict) $(HEADERS)
	$(CC) $(STRICT) -o $@ $< $(OBJECTS_strict) -lm -pthread

clean:
	rm -rf $(BIN) $(BUILD)

# --- Libraries for C users (README.md, "From C") -----------------------------------------------
#   make -C native lib                     build/host/libquadsmc.a (flight + simulation) and
#                                          build/host/libquadsmc_flight.a (flight code alone)
#   make -C native install PREFIX=DIR      both libraries in DIR/lib, the headers in DIR/include
#   make -C native cortex-m4f              build/cortex-m4f/libquadsmc_flight.a for a Cortex-M4F
# The flight code (src/flight) is compiled with only the flight headers on its include path (a
# copy of FLIGHT_HEADERS in BUILD/flight-include), so that it cannot use a simulation
# declaration (docs/embedded.md).
PREFIX ?= /usr/local
BUILD ?= build
AR ?= ar
FLIGHT_HEADERS = include/quadsmc_config.h include/quadsmc_reference.h include/quadsmc_flight.h \
                 include/quadsmc_controller.h
FLIGHT_SOURCES = $(wildcard src/flight/*.c)
SIM_SOURCES = $(wildcard src/sim/*.c)
PRIVATE_HEADERS = $(wildcard src/*.h src/*/*.h)
LIB_CFLAGS = -std=c99 -O2 -fno-math-errno -ffp-contract=off -Wall -Wextra -Werror -pedantic
include cortex-m4f.mk

HOST = $(BUILD)/host
M4F = $(BUILD)/cortex-m4f
FLIGHT_INCLUDE = $(BUILD)/flight-include
HOST_FLIGHT_OBJECTS = $(patsubst src/flight/%.c,$(HOST)/flight/%.o,$(FLIGHT_SOURCES))
HOST_SIM_OBJECTS = $(patsubst src/sim/%.c,$(HOST)/sim/%.o,$(SIM_SOURCES))
M4F_FLIGHT_OBJECTS = $(patsubst src/flight/%.c,$(M4F)/flight/%.o,$(FLIGHT_SOURCES))

.PHONY: lib install cortex-m4f flight-headers
lib: $(HOST)/libquadsmc.a $(HOST)/libquadsmc_flight.a

flight-headers: $(FLIGHT_INCLUDE)/.stamp
$(FLIGHT_INCLUDE)/.stamp: $(FLIGHT_HEADERS)
	@rm -rf $(FLIGHT_INCLUDE) && mkdir -p $(FLIGHT_INCLUDE)
	cp $(FLIGHT_HEADERS) $(FLIGHT_INCLUDE)/
	@touch $@

$(HOST)/flight/%.o: src/flight/%.c $(FLIGHT_INCLUDE)/.stamp $(PRIVATE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(LIB_CFLAGS) -I$(FLIGHT_INCLUDE) -c -o $@ $<

$(HOST)/sim/%.o: src/sim/%.c $(wildcard include/*.h) $(PRIVATE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(LIB_CFLAGS) -pthread -Iinclude -c -o $@ $<

$(HOST)/libquadsmc_flight.a: $(HOST_FLIGHT_OBJECTS)
	@rm -f $@
	$(AR) rcs $@ $^

$(HOST)/libquadsmc.a: $(HOST_FLIGHT_OBJECTS) $(HOST_SIM_OBJECTS)
	@rm -f $@
	$(AR) rcs $@ $^

install: lib
	mkdir -p $(DESTDIR)$(PREFIX)/include $(DESTDIR)$(PREFIX)/lib
	cp include/*.h $(DESTDIR)$(PREFIX)/include/
	cp $(HOST)/libquadsmc.a $(HOST)/libquadsmc_flight.a $(DESTDIR)$(PREFIX)/lib/

cortex-m4f: $(M4F)/libquadsmc_flight.a
$(M4F)/flight/%.o: src/flight/%.c $(FLIGHT_INCLUDE)/.stamp $(PRIVATE_HEADERS)
	@mkdir -p $(dir $@)
	$(ARM_CC) $(CORTEX_M4F_CFLAGS) -I$(FLIGHT_INCLUDE) -c -o $@ $<

$(M4F)/libquadsmc_flight.a: $(M4F_FLIGHT_OBJECTS)
	@rm -f $@
	$(ARM_AR) rcs $@ $^
