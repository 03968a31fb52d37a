// C interface of the Verilator harness of the DDA (report Section V.3, Figure 28). Driven from
// Python by ctypes (sim/engines/dda/verilator.py); the C++ loop runs whole computer cycles,
// applies the A/D schedule and the reload cycles, and collects the check port's records and the
// D/A words in the caller's buffers: no per-clock calls from Python.
#pragma once
#include <stdint.h>

extern "C" {

// One word time, as the check port shows it on the clock after the word's last bit
// (isa.dda.golden.UnitRecord); words are raw 20-bit (a variant's DDA_WORD_BITS, at most 32),
// increments two-bit codes.
struct dda_record {
    uint32_t cycle;
    uint8_t unit, dz, ch_dz, flags;    // flags: bit 0 y_overflow, bit 1 lost, bit 2 load,
                                       // bit 3 checked, bit 4 cp, bit 5 ch_cp
    uint32_t y, r, w;
};

// vcd_path non-empty (trace build only): write VCD for clocks [vcd_from, vcd_to)
void *dda_create(const char *vcd_path, uint64_t vcd_from, uint64_t vcd_to);
void dda_destroy(void *h);
// read-only memories through the load port (machine held): n writes (select, address, data)
void dda_load(void *h, const uint8_t *sel, const uint8_t *addr, const uint64_t *data, int n);
// A/D words, sorted by clock: written at the first word boundary at or after their clock
void dda_set_ad(void *h, const int64_t *clock, const uint8_t *channel, const uint32_t *value,
                int n);
// reload[k] != 0: cycle k is a load cycle (the reload input is set during cycle k - 1)
void dda_set_reload(void *h, const uint8_t *reload, int n);
// upsets (isa.dda.golden "Upsets"), sorted by clock: kind 1 Y bit, 2 R bit, 3 increment
void dda_set_upsets(void *h, const uint64_t *clock, const uint8_t *kind, int n);
// Run ``cycles`` more whole cycles; records (48 per cycle, if keep; a variant's units) and
// D/A words (8 per cycle)
// go to the buffers, which the caller sizes for ``cycles``.
void dda_run(void *h, int cycles, int keep, dda_record *rec, int32_t *da);
// state at the cycle boundary: clock, Y[48], R[48], W[15] (raw 20-bit), increment codes[64]
// (bit 2: the entry's check-point flag),
// D/A words[8] (raw), alarm
void dda_state(void *h, uint64_t *clock, uint32_t *y, uint32_t *r, uint32_t *w, uint8_t *inc,
               uint32_t *da, int *alarm);
int dda_has_trace(void);
int dda_fast_path(void);

// The upset build (DDA_UPSETS) only. A register or memory of the design by its Verilator scope
// and variable (rtl/state.py): its id, bits per word and words; -1 if the build has no such
// writable variable.
int dda_upset_target(void *h, const char *scope, const char *var, int *bits, int *words);
// bit ``bit`` of word ``word`` of target ``target`` inverted right after the clock edge that ends
// clock ``clock`` (-1: before the first clock), sorted by clock; -1 if one is out of range
int dda_set_flips(void *h, const int64_t *clock, const int *target, const int *word,
                  const int *bit, int n);
// the flips not yet made (their clocks not reached)
int dda_flips_pending(void *h);

}
