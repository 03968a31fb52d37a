// What both Verilator harnesses share (wnc.cpp, the whole-number computer of report Section V.4;
// dda.cpp, the DDA of Section V.3): the Verilated model's lifecycle, one clock (one evaluation
// per clock on the fast path, see build.py), a waveform of a window of clocks in real time, and
// the schedule of words written at word boundaries with the machine held (the A/D words).
//
// Macros (build.py): HARNESS_TRACE for the build that can write VCD; HARNESS_ONE_EVAL where
// Verilator's generated internals for the fast path exist.
#pragma once
#include <stdint.h>
#include <vector>
#include "Vtop.h"
#ifdef HARNESS_ONE_EVAL
#include "Vtop___024root.h"
// the model's evaluation proper, without Vtop::eval_step's per-call bookkeeping (two mutexes)
void Vtop___024root___eval(Vtop___024root *vlSelf);
#endif
#include "verilated.h"
#ifdef HARNESS_TRACE
#include "verilated_vcd_c.h"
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
