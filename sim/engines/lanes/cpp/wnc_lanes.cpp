// Lane harness of the whole-number computer (report Section V.4): the procedure of the project's
// sim/engines/harness/wnc.cpp (reset, load ports with the machine held, one word time of 16
// clocks at a time, at every word boundary the retirement port, the D/A words at a frame end and
// the A/D writes due, machine held one clock per word) for LANES copies at once. Per-lane
// bookkeeping (records, last_end, busy) follows each lane's own retirement port; A/D writes
// share their clocks and addresses across the lanes, their values may differ per lane.
#include "lanes_harness.h"

static const uint64_t BIT_TIMES = 16, FRAME_CLOCKS = 40000, SCRATCH_WORDS = 31;

struct wnc_record {           // as sim/engines/harness/wnc.h
    uint64_t clock;
    uint32_t clocks;
    uint8_t interrupt, ext_valid, write_valid, write_addr;
    uint16_t pc, word, ext, a, mq, x;
};

struct WH : Core {
    uint64_t clock = 0;
    int64_t last_io = -1;
    uint64_t last_end[LANES] = {};
    std::vector<uint64_t> io_clock;
    std::vector<uint8_t> io_addr;
    std::vector<uint16_t> io_value;          // n x LANES
    size_t io_next = 0;
    std::vector<uint8_t> readout;
    int watch_pc = -1;
    std::vector<uint32_t> busy[LANES];
    uint16_t read_word(int lane_addr, int lane) { set(P_da_addr, N_da_addr, lane_addr); return (uint16_t)get(P_da_data, N_da_data, lane); }
    void write_word(int addr, const uint16_t *values) {        // machine held by the caller
        set(P_io_write_en, 1, 1); set(P_io_write_addr, N_io_write_addr, addr);
        set_lanes(P_io_write_data, N_io_write_data, values);
        tick();
        set(P_io_write_en, 1, 0);
    }
    void record(wnc_record *r, int l) {
        r->clock = last_end[l];
        r->clocks = (uint32_t)(clock - last_end[l]);
        r->interrupt = (uint8_t)get(P_retire__interrupt, 1, l);
        r->ext_valid = (uint8_t)get(P_retire__ext_valid, 1, l);
        r->write_valid = (uint8_t)get(P_retire__write_valid, 1, l);
        r->write_addr = (uint8_t)get(P_retire__write_addr, N_retire__write_addr, l);
        r->pc = (uint16_t)get(P_retire__pc, N_retire__pc, l);
        r->word = (uint16_t)get(P_retire__word, N_retire__word, l);
        r->ext = (uint16_t)get(P_retire__ext, N_retire__ext, l);
        r->a = (uint16_t)get(P_accumulator, N_accumulator, l);
        r->mq = (uint16_t)get(P_mq, N_mq, l);
        r->x = (uint16_t)get(P_retire__x, N_retire__x, l);
    }
};

extern "C" {
LANE_COMMON_API(wl)

void *wl_create(void) {
    WH *h = new WH();
    h->set(P_run, 1, 0); h->set(P_rom_load_en, 1, 0); h->set(P_io_write_en, 1, 0);
    return h;
}
void wl_destroy(void *p) { delete (WH *)p; }
void wl_reset(void *p) {                      // wnc_create: one clock with rst high
    WH *h = (WH *)p;
    h->set(P_rst, 1, 1); h->tick(); h->set(P_rst, 1, 0);
}
void wl_held_tick(void *p) { WH *h = (WH *)p; h->set(P_run, 1, 0); h->tick(); }

void wl_load(void *p, const uint16_t *rom, int n_rom, const uint16_t *scratch, int n_scratch) {
    WH *h = (WH *)p;
    h->set(P_run, 1, 0);
    for (int i = 0; i < n_rom; i++) {
        h->set(P_rom_load_en, 1, 1); h->set(P_rom_load_addr, N_rom_load_addr, i);
        h->set(P_rom_load_data, N_rom_load_data, rom[i]);
        h->tick();
    }
    h->set(P_rom_load_en, 1, 0);
    std::vector<uint16_t> vals(LANES);
    for (int i = 0; i < n_scratch; i++) {
        for (int l = 0; l < LANES; l++) vals[l] = scratch[i];
        h->write_word(i, vals.data());
    }
}

void wl_set_io(void *p, const uint64_t *clock, const uint8_t *addr, const uint16_t *values, int n) {
    WH *h = (WH *)p;
    h->io_clock.assign(clock, clock + n);
    h->io_addr.assign(addr, addr + n);
    h->io_value.assign(values, values + (size_t)n * LANES);
    h->io_next = 0;
}
void wl_set_readout(void *p, const uint8_t *addr, int n) { ((WH *)p)->readout.assign(addr, addr + n); }
void wl_set_watch(void *p, int pc) { ((WH *)p)->watch_pc = pc; }

uint64_t wl_clock(void *p) { return ((WH *)p)->clock; }

// rec: LANES x rec_cap, frames: LANES x frames_cap words; n_rec / n_frames per lane (reset by
// each call). Returns 0 when done, 1 when some lane's buffer filled, 2 at the first word
// boundary at or after ``slice_end`` (Python gets control back: Ctrl-C); call again to go on.
int wl_run(void *p, uint64_t stop, uint64_t slice_end, int keep_trace, wnc_record *rec,
           int rec_cap, int *n_rec, uint16_t *frames, int frames_cap, int *n_frames) {
    WH *h = (WH *)p;
    int nread = (int)h->readout.size();
    int maxr = 0, maxf = 0, status = 0;
    for (int l = 0; l < LANES; l++) n_rec[l] = n_frames[l] = 0;
    h->set(P_run, 1, 1);
    for (;;) {
        if ((keep_trace && maxr + 2 > rec_cap) || (nread && maxf + nread > frames_cap)) { status = 1; break; }
        W valid = h->port(P_retire__valid), intr = h->port(P_retire__interrupt);
        W ret = valid & ~intr, ab = valid & intr;
        if (!wiszero(ret)) {
            W watch = h->watch_pc >= 0 ? ret & h->equals(P_retire__pc, N_retire__pc, (uint64_t)h->watch_pc) : wzero();
            W rem = ret;
            while (!wiszero(rem)) {
                int l = first_lane(rem);
                set_lane(rem, l, 0);
                if (keep_trace) { h->record(&rec[(size_t)l * rec_cap + n_rec[l]], l); if (++n_rec[l] > maxr) maxr = n_rec[l]; }
                if (lane_bit(watch, l)) {
                    uint64_t frame = h->last_end[l] / FRAME_CLOCKS;
                    std::vector<uint32_t> &b = h->busy[l];
                    if (b.size() <= frame) b.resize(frame + 1, UINT32_MAX);
                    if (b[frame] == UINT32_MAX) b[frame] = (uint32_t)(h->last_end[l] % FRAME_CLOCKS);
                }
                h->last_end[l] = h->clock;
            }
        }
        if (h->clock >= stop) break;
        while (!wiszero(ab)) {
            int l = first_lane(ab);
            set_lane(ab, l, 0);
            if (keep_trace) { h->record(&rec[(size_t)l * rec_cap + n_rec[l]], l); if (++n_rec[l] > maxr) maxr = n_rec[l]; }
            h->last_end[l] = h->clock;
        }
        if (h->clock % FRAME_CLOCKS == 0) {
            for (int l = 0; l < LANES; l++) h->last_end[l] = h->clock;
            if (h->clock > 0) {
                for (int i = 0; i < nread; i++) {
                    h->set(P_da_addr, N_da_addr, h->readout[i]);
                    for (int l = 0; l < LANES; l++)
                        frames[(size_t)l * frames_cap + n_frames[l] + i] = (uint16_t)h->get(P_da_data, N_da_data, l);
                }
                for (int l = 0; l < LANES; l++) n_frames[l] += nread;
                maxf += nread;
            }
        }
        while (h->io_next < h->io_clock.size() && (int64_t)h->io_clock[h->io_next] <= h->last_io) h->io_next++;
        if (h->io_next < h->io_clock.size() && h->io_clock[h->io_next] <= h->clock) {
            h->set(P_run, 1, 0);
            while (h->io_next < h->io_clock.size() && h->io_clock[h->io_next] <= h->clock) {
                h->write_word(h->io_addr[h->io_next], &h->io_value[h->io_next * LANES]);
                h->io_next++;
            }
            h->set(P_run, 1, 1);
        }
        h->last_io = (int64_t)h->clock;
        if (h->flip_within(h->clock, h->clock + BIT_TIMES)) {
            for (uint64_t i = 0; i < BIT_TIMES; i++) { h->tick(); h->flips_at(h->clock + i); }
        } else {
            for (uint64_t i = 0; i < BIT_TIMES; i++) h->tick();
        }
        h->clock += BIT_TIMES;
        if (h->clock >= slice_end) { status = 2; break; }
    }
    return status;
}

int wl_busy(void *p, int lane, uint32_t *out, int cap) {
    WH *h = (WH *)p;
    std::vector<uint32_t> &b = h->busy[lane];
    int n = (int)b.size() < cap ? (int)b.size() : cap;
    for (int i = 0; i < n; i++) out[i] = b[i];
    return n;
}

// per lane: pc, a, mq, 31 scratchpad words (LANES x 31)
void wl_state(void *p, uint64_t *clock, uint16_t *pc, uint16_t *a, uint16_t *mq, uint16_t *mem) {
    WH *h = (WH *)p;
    *clock = h->clock;
    for (int l = 0; l < LANES; l++) {
        pc[l] = (uint16_t)h->get(P_program_counter, N_program_counter, l);
        a[l] = (uint16_t)h->get(P_accumulator, N_accumulator, l);
        mq[l] = (uint16_t)h->get(P_mq, N_mq, l);
    }
    for (uint64_t i = 0; i < SCRATCH_WORDS; i++) {
        h->set(P_da_addr, N_da_addr, i);
        for (int l = 0; l < LANES; l++) mem[l * SCRATCH_WORDS + i] = (uint16_t)h->get(P_da_data, N_da_data, l);
    }
}

// raw speed: ``clocks`` ticks with run high and nothing else
double wl_bench(void *p, uint64_t clocks) {
    WH *h = (WH *)p;
    h->set(P_run, 1, 1);
    for (uint64_t i = 0; i < clocks; i++) h->tick();
    return 0.0;
}
}
