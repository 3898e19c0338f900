# make            builds harness, cycles and threads (the tests build them the same way)
# make run FMU_DIR=/tmp/LambdaArm
CC ?= cc
CFLAGS ?= -std=c99 -Wall -Wextra -Werror -O2 -g
LDLIBS = -ldl -lm -lpthread
FMU_DIR ?= /tmp/LambdaArm

all: harness cycles threads

harness cycles threads: %: %.c fmi2_loader.h
	$(CC) $(CFLAGS) $< -o $@ $(LDLIBS)

run: all
	./harness $(FMU_DIR) 10 0.001 out.csv
	./cycles $(FMU_DIR)
	./threads $(FMU_DIR)

clean:
	rm -f harness cycles threads out.csv

.PHONY: all run clean
