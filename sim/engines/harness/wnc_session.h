// C interface of the stepping-session harness of the whole-number computer (report Section
// V.4): the debugger's and the front panel's machine (sim/session/wnc_verilator.py). Unlike
// wnc.cpp, which runs a flight from reset to its end, a session stops and resumes at any clock:
// by clock, by instruction, at a frame boundary, at a breakpoint or when a watched word changes,
// and between two calls every register and scratchpad word can be read and written
// (public_flat_rw, rtl/state.py). One call runs a whole frame: no per-clock calls from Python.
#pragma once
#include <stdint.h>

extern "C" {

// where a run stopped and what the machine last did
struct ws_status {
    uint64_t clock;       // clocks run since reset
    uint64_t retired;     // instructions retired since reset
    uint64_t last_clock;  // the last retired (or abandoned) instruction: fetch clock, clocks
    uint32_t last_clocks;
    uint16_t last_pc, last_word, last_ext;
    uint8_t last_ext_valid, last_interrupt;
    int32_t watch;        // the watch that fired (reason 3), else -1
    int32_t fetch_pc;     // the address the next word time fetches from, -1 if mid-instruction
};

void *ws_create(void);
void ws_destroy(void *h);
// program and scratchpad images through the load ports (machine held), at clock 0
void ws_load(void *h, const uint16_t *rom, int n_rom, const uint16_t *scratch, int n_scratch);
// a register or memory by its Verilator scope and variable: id, bits a word, words; -1: none
int ws_var(void *h, const char *scope, const char *var, int *bits, int *words);
// word ``word`` of variable ``id`` as little-endian bytes (``n`` of them); write settles the
// logic that reads it. 0, or -1 for a bad id or word.
int ws_read(void *h, int id, int word, uint8_t *out, int n);
int ws_write(void *h, int id, int word, const uint8_t *in, int n);
// an A/D word: written into the scratchpad at the first word boundary at or after ``clock``
// (machine held one clock); queued words keep their order
void ws_feed(void *h, uint64_t clock, int addr, uint16_t value);
int ws_pending(void *h);
// breakpoints: ``map[pc]`` != 0 stops before the fetch at ``pc`` (256 entries)
void ws_set_breaks(void *h, const uint8_t *map);
// watches: variable words compared at every word boundary; stop when one changes
void ws_set_watches(void *h, const int *id, const int *word, int n);
// Run until ``stop`` clocks (reason 0), ``max_instr`` more retirements (1; < 0: no limit), a
// breakpoint (2) or a watch (3). Boundaries are the 16-clock word times; a run from the middle
// of a word time goes clock by clock to its end.
int ws_run(void *h, uint64_t stop, int64_t max_instr, ws_status *out);
void ws_status_of(void *h, ws_status *out);
// the session's own counters, A/D queue and breakpoints copied from ``src`` (a clone: the
// caller copies the design's registers and memories through ws_write)
void ws_copy(void *dst, const void *src);
int ws_fast_path(void);

}
