// What both Verilator harnesses share (wnc.cpp, the whole-number computer of report Section V.4;
// dda.cpp, the DDA of Section V.3): the Verilated model's lifecycle, one clock (one evaluation
// per clock on the fast path, see build.py), a waveform of a window of clocks in real time, and
// the schedule of words written at word boundaries with the machine held (the A/D words).
//
// Macros (build.py): HARNESS_TRACE for the build that can write VCD; HARNESS_ONE_EVAL where
// Verilator's generated internals for the fast path exist. Set by a harness before including
// this file: HARNESS_CLOCK_EDGE, it runs the clock edges inside a word time without the
// input-combinational phase (clock_edge); HARNESS_UPSETS, the upset build: the design's
// registers and memories are public_flat_rw (rtl/state.py's .vlt), found by their Verilator
// scope and name, and a schedule of bit flips inverts each right after the clock edge that ends
// its clock (flips_at; clocks counted as ``clock`` counts them: run clocks only, 0 the first
// after reset, -1 before it).
#pragma once
#include <stdint.h>
#include <vector>
#include "Vtop.h"
#ifdef HARNESS_ONE_EVAL
#include "Vtop___024root.h"
// the model's evaluation proper, without Vtop::eval_step's per-call bookkeeping (two mutexes)
void Vtop___024root___eval(Vtop___024root *vlSelf);
#ifdef HARNESS_CLOCK_EDGE
// the two phases of the model's evaluation after the input-combinational one (clock_edge)
bool Vtop___024root___eval_phase__act(Vtop___024root *vlSelf);
bool Vtop___024root___eval_phase__nba(Vtop___024root *vlSelf);
#endif
#endif
#include "verilated.h"
#ifdef HARNESS_TRACE
#include "verilated_vcd_c.h"
#endif
#ifdef HARNESS_UPSETS
#include <string>
#include "verilated_syms.h"
#endif

// what a harness says of its build (its <machine>_has_trace, <machine>_fast_path)
#ifdef HARNESS_TRACE
static const int HAS_TRACE = 1;
#else
static const int HAS_TRACE = 0;
#endif
#ifdef HARNESS_ONE_EVAL
static const int FAST_PATH = 1;
#else
static const int FAST_PATH = 0;
#endif

struct Model {
    VerilatedContext ctx;
    Vtop *top;
    uint64_t clock = 0;                 // clocks since reset, as the harness counts them
    uint64_t half_ns;                   // half a clock period: the waveform is in real time
#ifdef HARNESS_TRACE
    VerilatedVcdC *vcd = nullptr;
    uint64_t vcd_from = 0, vcd_to = 0;
#endif
    explicit Model(uint64_t half_period_ns) : half_ns(half_period_ns) { top = new Vtop(&ctx); }
    ~Model() {
#ifdef HARNESS_TRACE
        if (vcd) { vcd->close(); delete vcd; }
#endif
        top->final();
        delete top;
    }
    // vcd_path non-empty (trace build only): clocks [from, to) into the file, 1 ns a unit
    void open_vcd(const char *vcd_path, uint64_t from, uint64_t to) {
#ifdef HARNESS_TRACE
        if (vcd_path && *vcd_path) {
            ctx.traceEverOn(true);
            ctx.timeunit(-9);
            ctx.timeprecision(-9);
            vcd = new VerilatedVcdC;
            top->trace(vcd, 99);
            vcd->open(vcd_path);
            vcd_from = from; vcd_to = to;
        }
#else
        (void)vcd_path; (void)from; (void)to;
#endif
    }
    // settle the initial values through the public entry point, then one clock of reset
    void reset() {
        top->clk = 0;
        top->eval();
        top->rst = 1; tick(); top->rst = 0;
    }
    inline void half(int level) {
        top->clk = level;
        top->eval();
#ifdef HARNESS_TRACE
        if (vcd && clock >= vcd_from && clock < vcd_to) vcd->dump(ctx.time());
        ctx.timeInc(half_ns);
#endif
    }
    inline void tick() {
#ifdef HARNESS_TRACE
        if (vcd) { half(0); half(1); return; }
#endif
#ifdef HARNESS_ONE_EVAL
        // One evaluation per clock: the designs use only the rising edge, so instead of
        // evaluating the falling edge we tell Verilator's edge detector that the clock was low,
        // and we call the model's evaluation directly. Verilator 5 internals (the build cache key
        // includes the Verilator version); together they double the speed. No $display/$finish
        // in the designs, so the skipped bookkeeping has nothing to do.
        top->clk = 1;
        top->rootp->__Vtrigprevexpr___TOP__clk__0 = 0;
        Vtop___024root___eval(top->rootp);
#else
        half(0); half(1);
#endif
    }
#ifdef HARNESS_CLOCK_EDGE
    // A clock edge with the inputs (and, in the upset build, the writable registers) unchanged
    // since the last evaluation: Verilator's input-combinational phase would recompute what is
    // already there, so only the active and NBA phases run (Vtop___024root___eval without its
    // first loop).
    inline void clock_edge() {
#if defined(HARNESS_ONE_EVAL) && !defined(HARNESS_TRACE)
        top->clk = 1;
        Vtop___024root *root = top->rootp;
        root->__Vtrigprevexpr___TOP__clk__0 = 0;
        do {
            while (Vtop___024root___eval_phase__act(root)) {}
        } while (Vtop___024root___eval_phase__nba(root));
#else
        tick();
#endif
    }
#endif
#ifdef HARNESS_UPSETS
    struct Target { const VerilatedVar *var; int bits, words; };
    struct Flip { int64_t clock; int target, word, bit; };
    std::vector<Target> targets;
    std::vector<Flip> flips;              // sorted by clock
    size_t flip_next = 0;
    // a register or memory by its Verilator scope ("top.arith.acc") and variable: its id, bits
    // per word and words; -1 if the build has no such writable variable
    int upset_target(const char *scope, const char *var, int *bits, int *words) {
        // Verilator's scopes are named under the model's own name ("TOP.top.arith.acc")
        std::string name = std::string(top->name()) + "." + scope;
        const VerilatedScope *s = ctx.scopeFind(name.c_str());
        VerilatedVar *v = s ? s->varFind(var) : nullptr;
        if (!v || !v->isPublicRW() || v->udims() > 1) return -1;
        *bits = (int)v->entBits();
        *words = v->udims() ? v->elements(1) : 1;
        targets.push_back({v, *bits, *words});
        return (int)targets.size() - 1;
    }
    // the schedule (sorted by clock); -1 if a flip is out of range
    int set_flips(const int64_t *clock, const int *target, const int *word, const int *bit,
                  int n) {
        flips.clear();
        flip_next = 0;
        for (int i = 0; i < n; i++) {
            if (target[i] < 0 || target[i] >= (int)targets.size()) return -1;
            const Target &t = targets[target[i]];
            if (word[i] < 0 || word[i] >= t.words || bit[i] < 0 || bit[i] >= t.bits) return -1;
            if (i && clock[i] < clock[i - 1]) return -1;
            flips.push_back({clock[i], target[i], word[i], bit[i]});
        }
        return 0;
    }
    int flips_pending() const { return (int)(flips.size() - flip_next); }
    // whether a flip comes before the edge that ends clock ``to`` - 1
    inline bool flip_before(int64_t to) const {
        return flip_next < flips.size() && flips[flip_next].clock < to;
    }
    // the flips after the edge ending clock ``c``, then the logic that reads them settled
    inline void flips_at(int64_t c) {
        if (flip_next >= flips.size() || flips[flip_next].clock != c) return;
        while (flip_next < flips.size() && flips[flip_next].clock == c) {
            const Flip &f = flips[flip_next++];
            const Target &t = targets[f.target];
            uint8_t *p = (uint8_t *)t.var->datap();
            if (t.var->udims()) p = (uint8_t *)t.var->datapAdjustIndex(p, 1, f.word);
            p[f.bit >> 3] ^= (uint8_t)(1u << (f.bit & 7));     // little-endian words, wide too
        }
        top->eval();
    }
#endif
};

// Words to write at word boundaries: (clock, address, value) sorted by clock; an event is due at
// the first word boundary at or after its clock (a negative clock is never due), as the golden
// models' schedules say (isa.wnc.golden.IOSchedule, isa.dda.golden.ADSchedule).
template <typename V> struct Schedule {
    std::vector<int64_t> clock;
    std::vector<uint8_t> addr;
    std::vector<V> value;
    size_t next = 0;
    int64_t last = -1;                  // the boundary last served
    template <typename C> void assign(const C *c, const uint8_t *a, const V *v, int n) {
        clock.assign(c, c + n);
        addr.assign(a, a + n);
        value.assign(v, v + n);
        next = 0;
    }
    // at the boundary ``now``: whether an event with last < clock <= now is due
    bool due(int64_t now) {
        while (next < clock.size() && clock[next] <= last) next++;
        return next < clock.size() && clock[next] <= now;
    }
    // every due event through ``write(address, value)``; ``now`` served
    template <typename W> void apply(int64_t now, W write) {
        while (next < clock.size() && clock[next] <= now) { write(addr[next], value[next]); next++; }
        last = now;
    }
};
