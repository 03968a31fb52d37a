// Verilator harness of the whole-number computer (report Section V.4): the same procedure as the
// Amaranth test bench in sim/engines/wnc/amaranth.py, in C++ for speed (the model's lifecycle,
// clock, waveform and A/D schedule: common.h). At every word boundary: read the
// retirement port, read the D/A words at a frame end, write the A/D words that are due (machine
// held one clock per word, between word times), then run one word time of 16 clocks.
//
// WNC_UPSETS (the upset build, sim/engines/wnc/verilator.py): the design's registers and
// scratchpad are public_flat_rw (rtl/state.py's .vlt) and a schedule of bit flips inverts each
// right after the clock edge that ends its clock (common.h's HARNESS_UPSETS).
#include "wnc.h"
#ifdef WNC_UPSETS
#define HARNESS_CLOCK_EDGE
#define HARNESS_UPSETS
#endif
#include "common.h"

// Verilator spells the flattened port "retire__x" (Amaranth) as "retire___05Fx"
#define RETIRE(field) retire___05F##field

static const uint64_t BIT_TIMES = 16, FRAME_CLOCKS = 40000, SCRATCH_WORDS = 31;
static const uint64_t HALF_NS = 250;      // 2 MHz: 500 ns a clock

struct Harness : Model {
    uint64_t last_end = 0;
    uint64_t retired = 0;
    Schedule<uint16_t> io;                 // the A/D words
    std::vector<uint8_t> readout;
    int watch_pc = -1;                    // first retirement at this PC in each frame -> busy
    std::vector<uint32_t> busy;
    Harness() : Model(HALF_NS) {}
    uint16_t read_word(int addr) { top->da_addr = addr; top->eval(); return top->da_data; }
    void write_word(int addr, uint16_t value) {     // machine held by the caller
        top->io_write_en = 1; top->io_write_addr = addr; top->io_write_data = value;
        tick();
        top->io_write_en = 0;
    }
    void record(wnc_record *r) {
        r->clock = last_end;
        r->clocks = (uint32_t)(clock - last_end);
        r->interrupt = top->RETIRE(interrupt);
        r->ext_valid = top->RETIRE(ext_valid);
        r->write_valid = top->RETIRE(write_valid);
        r->write_addr = top->RETIRE(write_addr);
        r->pc = top->RETIRE(pc); r->word = top->RETIRE(word); r->ext = top->RETIRE(ext);
        r->a = top->accumulator; r->mq = top->mq; r->x = top->RETIRE(x);
    }
};

extern "C" {

int wnc_has_trace(void) { return HAS_TRACE; }

void *wnc_create(const char *vcd_path, uint64_t vcd_from, uint64_t vcd_to) {
    Harness *h = new Harness();
    h->open_vcd(vcd_path, vcd_from, vcd_to);
    Vtop *t = h->top;
    t->run = 0; t->rom_load_en = 0; t->io_write_en = 0;
    h->reset();
    return h;
}

void wnc_destroy(void *p) { delete (Harness *)p; }

void wnc_load(void *p, const uint16_t *rom, int n_rom, const uint16_t *scratch, int n_scratch) {
    Harness *h = (Harness *)p;
    Vtop *t = h->top;
    t->run = 0;
    for (int i = 0; i < n_rom; i++) {
        t->rom_load_en = 1; t->rom_load_addr = i; t->rom_load_data = rom[i];
        h->tick();
    }
    t->rom_load_en = 0;
    for (int i = 0; i < n_scratch; i++) h->write_word(i, scratch[i]);
}

void wnc_set_io(void *p, const uint64_t *clock, const uint8_t *addr, const uint16_t *value, int n) {
    ((Harness *)p)->io.assign(clock, addr, value, n);
}

void wnc_set_readout(void *p, const uint8_t *addr, int n) {
    ((Harness *)p)->readout.assign(addr, addr + n);
}

uint64_t wnc_clock(void *p) { return ((Harness *)p)->clock; }

// Runs to clock ``stop`` (or ``max_instr`` retirements): 0. Comes back early with 1 when the
// buffers are full, with 2 at the first word boundary at or after ``slice_end`` (so that the
// caller gets control back often: Ctrl-C acts within a slice); called again, it carries on.
int wnc_run(void *p, uint64_t stop, uint64_t slice_end, int64_t max_instr, int keep_trace,
            wnc_record *rec, int rec_cap, int *n_rec, uint16_t *frames, int frames_cap,
            int *n_frames) {
    Harness *h = (Harness *)p;
    Vtop *t = h->top;
    int nr = 0, nf = 0, nread = (int)h->readout.size();
    int status = 0;
    t->run = 1;
#ifdef WNC_UPSETS
    if (h->clock == 0) h->flips_at(-1);        // before the first clock: the loaded images
#endif
    for (;;) {
        // room for two records and one readout, or come back with empty buffers
        if ((keep_trace && nr + 2 > rec_cap) || (nread && nf + nread > frames_cap)) {
            status = 1;
            break;
        }
        int valid = t->RETIRE(valid), abandoned = valid && t->RETIRE(interrupt);
        if (valid && !abandoned) {
            if (keep_trace) h->record(&rec[nr++]);
            if (h->watch_pc >= 0 && t->RETIRE(pc) == h->watch_pc) {
                uint64_t frame = h->last_end / FRAME_CLOCKS;     // its fetch began at last_end
                if (h->busy.size() <= frame) h->busy.resize(frame + 1, UINT32_MAX);
                if (h->busy[frame] == UINT32_MAX) h->busy[frame] = (uint32_t)(h->last_end % FRAME_CLOCKS);
            }
            h->last_end = h->clock;
            h->retired++;
            if (max_instr >= 0 && (int64_t)h->retired >= max_instr) break;
        }
        if (h->clock >= stop) break;
        if (abandoned) {
            if (keep_trace) h->record(&rec[nr++]);
            h->last_end = h->clock;
        }
        if (h->clock % FRAME_CLOCKS == 0) {
            h->last_end = h->clock;
            if (h->clock > 0)
                for (int i = 0; i < nread; i++) frames[nf++] = h->read_word(h->readout[i]);
        }
        // the A/D words due at this boundary, the machine held one clock per word
        int64_t now = (int64_t)h->clock;
        if (h->io.due(now)) {
            t->run = 0;
            h->io.apply(now, [h](uint8_t addr, uint16_t value) { h->write_word(addr, value); });
            t->run = 1;
        }
        h->io.last = now;
#ifdef WNC_UPSETS
        // the first clock a full evaluation (the inputs may have changed), the others only the
        // edge; a flip re-evaluates (flips_at)
        h->tick();
        h->flips_at(now);
        for (uint64_t i = 1; i < BIT_TIMES; i++) { h->clock_edge(); h->flips_at(now + (int64_t)i); }
#else
        for (uint64_t i = 0; i < BIT_TIMES; i++) h->tick();
#endif
        h->clock += BIT_TIMES;
        if (h->clock >= slice_end) {
            status = 2;
            break;
        }
    }
    *n_rec = nr;
    *n_frames = nf;
    return status;
}

#ifdef WNC_FAULTS
// the fault-campaign netlist (rtl/synth/faults.py): output of cell ``site`` stuck at ``value``;
// site 0: no fault
void wnc_set_fault(void *p, int site, int value) {
    Harness *h = (Harness *)p;
    h->top->fault_site = site;
    h->top->fault_value = value;
    h->top->run = 0;            // one clock with the machine held latches the selection
    h->tick();
}
#endif

#ifdef WNC_UPSETS
int wnc_upset_target(void *p, const char *scope, const char *var, int *bits, int *words) {
    return ((Harness *)p)->upset_target(scope, var, bits, words);
}

int wnc_set_upsets(void *p, const int64_t *clock, const int *target, const int *word,
                   const int *bit, int n) {
    return ((Harness *)p)->set_flips(clock, target, word, bit, n);
}

int wnc_upsets_pending(void *p) { return ((Harness *)p)->flips_pending(); }
#endif

void wnc_set_watch(void *p, int pc) { ((Harness *)p)->watch_pc = pc; }

int wnc_busy(void *p, uint32_t *out, int cap) {
    Harness *h = (Harness *)p;
    int n = (int)h->busy.size() < cap ? (int)h->busy.size() : cap;
    for (int i = 0; i < n; i++) out[i] = h->busy[i];
    return n;
}

void wnc_state(void *p, uint64_t *clock, uint16_t *pc, uint16_t *a, uint16_t *mq, uint16_t *mem) {
    Harness *h = (Harness *)p;
    *clock = h->clock;
    *pc = h->top->program_counter;
    *a = h->top->accumulator;
    *mq = h->top->mq;
    for (uint64_t i = 0; i < SCRATCH_WORDS; i++) mem[i] = h->read_word((int)i);
}

}
