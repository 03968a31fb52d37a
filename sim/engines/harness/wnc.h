// C interface of the Verilator harness of the whole-number computer (report Section V.4).
// Driven from Python by ctypes (sim/engines/wnc_verilator.py); the C++ loop runs whole word times, applies the
// I/O schedule, collects retirement records and frame readouts: no per-clock calls from Python.
#pragma once
#include <stdint.h>

extern "C" {

// One retired or abandoned instruction (the fields of isa.golden.TraceRecord).
struct wnc_record {
    uint64_t clock;       // clock at which its fetch began
    uint32_t clocks;      // clocks it took
    uint8_t interrupt;    // 1: abandoned by the real-time interrupt
    uint8_t ext_valid;
    uint8_t write_valid;
    uint8_t write_addr;
    uint16_t pc, word, ext, a, mq, x;
};

void *wnc_create(const char *vcd_path, uint64_t vcd_from, uint64_t vcd_to);
void wnc_destroy(void *h);
// program and scratchpad images, through the load ports (machine held)
void wnc_load(void *h, const uint16_t *rom, int n_rom, const uint16_t *scratch, int n_scratch);
// A/D words: applied at the first word boundary at or after their clock (sorted by clock)
void wnc_set_io(void *h, const uint64_t *clock, const uint8_t *addr, const uint16_t *value, int n);
// D/A words read at every frame end (clock 40,000 k, k >= 1)
void wnc_set_readout(void *h, const uint8_t *addr, int n);
// Run until clock >= stop or max_instr retirements (max_instr < 0: no limit). Returns 0 when done,
// 1 when a buffer filled first, 2 at the first word boundary at or after slice_end (consume the
// buffers and call again to continue).
int wnc_run(void *h, uint64_t stop, uint64_t slice_end, int64_t max_instr, int keep_trace,
            wnc_record *rec, int rec_cap, int *n_rec,
            uint16_t *frames, int frames_cap, int *n_frames);
// the clocks run since reset
uint64_t wnc_clock(void *h);
// the frame-relative clock at which an instruction at ``pc`` first retired in each frame (its fetch
// began then): how long the frame's work took when ``pc`` is the idle loop. UINT32_MAX: never.
void wnc_set_watch(void *h, int pc);
int wnc_busy(void *h, uint32_t *out, int cap);
// architectural state: clock, program counter, accumulator, M-Q register, 31 scratchpad words
void wnc_state(void *h, uint64_t *clock, uint16_t *pc, uint16_t *a, uint16_t *mq, uint16_t *mem);
int wnc_has_trace(void);

// The upset build (WNC_UPSETS) only. A register or memory of the design by its Verilator scope
// and variable (rtl/state.py): its id, bits per word and words; -1 if the build has no such
// writable variable.
int wnc_upset_target(void *h, const char *scope, const char *var, int *bits, int *words);
// bit ``bit`` of word ``word`` of target ``target`` inverted right after the clock edge that ends
// clock ``clock`` (-1: before the first clock), sorted by clock; -1 if one is out of range
int wnc_set_upsets(void *h, const int64_t *clock, const int *target, const int *word,
                   const int *bit, int n);
// the flips not yet made (their clocks not reached)
int wnc_upsets_pending(void *h);

}
