// Verilator harness of the DDA (report Section V.3): the same procedure as the Amaranth test
// bench in sim/engines/dda/amaranth.py, in C++ for speed (the model's lifecycle, clock,
// waveform and A/D schedule: common.h). At every word boundary: write the A/D
// words that are due (machine held one clock per word, between word times), run one word time
// of 20 clocks, read the check port's record; at every cycle end read the 8 D/A words.
//
// DDA_UPSETS (the upset build, sim/engines/dda/verilator.py): the design's registers, memories
// and shift registers are public_flat_rw (rtl/state.py's .vlt) and a schedule of bit flips
// inverts each right after the clock edge that ends its clock (common.h's HARNESS_UPSETS);
// a word time with a flip is run a clock at a time.
//
// A variant of the machine (isa/dda/params.py: a longer word, more units) is compiled with its
// sizes (sim/engines/dda/verilator.py harness_defines): DDA_WORD_BITS, DDA_INTEGRATORS,
// DDA_SERVOS, DDA_INC_ADDRS; without them, the report's machine.
#include "dda.h"
#define HARNESS_CLOCK_EDGE
#ifdef DDA_UPSETS
#define HARNESS_UPSETS
#endif
#include "common.h"

// Verilator spells the flattened port "check__y" (Amaranth) as "check___05Fy"
#define CHECK(field) check___05F##field

#ifndef DDA_WORD_BITS
#define DDA_WORD_BITS 20
#endif
#ifndef DDA_INTEGRATORS
#define DDA_INTEGRATORS 32
#endif
#ifndef DDA_SERVOS
#define DDA_SERVOS 16
#endif
#ifndef DDA_INC_ADDRS
#define DDA_INC_ADDRS 64
#endif
// a word time is a clock per bit (docs/interpretations.md W-1: the clock stays 5 MHz)
static const int BIT_TIMES = DDA_WORD_BITS, UNITS = DDA_INTEGRATORS + DDA_SERVOS, CHANNELS = 15,
                 DA_CHANNELS = 8, INC_ADDRS = DDA_INC_ADDRS;
static const uint64_t HALF_NS = 100;      // 5 MHz: 200 ns a clock

struct Harness : Model {
    uint64_t cycle = 0;
    Schedule<uint32_t> ad;                  // the A/D words
    std::vector<uint8_t> reload;
    std::vector<uint64_t> upset_clock;      // sorted; kind 1 Y bit, 2 R bit, 3 increment
    std::vector<uint8_t> upset_kind;
    size_t upset_next = 0;
    Harness() : Model(HALF_NS) {}
    // the flips after the edge ending clock ``c`` (none but in the upset build)
    inline void flips_after(int64_t c) {
#ifdef DDA_UPSETS
        flips_at(c);
#else
        (void)c;
#endif
    }
    inline bool flip_in_word() const {
#ifdef DDA_UPSETS
        return flip_before((int64_t)clock + BIT_TIMES);
#else
        return false;
#endif
    }
    void write_ad(int channel, uint32_t value) {     // machine held by the caller
        top->ad_write_en = 1; top->ad_write_addr = channel; top->ad_write_data = value;
        tick();
        top->ad_write_en = 0;
    }
    void record(dda_record *r) {
        r->cycle = (uint32_t)cycle;
        r->unit = top->CHECK(unit);
        r->dz = top->CHECK(dz);
        r->ch_dz = top->CHECK(ch_dz);
        r->flags = top->CHECK(y_overflow) | top->CHECK(lost) << 1 | top->CHECK(load) << 2
                   | top->CHECK(checked) << 3 | top->CHECK(cp) << 4 | top->CHECK(ch_cp) << 5
                   | (top->CHECK(valid) ? 0 : 0x80);          // bit 7: no record shown
        r->y = top->CHECK(y); r->r = top->CHECK(r); r->w = top->CHECK(w);
    }
    uint32_t read_da(int j) { top->da_addr = j; top->eval(); return top->da_data; }
};

extern "C" {

int dda_has_trace(void) { return HAS_TRACE; }

int dda_fast_path(void) { return FAST_PATH; }

void *dda_create(const char *vcd_path, uint64_t vcd_from, uint64_t vcd_to) {
    Harness *h = new Harness();
    // everything is traced, the shift-register segments too: about 4 GB per million clocks,
    // so trace a window
    h->open_vcd(vcd_path, vcd_from, vcd_to);
    Vtop *t = h->top;
    t->run = 0; t->reload = 0; t->load_en = 0; t->ad_write_en = 0;
    t->upset_y = 0; t->upset_r = 0; t->upset_inc = 0;
    h->reset();
    return h;
}

void dda_destroy(void *p) { delete (Harness *)p; }

void dda_load(void *p, const uint8_t *sel, const uint8_t *addr, const uint64_t *data, int n) {
    Harness *h = (Harness *)p;
    Vtop *t = h->top;
    t->run = 0;
    for (int i = 0; i < n; i++) {
        t->load_en = 1; t->load_sel = sel[i]; t->load_addr = addr[i]; t->load_data = data[i];
        h->tick();
    }
    t->load_en = 0;
}

#ifdef DDA_FAULTS
// the fault-campaign netlist (rtl/synth/faults.py): output of cell ``site`` stuck at ``value``;
// site 0: no fault. One clock with the machine held latches the selection.
void dda_set_fault(void *p, int site, int value) {
    Harness *h = (Harness *)p;
    h->top->fault_site = site;
    h->top->fault_value = value;
    h->top->run = 0;
    h->tick();
}
#endif

void dda_set_ad(void *p, const int64_t *clock, const uint8_t *channel, const uint32_t *value,
                int n) {
    ((Harness *)p)->ad.assign(clock, channel, value, n);
}

void dda_set_reload(void *p, const uint8_t *reload, int n) {
    ((Harness *)p)->reload.assign(reload, reload + n);
}

void dda_set_upsets(void *p, const uint64_t *clock, const uint8_t *kind, int n) {
    Harness *h = (Harness *)p;
    h->upset_clock.assign(clock, clock + n);
    h->upset_kind.assign(kind, kind + n);
    h->upset_next = 0;
}

void dda_run(void *p, int cycles, int keep, dda_record *rec, int32_t *da) {
    Harness *h = (Harness *)p;
    Vtop *t = h->top;
    int nr = 0, nd = 0;
    t->run = 1;
    if (h->clock == 0) h->flips_after(-1);     // before the first clock: the loaded images
    for (int k = 0; k < cycles; k++) {
        uint64_t next = h->cycle + 1;
        t->reload = next < h->reload.size() ? h->reload[next] != 0 : 0;
        for (int u = 0; u < UNITS; u++) {
            // the A/D words due at this boundary, the machine held one clock per word
            int64_t now = (int64_t)h->clock;
            if (h->ad.due(now)) {
                t->run = 0;
                h->ad.apply(now, [h](uint8_t ch, uint32_t value) { h->write_ad(ch, value); });
                t->run = 1;
            }
            h->ad.last = now;
            while (h->upset_next < h->upset_clock.size()
                   && h->upset_clock[h->upset_next] < h->clock) h->upset_next++;
            if (h->upset_next < h->upset_clock.size()
                    && h->upset_clock[h->upset_next] < h->clock + BIT_TIMES) {
                // a word with upsets: every clock a full evaluation, the upset inputs set for
                // the clocks they name
                for (int i = 0; i < BIT_TIMES; i++) {
                    t->upset_y = t->upset_r = t->upset_inc = 0;
                    while (h->upset_next < h->upset_clock.size()
                           && h->upset_clock[h->upset_next] == h->clock + i) {
                        uint8_t k = h->upset_kind[h->upset_next++];
                        if (k == 1) t->upset_y = 1;
                        else if (k == 2) t->upset_r = 1;
                        else t->upset_inc = 1;
                    }
                    h->tick();
                    h->flips_after((int64_t)h->clock + i);
                }
                t->upset_y = t->upset_r = t->upset_inc = 0;
            } else if (h->flip_in_word()) {
                // a word with flips: the first clock a full evaluation (the inputs may have
                // changed), the others only the edge; a flip re-evaluates (flips_at)
                h->tick();
                h->flips_after((int64_t)h->clock);
                for (int i = 1; i < BIT_TIMES; i++) {
                    h->clock_edge();
                    h->flips_after((int64_t)h->clock + i);
                }
            } else {
                h->tick();                     // the inputs may have changed: a full evaluation
                for (int i = 1; i < BIT_TIMES; i++) h->clock_edge();
            }
            h->clock += BIT_TIMES;
            if (keep) h->record(&rec[nr++]);
        }
        for (int j = 0; j < DA_CHANNELS; j++) da[nd++] = (int32_t)h->read_da(j);
        h->cycle++;
    }
}

#ifdef DDA_UPSETS
int dda_upset_target(void *p, const char *scope, const char *var, int *bits, int *words) {
    return ((Harness *)p)->upset_target(scope, var, bits, words);
}

int dda_set_flips(void *p, const int64_t *clock, const int *target, const int *word,
                  const int *bit, int n) {
    return ((Harness *)p)->set_flips(clock, target, word, bit, n);
}

int dda_flips_pending(void *p) { return ((Harness *)p)->flips_pending(); }
#endif

void dda_state(void *p, uint64_t *clock, uint32_t *y, uint32_t *r, uint32_t *w, uint8_t *inc,
               uint32_t *da, int *alarm) {
    Harness *h = (Harness *)p;
    Vtop *t = h->top;
    *clock = h->clock;
    t->run = 0;                               // the shift registers' words show while held
    for (int a = 0; a < INC_ADDRS; a++) {
        t->peek_addr = a;
        t->eval();
        inc[a] = t->peek_inc;
        if (a < UNITS) { y[a] = t->peek_y; r[a] = t->peek_r; }
        if (a < CHANNELS) w[a] = t->peek_w;
    }
    for (int j = 0; j < DA_CHANNELS; j++) da[j] = h->read_da(j);
    *alarm = t->alarm;
}

}
