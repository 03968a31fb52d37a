// Stepping-session harness of the whole-number computer (report Section V.4; the C interface
// and its purpose: wnc_session.h). The same word-boundary procedure as wnc.cpp (read the
// retirement port; at a frame end the interrupt; write the A/D words that are due, the machine
// held one clock a word; then the word time), but resumable at any clock, with breakpoints and
// watches checked at every word boundary. Built as its own cached variant with the design's
// registers and scratchpad writable (rtl/state.py's .vlt, common.h's HARNESS_UPSETS lookup).
#include "wnc_session.h"
#define HARNESS_CLOCK_EDGE
#define HARNESS_UPSETS
#include <string.h>
#include <deque>
#include "common.h"

#define RETIRE(field) retire___05F##field

static const uint64_t BIT_TIMES = 16, FRAME_CLOCKS = 40000, ROM_WORDS = 256;
static const uint64_t HALF_NS = 250;

struct Feed { uint64_t clock; int addr; uint16_t value; };
struct Watch { int id, word; uint8_t last[16]; int n; };

struct Session : Model {
    uint64_t retired = 0, last_end = 0;
    bool checked = true;        // this boundary's retirement, breakpoints and watches seen
    bool io_done = false;       // this boundary's A/D words written
    bool dirty = true;          // an input changed since the last full evaluation
    std::deque<Feed> feed;
    uint8_t breaks[ROM_WORDS] = {0};
    std::vector<Watch> watches;
    ws_status last = {};
    Session() : Model(HALF_NS) { last.watch = -1; last.fetch_pc = 0; }
    void write_word(int addr, uint16_t value) {
        top->io_write_en = 1; top->io_write_addr = addr; top->io_write_data = value;
        tick();
        top->io_write_en = 0;
        dirty = true;
    }
    uint8_t *cell(int id, int word) {
        if (id < 0 || id >= (int)targets.size() || word < 0 || word >= targets[id].words)
            return nullptr;
        const VerilatedVar *v = targets[id].var;
        uint8_t *p = (uint8_t *)v->datap();
        if (v->udims()) p = (uint8_t *)v->datapAdjustIndex(p, 1, word);
        return p;
    }
    int bytes(int id) const { return (targets[id].bits + 7) / 8; }
    void snapshot(Watch &w) { uint8_t *p = cell(w.id, w.word); memcpy(w.last, p, w.n); }
    int changed() {
        for (size_t i = 0; i < watches.size(); i++) {
            Watch &w = watches[i];
            uint8_t *p = cell(w.id, w.word);
            if (memcmp(p, w.last, w.n)) { memcpy(w.last, p, w.n); return (int)i; }
        }
        return -1;
    }
    void record(bool interrupt) {
        last.last_clock = last_end;
        last.last_clocks = (uint32_t)(clock - last_end);
        last.last_pc = top->RETIRE(pc);
        last.last_word = top->RETIRE(word);
        last.last_ext = top->RETIRE(ext);
        last.last_ext_valid = top->RETIRE(ext_valid);
        last.last_interrupt = interrupt;
    }
    void fill(ws_status *out) {
        last.clock = clock;
        last.retired = retired;
        if (out) *out = last;
    }
};

extern "C" {

int ws_fast_path(void) { return FAST_PATH; }

void *ws_create(void) {
    Session *s = new Session();
    Vtop *t = s->top;
    t->run = 0; t->rom_load_en = 0; t->io_write_en = 0;
    s->reset();
    return s;
}

void ws_destroy(void *p) { delete (Session *)p; }

void ws_load(void *p, const uint16_t *rom, int n_rom, const uint16_t *scratch, int n_scratch) {
    Session *s = (Session *)p;
    Vtop *t = s->top;
    t->run = 0;
    for (int i = 0; i < n_rom; i++) {
        t->rom_load_en = 1; t->rom_load_addr = i; t->rom_load_data = rom[i];
        s->tick();
    }
    t->rom_load_en = 0;
    for (int i = 0; i < n_scratch; i++) s->write_word(i, scratch[i]);
}

int ws_var(void *p, const char *scope, const char *var, int *bits, int *words) {
    return ((Session *)p)->upset_target(scope, var, bits, words);
}

int ws_read(void *p, int id, int word, uint8_t *out, int n) {
    Session *s = (Session *)p;
    uint8_t *c = s->cell(id, word);
    if (!c) return -1;
    int m = s->bytes(id);
    memset(out, 0, n);
    memcpy(out, c, n < m ? n : m);
    return 0;
}

int ws_write(void *p, int id, int word, const uint8_t *in, int n) {
    Session *s = (Session *)p;
    uint8_t *c = s->cell(id, word);
    if (!c) return -1;
    int m = s->bytes(id), bits = s->targets[id].bits;
    memcpy(c, in, n < m ? n : m);
    if (bits % 8) c[m - 1] &= (uint8_t)((1u << (bits % 8)) - 1);    // no bits above the word
    s->top->eval();
    return 0;
}

void ws_feed(void *p, uint64_t clock, int addr, uint16_t value) {
    Session *s = (Session *)p;
    Feed f = {clock, addr, value};
    auto it = s->feed.end();          // in clock order, a tie after the words already queued
    while (it != s->feed.begin() && (it - 1)->clock > clock) --it;
    s->feed.insert(it, f);
}

int ws_pending(void *p) { return (int)((Session *)p)->feed.size(); }

void ws_set_breaks(void *p, const uint8_t *map) { memcpy(((Session *)p)->breaks, map, ROM_WORDS); }

void ws_set_watches(void *p, const int *id, const int *word, int n) {
    Session *s = (Session *)p;
    s->watches.clear();
    for (int i = 0; i < n; i++) {
        if (!s->cell(id[i], word[i])) continue;
        Watch w = {id[i], word[i], {0}, s->bytes(id[i]) < 16 ? s->bytes(id[i]) : 16};
        s->watches.push_back(w);
    }
}

void ws_status_of(void *p, ws_status *out) { ((Session *)p)->fill(out); }

void ws_copy(void *dst, const void *src) {
    Session *d = (Session *)dst;
    const Session *s = (const Session *)src;
    d->clock = s->clock; d->retired = s->retired; d->last_end = s->last_end;
    d->checked = s->checked; d->io_done = s->io_done;
    d->feed = s->feed;
    memcpy(d->breaks, s->breaks, ROM_WORDS);
    d->last = s->last;
    d->dirty = true;
    d->top->eval();
}

int ws_run(void *p, uint64_t stop, int64_t max_instr, ws_status *out) {
    Session *s = (Session *)p;
    Vtop *t = s->top;
    int64_t done = 0;
    int reason = 0;
    for (Watch &w : s->watches) s->snapshot(w);    // changes made during this run
    s->last.watch = -1;
    if (!t->run) { t->run = 1; s->dirty = true; }
    for (;;) {
        bool boundary = s->clock % BIT_TIMES == 0;
        if (boundary && !s->checked) {
            s->checked = true;
            int valid = t->RETIRE(valid), abandoned = valid && t->RETIRE(interrupt);
            s->last.fetch_pc = -1;
            if (valid && !abandoned) {
                s->record(false);
                s->last_end = s->clock;
                s->retired++;
                done++;
                s->last.fetch_pc = t->program_counter;
            }
            if (s->clock % FRAME_CLOCKS == 0) {          // the interrupt restarts at 0
                s->last_end = s->clock;
                s->last.fetch_pc = 0;
            }
            if (valid && !abandoned && max_instr >= 0 && done >= max_instr) { reason = 1; break; }
            if (s->last.fetch_pc >= 0 && s->breaks[s->last.fetch_pc]) { reason = 2; break; }
            int w = s->changed();
            if (w >= 0) { s->last.watch = w; reason = 3; break; }
        }
        if (s->clock >= stop) { reason = 0; break; }
        if (boundary && !s->io_done) {
            s->io_done = true;
            // an instruction the interrupt abandoned, seen as the run goes on from the
            // boundary (as the golden model's interrupt, which restarts the program)
            if (t->RETIRE(valid) && t->RETIRE(interrupt)) {
                s->record(true);
                s->last_end = s->clock;
            }
            if (!s->feed.empty() && s->feed.front().clock <= s->clock) {
                t->run = 0;
                while (!s->feed.empty() && s->feed.front().clock <= s->clock) {
                    s->write_word(s->feed.front().addr, s->feed.front().value);
                    s->feed.pop_front();
                }
                t->run = 1;
            }
        }
        if (boundary && s->clock + BIT_TIMES <= stop) {
            // a full evaluation only where an input changed since the last one
            if (s->dirty) { s->tick(); s->dirty = false; } else s->clock_edge();
            for (uint64_t i = 1; i < BIT_TIMES; i++) s->clock_edge();
            s->clock += BIT_TIMES;
        } else {
            s->tick();
            s->dirty = false;
            s->clock++;
        }
        if (s->clock % BIT_TIMES == 0) { s->checked = false; s->io_done = false; }
    }
    s->fill(out);
    return reason;
}

}
