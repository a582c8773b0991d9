# The C examples, built against an installed quadsmc (README.md, "From C"):
#   make -C examples                      installs the library into build/prefix first
#   make -C examples QUADSMC=/usr/local   against a library installed there
# fly_paper: the paper's study flown from C (host). firmware/: the flight task a firmware runs
# (cross-compiled and run on an emulated Cortex-M4F by native/embedded/check.py).
QUADSMC ?= build/prefix
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Werror -pedantic

.PHONY: all clean library
all: build/fly_paper

# the default QUADSMC: this checkout's library, (re)installed into build/prefix
library:
	$(if $(filter build/prefix,$(QUADSMC)),$(MAKE) -s -C ../native install PREFIX=$(abspath build/prefix))

build/fly_paper: fly_paper.c library
	@mkdir -p build
	$(CC) $(CFLAGS) -I$(QUADSMC)/include -o $@ fly_paper.c -L$(QUADSMC)/lib -lquadsmc -lm -pthread

clean:
	rm -rf build
