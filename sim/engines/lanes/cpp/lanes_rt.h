// Lane words and the memory parts of the lane-parallel gate engine (docs/gates.md): one bit
// per copy of the machine ("lane"), LANES lanes per word (64: uint64_t; 128-512: GCC vectors of
// uint64_t). Memories (the MOS parts: ROMs, scratchpad, increment/A-D memories) are kept per
// lane as W m[depth][width]; a port whose address is the same in every lane (the usual case:
// only a faulty lane can differ) is one indexed access, otherwise the lanes are grouped by
// address or read through a multiplexer tree; a read port remembers its last read and redoes
// only the lanes whose address or memory words changed. The MOS shift registers (the DDA's Y/R
// data memories, whole-word memory) are rings of lane words with a head index per lag group.
#pragma once
#include <stdint.h>
#include <string.h>

#ifndef LANES
#define LANES 64
#endif
#define NW (LANES / 64)
#if LANES == 64
typedef uint64_t W;
#else
typedef uint64_t W __attribute__((vector_size(LANES / 8)));
#endif

static inline W wzero() { W z; memset(&z, 0, sizeof z); return z; }
static inline W wones() { return ~wzero(); }
static inline uint64_t wpart(const W &x, int i) { uint64_t p; memcpy(&p, (const char *)&x + 8 * i, 8); return p; }
static inline void wsetpart(W &x, int i, uint64_t p) { memcpy((char *)&x + 8 * i, &p, 8); }
static inline bool wiszero(const W &x) {
    uint64_t a = 0;
    for (int i = 0; i < NW; i++) a |= wpart(x, i);
    return a == 0;
}
static inline bool wisones(const W &x) { return wiszero(~x); }
static inline int lane_bit(const W &x, int l) { return (int)(wpart(x, l >> 6) >> (l & 63) & 1); }
static inline void set_lane(W &x, int l, int b) {
    uint64_t p = wpart(x, l >> 6);
    p = b ? p | (1ull << (l & 63)) : p & ~(1ull << (l & 63));
    wsetpart(x, l >> 6, p);
}
static inline int first_lane(const W &x) {
    for (int i = 0; i < NW; i++) { uint64_t p = wpart(x, i); if (p) return 64 * i + __builtin_ctzll(p); }
    return -1;
}
static inline W wbit(int b) { return b ? wones() : wzero(); }

// the address every lane in ``sel`` presents, if they agree: -1 if not
template <int A>
static inline int uniform_addr(const W *a, const W &sel) {
    int addr = 0;
    for (int i = 0; i < A; i++) {
        W x = a[i] & sel;
        if (wiszero(x)) continue;
        if (wiszero(x ^ sel)) { addr |= 1 << i; continue; }
        return -1;
    }
    return addr;
}

// lanes of ``rem`` with the address of lane l; its address in *addr
template <int A>
static inline W lanes_at(const W *a, W rem, int l, int *addr) {
    int v = 0;
    for (int i = 0; i < A; i++) {
        if (lane_bit(a[i], l)) { v |= 1 << i; rem &= a[i]; } else rem &= ~a[i];
    }
    *addr = v;
    return rem;
}

// word ``a`` of every lane by a tree of 2-input multiplexers over the address bits, in the
// lanes ``sel`` (OR-ed into o): (2^A - 1) x B multiplexers whatever the lanes' addresses;
// ``word(w, b)`` is bit b of word w (w < D), words past D read 0
template <int A, int B, int D, typename F>
static inline void mux_read(F word, const W *a, const W &sel, W *o) {
    static_assert(A <= 10, "mux tree: address too wide");
    W t[(1 << A) > D ? (1 << A) : D];
    for (int b = 0; b < B; b++) {
        for (int w = 0; w < (1 << A); w++) t[w] = w < D ? word(w, b) : wzero();
        for (int i = 0, n = 1 << A; i < A; i++, n >>= 1)
            for (int k = 0; k < n / 2; k++) t[k] = (t[2 * k] & ~a[i]) | (t[2 * k + 1] & a[i]);
        o[b] |= t[0] & sel;
    }
}

// the lanes ``sel``'s distinct addresses one group at a time while that is cheaper than the
// mux tree (a group costs about 3A + B lane-word operations, the tree (2^A - 1) x B), then the
// tree; o is set in the lanes ``sel``, 0 elsewhere
template <int A, int B, int D, typename F>
static inline void spread_read(F word, const W *a, const W &sel, W *o) {
    const int groups = ((1 << A) - 1) * B / (3 * A + B + 8) + 1;
    for (int b = 0; b < B; b++) o[b] = wzero();
    W rem = sel;
    for (int n = 0; n < groups && !wiszero(rem); n++) {
        int addr;
        W g = lanes_at<A>(a, rem, first_lane(rem), &addr);
        if (addr < D) for (int b = 0; b < B; b++) o[b] |= word(addr, b) & g;
        rem &= ~g;
    }
    if (!wiszero(rem)) mux_read<A, B, D>(word, a, rem, o);
}

// what a memory's writes (and flips) changed lately: ``ver`` counts the writes that changed a
// bit, chg[v % 4] the lanes write v changed (a read port older than 4 versions reads anew)
struct MemVer {
    uint64_t ver;
    W chg[4];
    inline void bump(const W &lanes) { ver++; chg[ver & 3] = lanes; }
};

// clocked write in lanes ``en``; out of range writes are dropped (Verilator's rule)
template <int A, int B, int D>
static inline void mem_write(W (*m)[B], MemVer &mv, const W &en, const W *a, const W *d) {
    if (wiszero(en)) return;
    W diff = wzero();
    int u = uniform_addr<A>(a, en);
    if (u >= 0) {
        if (u < D)
            for (int b = 0; b < B; b++) {
                W x = (m[u][b] & ~en) | (d[b] & en);
                diff |= x ^ m[u][b];
                m[u][b] = x;
            }
    } else {
        W rem = en;
        while (!wiszero(rem)) {
            int addr;
            W g = lanes_at<A>(a, rem, first_lane(rem), &addr);
            if (addr < D)
                for (int b = 0; b < B; b++) {
                    W x = (m[addr][b] & ~g) | (d[b] & g);
                    diff |= x ^ m[addr][b];
                    m[addr][b] = x;
                }
            rem &= ~g;
        }
    }
    if (!wiszero(diff)) mv.bump(diff);
}

// the last read of a port: its address words and output, at the memory's version ``ver``
// (0: none yet)
template <int A, int B>
struct ReadCache { W a[A]; W o[B]; uint64_t ver; };

// An asynchronous read (out of range reads 0, Verilator's rule), its words left in the port's
// cache (the pointer returned). Only the lanes whose address
// changed since the port's last read, or whose memory words a write changed, are read again:
// the machines' addresses change at word boundaries, their clocks are bit times, and a
// faulty lane's address or writes need not disturb the others'.
template <int A, int B, int D>
static inline const W *mem_read_cached(const W (*m)[B], const MemVer &mv, ReadCache<A, B> &c,
                                       const W *a) {
    W sel = wones();
    if (c.ver != 0 && mv.ver - c.ver <= 3) {
        W x = wzero();
        for (int i = 0; i < A; i++) x |= a[i] ^ c.a[i];
        for (uint64_t v = c.ver + 1; v <= mv.ver; v++) x |= mv.chg[v & 3];
        if (wiszero(x)) return c.o;
        sel = x;
    }
    int u = uniform_addr<A>(a, sel);
    if (u >= 0) {
        for (int b = 0; b < B; b++) c.o[b] = (c.o[b] & ~sel) | ((u < D ? m[u][b] : wzero()) & sel);
    } else {
        W t[B];
        spread_read<A, B, D>([m](int w, int b) { return m[w][b]; }, a, sel, t);
        for (int b = 0; b < B; b++) c.o[b] = (c.o[b] & ~sel) | t[b];
    }
    for (int i = 0; i < A; i++) c.a[i] = a[i];
    c.ver = mv.ver;
    return c.o;
}

#ifndef RING_GROUPS
#define RING_GROUPS 32
#endif

// A MOS shift register of N bits. Physical words r[0..N) are stored twice (r[p] == r[p + N])
// so that any window of N is contiguous. Lanes that shift together form a *lag group*: group g
// (lanes gm[g]) has its logical bit i at r[base(g) + i], base(g) = (h - lag[g]) mod N; a shift
// writes din over each shifting lane's bit 0 and advances h, and the lanes that held (a shift
// enable that differs between lanes: a fault) fall one more step behind. One group (the usual
// case) is one store and an index step a shift.
template <int N>
struct Ring {
    W r[2 * N];
    int h, ng;
    W gm[RING_GROUPS];
    int lag[RING_GROUPS];
    inline int base(int g) const { int b = h - lag[g]; return b < 0 ? b + N : b; }
    inline W bit(int i) const {
        if (ng == 1) return r[h + i];
        W x = wzero();
        for (int g = 0; g < ng; g++) x |= r[base(g) + i] & gm[g];
        return x;
    }
    inline void put(int p, const W &x) { r[p] = x; r[p + N] = x; }
    void clear() { memset(r, 0, sizeof r); h = 0; ng = 1; gm[0] = wones(); lag[0] = 0; }
    void clear_lanes(const W &m) { for (int i = 0; i < 2 * N; i++) r[i] &= ~m; }
    // logical bit i inverted in ``lanes``
    void flip(int i, const W &lanes) {
        for (int g = 0; g < ng; g++) {
            W x = lanes & gm[g];
            if (wiszero(x)) continue;
            int p = base(g) + i;
            if (p >= N) p -= N;
            r[p] ^= x; r[p + N] ^= x;
        }
    }
    // one clock of the part: reset lanes ``rst`` (clear), else shift lanes ``en``
    inline void clock(const W &rst, const W &en, const W &din) {
        if (wiszero(rst)) { step(en, din); return; }
        if (wisones(rst)) { clear(); return; }
        step(en & ~rst, din);
        clear_lanes(rst);
    }
    inline void step(const W &en, const W &din) {
        if (wiszero(en)) return;
        if (ng == 1 && wisones(en)) {
            put(h, din);
            h = h + 1 == N ? 0 : h + 1;
            return;
        }
        split_step(en, din);
    }
    void split_step(const W &en, const W &din) {
        W nm[2 * RING_GROUPS];
        int nl[2 * RING_GROUPS], n = 0;
        for (int g = 0; g < ng; g++) {
            W s = gm[g] & en, k = gm[g] & ~en;
            if (!wiszero(s)) {
                int b = base(g);
                put(b, (r[b] & ~s) | (din & s));
                nm[n] = s; nl[n++] = lag[g];
            }
            if (!wiszero(k)) { nm[n] = k; nl[n++] = lag[g] + 1 == N ? 0 : lag[g] + 1; }
        }
        h = h + 1 == N ? 0 : h + 1;
        ng = 0;                                     // merge equal lags
        for (int j = 0; j < n; j++) {
            int g = 0;
            while (g < ng && lag[g] != nl[j]) g++;
            if (g < ng) { gm[g] |= nm[j]; continue; }
            if (ng == RING_GROUPS) { realign(nm[j], nl[j]); continue; }
            gm[ng] = nm[j]; lag[ng++] = nl[j];
        }
        if (ng == 1 && lag[0] != 0) { h = base(0); lag[0] = 0; }
    }
    // lanes ``m`` at lag ``d`` moved into group 0 (rewritten at its lag): too many groups
    void realign(const W &m, int d) {
        static W tmp[N];
        int from = h - d < 0 ? h - d + N : h - d, to = base(0);
        for (int i = 0; i < N; i++) tmp[i] = r[from + i] & m;
        for (int i = 0; i < N; i++) {
            int p = to + i >= N ? to + i - N : to + i;
            put(p, (r[p] & ~m) | tmp[i]);
        }
        gm[0] |= m;
    }
    // word ``a`` (bits[WB*a +: WB]) of the lanes ``en``; 0 past the last word
    template <int A, int WB, int WORDS>
    inline void peek(const W &en, const W *a, W *o) const {
        int u = uniform_addr<A>(a, wones());
        if (u >= 0) {
            for (int b = 0; b < WB; b++) o[b] = u < WORDS ? bit(WB * u + b) & en : wzero();
            return;
        }
        spread_read<A, WB, WORDS>([this](int w, int b) { return bit(WB * w + b); }, a, wones(), o);
        for (int b = 0; b < WB; b++) o[b] &= en;
    }
};
