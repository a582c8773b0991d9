# The C tests of the core, in three builds: strict C99 with warnings as errors, the same under
# AddressSanitizer and UndefinedBehaviorSanitizer, and single precision (-DQS_USE_FLOAT).
#   make -C native test
CC ?= cc
STRICT = -std=c99 -Wall -Wextra -Werror -pedantic -O2 -fno-math-errno -Iinclude
SANITIZE = -std=c99 -Wall -Wextra -Werror -pedantic -O1 -g -Iinclude \
           -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
SOURCES = $(wildcard src/flight/*.c src/sim/*.c)
HEADERS = $(wildcard include/*.h src/*.h src/*/*.h) tests/check.h
TESTS = $(patsubst tests/%.c,%,$(wildcard tests/test_*.c))
BIN = tests/bin

.PHONY: test clean
test: $(foreach t,$(TESTS),$(BIN)/$(t) $(BIN)/$(t)-sanitize $(BIN)/$(t)-float)
	@set -e; for t in $(TESTS); do \
	  for v in "" -sanitize -float; do \
	    echo "== $$t$$v"; ./$(BIN)/$$t$$v; \
	  done; \
	done

$(BIN)/%: tests/%.c $(SOURCES) $(HEADERS)
	@mkdir -p $(BIN)
	$(CC) $(STRICT) -o $@ $< $(SOURCES) -lm -pthread

$(BIN)/%-sanitize: tests/%.c $(SOURCES) $(HEADERS)
	@mkdir -p $(BIN)
	$(CC) $(SANITIZE) -o $@ $< $(SOURCES) -lm -pthread

$(BIN)/%-float: tests/%.c $(SOURCES) $(HEADERS)
	@mkdir -p $(BIN)
	$(CC) $(STRICT) -DQS_USE_FLOAT -o $@ $< $(SOURCES) -lm -pthread

clean:
	rm -rf $(BIN)
