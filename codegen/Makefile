# The generated C of codegen/ built with the strictest flags, and the harness run against the
# engine's values (expected.h). Regenerate the sources with ./regenerate.sh.
CC ?= cc
CFLAGS ?= -std=c99 -Wall -Wextra -Werror -pedantic -O2
SYSTEMS = fuzzy_pi angular_pi avoidance avoidance_type2 nav_avoid nav_heading nav_speed
OBJS = $(SYSTEMS:=.o)

.PHONY: check clean
check: harness
	./harness

harness: harness.o $(OBJS)
	$(CC) $(CFLAGS) -o $@ harness.o $(OBJS) -lm

harness.o: harness.c expected.h $(SYSTEMS:=.h)
	$(CC) $(CFLAGS) -c harness.c

%.o: %.c %.h
	$(CC) $(CFLAGS) -c $<

clean:
	rm -f harness harness.o $(OBJS)
