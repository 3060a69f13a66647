# Builds the LIGGGHTS side of rca against the Debian packages only:
#   apt-get update && apt-get install -y --no-install-recommends \
#       liggghts liggghts-doc libliggghts-dev mpi-default-dev
#
#   make            liggghts_consume (LIGGGHTS + fix consume/electrode) and rate_table
#   make check      all checks below (about 1 minute on 2 cores)
#   make check-law check-args check-identity check-frozen check-safety check-control
#                   single checks
#   make clean
#
# Checks write into ./run/ (deleted by make clean).

CXX      = mpicxx
CXXFLAGS = -O2 -std=c++11 -ffp-contract=off -Wall -Wno-unused-parameter
CPPFLAGS = -I/usr/include/liggghts
LDLIBS   = -lliggghts
MPIRUN  ?= mpirun --allow-run-as-root --oversubscribe
LIGGGHTS ?= /usr/bin/liggghts
PYTHON  ?= python3

RUN = run

all: liggghts_consume rate_table

liggghts_consume: liggghts_consume.o fix_consume_electrode.o
	$(CXX) $(CXXFLAGS) -o $@ $^ $(LDLIBS)

liggghts_consume.o: liggghts_consume.cpp fix_consume_electrode.h consume_law.h
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c -o $@ $<

fix_consume_electrode.o: fix_consume_electrode.cpp fix_consume_electrode.h consume_law.h
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c -o $@ $<

# the rate table needs no LIGGGHTS and no MPI: plain g++ would do as well
rate_table: rate_table.cpp consume_law.h
	$(CXX) $(CXXFLAGS) -o $@ rate_table.cpp

check: all check-law check-args check-identity check-frozen check-safety check-control
	@echo "make check: all LIGGGHTS consume checks passed"

# rate law: rate_table against an independent Python transcription (+ hand values)
check-law: rate_table
	$(PYTHON) check_law.py ./rate_table

# argument validation: bad decks must stop with the expected error message
check-args: liggghts_consume
	$(PYTHON) check_args.py ./liggghts_consume

# the driver must be byte-identical to /usr/bin/liggghts on a stock deck
check-identity: liggghts_consume
	LIGGGHTS=$(LIGGGHTS) MPIRUN="$(MPIRUN)" ./check_identity.sh $(RUN)/identity

# statistics of removals on a frozen lattice, 1 and 2 ranks, and with a second tip
check-frozen: liggghts_consume
	./run_frozen.sh $(RUN)/frozen1 1
	./run_frozen.sh $(RUN)/frozen2 2 "$(MPIRUN)"
	./run_frozen.sh $(RUN)/frozen2tips 2 "$(MPIRUN)" twotips

# deletion safety on a settled bed with gravity, 1 and 2 ranks
check-safety: liggghts_consume
	./run_safety.sh $(RUN)/safety1 1
	./run_safety.sh $(RUN)/safety2 2 "$(MPIRUN)"

# negative control: a deliberately wrong-stage build of the fix must fail check_safety.py
check-control:
	./run_history_control.sh $(RUN)/control

clean:
	rm -rf *.o liggghts_consume rate_table $(RUN) __pycache__

.PHONY: all check check-law check-args check-identity check-frozen check-safety check-control clean
