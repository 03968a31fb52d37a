// Stepping-session harness of the DDA (report Section V.3; the C interface and its purpose:
// dda_session.h). The same word-boundary procedure as dda.cpp (the reload input set for the
// next cycle at a cycle boundary, the A/D words that are due written with the machine held one
// clock a word, the word time of BIT_TIMES clocks, then the check port's record), resumable at
// any clock, with breakpoints and watches checked at every word boundary. Built as its own
// cached variant with the design's registers, memories and shift registers writable
// (rtl/state.py's .vlt; common.h's HARNESS_UPSETS lookup). A variant of the machine
// (isa/dda/params.py) is compiled with its sizes, as dda.cpp is (DDA_WORD_BITS, ...).
#include "dda_session.h"
#define HARNESS_CLOCK_EDGE
#define HARNESS_UPSETS
#include <string.h>
#include <deque>
#include "common.h"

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
static const uint64_t BIT_TIMES = DDA_WORD_BITS, UNITS = DDA_INTEGRATORS + DDA_SERVOS;
static const uint64_t CYCLE_CLOCKS = BIT_TIMES * UNITS;
static const uint64_t HALF_NS = 100;

struct Feed { uint64_t clock; int channel; uint32_t value; };
struct Watch { int id, word; uint8_t last[16]; int n; };
struct UnitWatch { int unit, kind; int64_t value, last; };
struct Input { uint64_t clock; int kind; };

static int64_t signed_word(uint32_t raw) {
    uint64_t m = (uint64_t)1 << (BIT_TIMES - 1);
    return (int64_t)((raw & ((m << 1) - 1)) ^ m) - (int64_t)m;
}

struct Session : Model {
    uint64_t units = 0;
    bool checked = true, io_done = false;
    bool dirty = true;          // an input changed since the last full evaluation
    int reload_every = 0;
    std::deque<Feed> feed;
    std::deque<Input> inputs;           // sorted by clock
    std::vector<uint8_t> breaks;
    std::vector<Watch> watches;
    std::vector<UnitWatch> unit_watches;
    ds_status last = {};
    Session() : Model(HALF_NS), breaks(UNITS, 0) { last.watch = -1; }
    void write_ad(int channel, uint32_t value) {
        top->ad_write_en = 1; top->ad_write_addr = channel; top->ad_write_data = value;
        tick();
        top->ad_write_en = 0;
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
    int changed() {
        for (size_t i = 0; i < watches.size(); i++) {
            Watch &w = watches[i];
            uint8_t *p = cell(w.id, w.word);
            if (memcmp(p, w.last, w.n)) { memcpy(w.last, p, w.n); return (int)i; }
        }
        return -1;
    }
    void record() {
        last.cycle = (uint32_t)((clock - 1) / CYCLE_CLOCKS);
        last.unit = top->CHECK(unit);
        last.dz = top->CHECK(dz);
        last.ch_dz = top->CHECK(ch_dz);
        last.flags = top->CHECK(y_overflow) | top->CHECK(lost) << 1 | top->CHECK(load) << 2
                     | top->CHECK(checked) << 3 | top->CHECK(cp) << 4 | top->CHECK(ch_cp) << 5
                     | 0x40 | (top->CHECK(valid) ? 0 : 0x80);
        last.y = top->CHECK(y); last.r = top->CHECK(r); last.w = top->CHECK(w);
    }
    // the unit watch the record fires, or -1
    int unit_fired() {
        for (size_t i = 0; i < unit_watches.size(); i++) {
            UnitWatch &u = unit_watches[i];
            if (u.unit != last.unit) continue;
            int64_t y = signed_word(last.y), was = u.last;
            u.last = y;
            bool fire = u.kind == 0 ? y != was
                      : u.kind == 1 ? (was < u.value && y >= u.value) || (was > u.value && y <= u.value)
                      : (last.flags & 1) != 0;
            if (fire) return (int)(watches.size() + i);
        }
        return -1;
    }
    bool input_in(uint64_t from, uint64_t to) const {
        return !inputs.empty() && inputs.front().clock < to && inputs.front().clock >= from;
    }
};

extern "C" {

int ds_fast_path(void) { return FAST_PATH; }

void *ds_create(void) {
    Session *s = new Session();
    Vtop *t = s->top;
    t->run = 0; t->reload = 0; t->load_en = 0; t->ad_write_en = 0;
    t->upset_y = 0; t->upset_r = 0; t->upset_inc = 0;
    s->reset();
    return s;
}

void ds_destroy(void *p) { delete (Session *)p; }

void ds_load(void *p, const uint8_t *sel, const uint8_t *addr, const uint64_t *data, int n) {
    Session *s = (Session *)p;
    Vtop *t = s->top;
    t->run = 0;
    for (int i = 0; i < n; i++) {
        t->load_en = 1; t->load_sel = sel[i]; t->load_addr = addr[i]; t->load_data = data[i];
        s->tick();
    }
    t->load_en = 0;
    s->dirty = true;
}

int ds_var(void *p, const char *scope, const char *var, int *bits, int *words) {
    return ((Session *)p)->upset_target(scope, var, bits, words);
}

int ds_read(void *p, int id, int word, uint8_t *out, int n) {
    Session *s = (Session *)p;
    uint8_t *c = s->cell(id, word);
    if (!c) return -1;
    int m = s->bytes(id);
    memset(out, 0, n);
    memcpy(out, c, n < m ? n : m);
    return 0;
}

int ds_write(void *p, int id, int word, const uint8_t *in, int n) {
    Session *s = (Session *)p;
    uint8_t *c = s->cell(id, word);
    if (!c) return -1;
    int m = s->bytes(id), bits = s->targets[id].bits;
    memcpy(c, in, n < m ? n : m);
    if (bits % 8) c[m - 1] &= (uint8_t)((1u << (bits % 8)) - 1);
    s->top->eval();
    return 0;
}

void ds_feed(void *p, uint64_t clock, int channel, uint32_t value) {
    Session *s = (Session *)p;
    Feed f = {clock, channel, value};
    auto it = s->feed.end();
    while (it != s->feed.begin() && (it - 1)->clock > clock) --it;
    s->feed.insert(it, f);
}

int ds_pending(void *p) { return (int)((Session *)p)->feed.size(); }

void ds_set_reload(void *p, int every) { ((Session *)p)->reload_every = every; }

void ds_upset_input(void *p, uint64_t clock, int kind) {
    Session *s = (Session *)p;
    Input u = {clock, kind};
    auto it = s->inputs.end();
    while (it != s->inputs.begin() && (it - 1)->clock > clock) --it;
    s->inputs.insert(it, u);
}

void ds_set_breaks(void *p, const uint8_t *map, int n) {
    Session *s = (Session *)p;
    for (uint64_t u = 0; u < UNITS; u++) s->breaks[u] = (int)u < n ? map[u] : 0;
}

void ds_set_watches(void *p, const int *id, const int *word, int n) {
    Session *s = (Session *)p;
    s->watches.clear();
    for (int i = 0; i < n; i++) {
        if (!s->cell(id[i], word[i])) continue;
        Watch w = {id[i], word[i], {0}, s->bytes(id[i]) < 16 ? s->bytes(id[i]) : 16};
        s->watches.push_back(w);
    }
}

void ds_set_unit_watches(void *p, const int *unit, const int *kind, const int64_t *value,
                         const int64_t *start, int n) {
    Session *s = (Session *)p;
    s->unit_watches.clear();
    for (int i = 0; i < n; i++) s->unit_watches.push_back({unit[i], kind[i], value[i], start[i]});
}

void ds_status_of(void *p, ds_status *out) {
    Session *s = (Session *)p;
    s->last.clock = s->clock;
    s->last.units = s->units;
    *out = s->last;
}

void ds_copy(void *dst, const void *src) {
    Session *d = (Session *)dst;
    const Session *s = (const Session *)src;
    d->clock = s->clock; d->units = s->units;
    d->checked = s->checked; d->io_done = s->io_done;
    d->reload_every = s->reload_every;
    d->feed = s->feed; d->inputs = s->inputs; d->breaks = s->breaks;
    d->last = s->last;
    d->top->reload = s->top->reload;
    d->dirty = true;
    d->top->eval();
}

int ds_run(void *p, uint64_t stop, int64_t max_units, ds_status *out) {
    Session *s = (Session *)p;
    Vtop *t = s->top;
    int64_t done = 0;
    int reason = 0;
    for (Watch &w : s->watches) memcpy(w.last, s->cell(w.id, w.word), w.n);
    s->last.watch = -1;
    if (!t->run) { t->run = 1; s->dirty = true; }
    for (;;) {
        bool boundary = s->clock % BIT_TIMES == 0;
        if (boundary && !s->checked) {
            s->checked = true;
            int fired = -1;
            if (s->clock > 0) {
                s->record();
                s->units++;
                done++;
                fired = s->unit_fired();
            }
            if (s->clock > 0 && max_units >= 0 && done >= max_units) { reason = 1; break; }
            if (s->breaks[(s->clock % CYCLE_CLOCKS) / BIT_TIMES]) { reason = 2; break; }
            if (fired < 0) fired = s->changed();
            if (fired >= 0) { s->last.watch = fired; reason = 3; break; }
        }
        if (s->clock >= stop) { reason = 0; break; }
        if (boundary && !s->io_done) {
            s->io_done = true;
            if (s->clock % CYCLE_CLOCKS == 0) {     // the next cycle a load cycle?
                uint64_t next = s->clock / CYCLE_CLOCKS + 1;
                bool reload = s->reload_every > 0 && next % s->reload_every == 0;
                if (t->reload != reload) { t->reload = reload; s->dirty = true; }
            }
            if (!s->feed.empty() && s->feed.front().clock <= s->clock) {
                t->run = 0;
                while (!s->feed.empty() && s->feed.front().clock <= s->clock) {
                    s->write_ad(s->feed.front().channel, s->feed.front().value);
                    s->feed.pop_front();
                }
                t->run = 1;
            }
        }
        while (!s->inputs.empty() && s->inputs.front().clock < s->clock) s->inputs.pop_front();
        if (boundary && s->clock + BIT_TIMES <= stop && !s->input_in(s->clock, s->clock + BIT_TIMES)) {
            // a full evaluation only where an input changed since the last one
            if (s->dirty) { s->tick(); s->dirty = false; } else s->clock_edge();
            for (uint64_t i = 1; i < BIT_TIMES; i++) s->clock_edge();
            s->clock += BIT_TIMES;
        } else {
            t->upset_y = t->upset_r = t->upset_inc = 0;
            while (!s->inputs.empty() && s->inputs.front().clock == s->clock) {
                int k = s->inputs.front().kind;
                s->inputs.pop_front();
                if (k == 1) t->upset_y = 1; else if (k == 2) t->upset_r = 1; else t->upset_inc = 1;
            }
            s->tick();
            t->upset_y = t->upset_r = t->upset_inc = 0;
            s->dirty = true;
            s->clock++;
        }
        if (s->clock % BIT_TIMES == 0) { s->checked = false; s->io_done = false; }
    }
    ds_status_of(s, out);
    return reason;
}

}
