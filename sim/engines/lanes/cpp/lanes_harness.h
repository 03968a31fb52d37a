// What both machines' lane harnesses share (docs/gates.md): the model with its settle/tick
// discipline, lane-parallel port access, and the bit-flip schedule.
//
// Discipline: comb() runs only when a port is read or a clock edge comes and the inputs or the
// state changed since the last comb(); a tick is settle + edge (the Verilator harnesses' tick:
// evaluate with the current inputs, clock edge, outputs re-settled when next read).
#pragma once
#include "model.h"
#include <stdlib.h>
#include <vector>

struct Flip { uint64_t clock; int kind, a, b; W lanes; };   // kind 0 DFF a, 1 mem a word b>>8
                                                            // bit b&255, 2 shift a bit b
struct Core {
    Model *m;
    bool valid = false;
    std::vector<Flip> flips;
    size_t flip_next = 0;
    Core() {
        m = (Model *)aligned_alloc(64, (sizeof(Model) + 63) / 64 * 64);
        model_clear(m);
    }
    ~Core() { free(m); }
    inline void settle() { if (!valid) { comb(m); valid = true; } }
    inline void tick() { settle(); edge(m); valid = false; }
    // flips due after the edge of run clock ``c``
    inline void flips_at(uint64_t c) {
        while (flip_next < flips.size() && flips[flip_next].clock < c) flip_next++;
        while (flip_next < flips.size() && flips[flip_next].clock == c) {
            Flip &f = flips[flip_next++];
            if (f.kind == 0) m->v[DFF_Q[f.a]] ^= f.lanes;
            else if (f.kind == 1) { mem_word(m, f.a, f.b >> 8)[f.b & 255] ^= f.lanes; m->mv[f.a].bump(f.lanes); }
            else shift_flip(m, f.a, f.b, f.lanes);
            valid = false;
        }
    }
    inline bool flip_within(uint64_t from, uint64_t to) const {   // any flip at [from, to)
        size_t i = flip_next;
        while (i < flips.size() && flips[i].clock < from) i++;
        return i < flips.size() && flips[i].clock < to;
    }
    // ports: uniform values, per-lane values, per-lane reads
    inline void set(const int *p, int n, uint64_t value) {
        for (int i = 0; i < n; i++) m->v[p[i]] = wbit((int)(value >> i & 1));
        valid = false;
    }
    template <typename T>
    inline void set_lanes(const int *p, int n, const T *values) {
        for (int i = 0; i < n; i++) {
            W x = wzero();
            for (int l = 0; l < LANES; l++) set_lane(x, l, (int)(values[l] >> i & 1));
            m->v[p[i]] = x;
        }
        valid = false;
    }
    inline uint64_t get(const int *p, int n, int lane) {
        settle();
        uint64_t r = 0;
        for (int i = 0; i < n; i++) r |= (uint64_t)lane_bit(m->v[p[i]], lane) << i;
        return r;
    }
    inline W port(const int *p) { settle(); return m->v[p[0]]; }
    // lanes whose n-bit port equals ``value``
    inline W equals(const int *p, int n, uint64_t value) {
        settle();
        W r = wones();
        for (int i = 0; i < n; i++) r &= (value >> i & 1) ? m->v[p[i]] : ~m->v[p[i]];
        return r;
    }
};

static W lanes_of(const uint64_t *words) {
    W x = wzero();
    for (int i = 0; i < NW; i++) wsetpart(x, i, words[i]);
    return x;
}

#define LANE_COMMON_API(prefix)                                                             \
extern "C" int prefix##_lanes(void) { return LANES; }                                     \
extern "C" int prefix##_npoint(void) { return NPOINT; }                                   \
/* masks: NPOINT x NW words each, fa (and) and fo (or; the hold lanes of a clock point) */ \
extern "C" void prefix##_set_masks(void *p, const uint64_t *fa, const uint64_t *fo) {    \
    Core *c = (Core *)p;                                                                  \
    for (int j = 0; j < NPOINT; j++) {                                                    \
        c->m->fa[j] = lanes_of(fa + j * NW); c->m->fo[j] = lanes_of(fo + j * NW);         \
    }                                                                                     \
    c->valid = false;                                                                     \
}                                                                                         \
extern "C" void prefix##_set_flips(void *p, int n, const uint64_t *clock, const int *kind, \
                                   const int *a, const int *b, const uint64_t *lanes) {   \
    Core *c = (Core *)p;                                                                  \
    c->flips.clear(); c->flip_next = 0;                                                   \
    for (int i = 0; i < n; i++)                                                           \
        c->flips.push_back(Flip{clock[i], kind[i], a[i], b[i], lanes_of(lanes + i * NW)}); \
}
