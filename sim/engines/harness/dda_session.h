// C interface of the stepping-session harness of the DDA (report Section V.3, Figure 28): the
// debugger's and the front panel's machine (sim/session/dda_verilator.py). It stops and resumes
// at any clock: by clock, by unit (one word time), by cycle, before a unit's word time (a
// breakpoint) or when a watch fires (a variable changed; a unit's Y crossed a value or
// overflowed, read from the check port); between two calls every register, memory and shift
// register of the design can be read and written (public_flat_rw, rtl/state.py). One call runs
// 20 ms (100,000 clocks): no per-clock calls from Python.
#pragma once
#include <stdint.h>

extern "C" {

// where a run stopped and the check port's record of the last word time (raw words, codes)
struct ds_status {
    uint64_t clock;       // clocks run since reset
    uint64_t units;       // word times run since reset
    uint32_t cycle;       // the record's cycle, unit, words and codes
    uint8_t unit, dz, ch_dz, flags;    // flags as dda.h's dda_record; bit 6: a record is held
    uint32_t y, r, w;
    int32_t watch;        // the watch that fired (reason 3), else -1
};

void *ds_create(void);
void ds_destroy(void *h);
// read-only memories through the load port (machine held): n writes (select, address, data)
void ds_load(void *h, const uint8_t *sel, const uint8_t *addr, const uint64_t *data, int n);
// a register or memory by its Verilator scope and variable: id, bits a word, words; -1: none
int ds_var(void *h, const char *scope, const char *var, int *bits, int *words);
// word ``word`` of variable ``id`` as ``n`` little-endian bytes; a write settles the logic
int ds_read(void *h, int id, int word, uint8_t *out, int n);
int ds_write(void *h, int id, int word, const uint8_t *in, int n);
// an A/D word, written at the first word boundary at or after ``clock`` (machine held)
void ds_feed(void *h, uint64_t clock, int channel, uint32_t value);
int ds_pending(void *h);
// every ``every``-th cycle a load cycle (3.3's periodic reset; 0: none but the power-up one)
void ds_set_reload(void *h, int every);
// an upset input (isa.dda.golden "Upsets"): kind 1 Y bit, 2 R bit, 3 increment, at ``clock``
void ds_upset_input(void *h, uint64_t clock, int kind);
// breakpoints: ``map[u]`` != 0 stops before unit u's word time (``n`` entries)
void ds_set_breaks(void *h, const uint8_t *map, int n);
// watches: variable words compared at every word boundary (stop when one changes)
void ds_set_watches(void *h, const int *id, const int *word, int n);
// unit watches, checked on the check port's record of the unit: kind 0 its Y changed, 1 its Y
// crossed ``value`` (from ``start``, its Y now), 2 it overflowed; their ids follow the
// variable watches'
void ds_set_unit_watches(void *h, const int *unit, const int *kind, const int64_t *value,
                         const int64_t *start, int n);
// Run until ``stop`` clocks (reason 0), ``max_units`` more word times (1; < 0: no limit), a
// breakpoint (2) or a watch (3).
int ds_run(void *h, uint64_t stop, int64_t max_units, ds_status *out);
void ds_status_of(void *h, ds_status *out);
// the session's own counters, queues and breakpoints copied from ``src`` (a clone: the caller
// copies the design's registers, memories and shift registers through ds_write)
void ds_copy(void *dst, const void *src);
int ds_fast_path(void);

}
